#include "kolsky/calibrate/parameters.h"

#include "kolsky/calibrate/forward_model.h"

#include <cmath>
#include <variant>

#include "kolsky/data/error.h"

namespace kolsky::calibrate {
namespace {

struct Defaults {
  double typical;
  double lower;
  double upper;
  double fd_step;
};

// Default bounds and steps (docs/calibration.md, "Step sizes"). Simulation parameters: 2 %
// relative steps (log scale) or 0.02 absolute (linear, typical 1). The breaking thresholds
// tensile_strength and tau0 take 10 %: the CDEM response to them is a staircase of breaking
// events, rough on the 2 % scale, and only a secant over 10 % follows its trend (measured on
// the strength twin, tests/calibrate/cdem_strength_test.cc). Comparison parameters are
// smooth: small steps.
Defaults defaults_for(const std::string& name) {
  if (name == "a") return {1.0, 0.01, 10.0, 0.02};
  if (name == "b") return {1.0, -10.0, 10.0, 0.02};
  if (name == "k") return {1.0, 0.01, 20.0, 0.02};
  if (name == "alpha") return {1.0, 0.0, 5.0, 0.02};
  if (name == "tau0" || name == "tensile_strength") return {1.0, 1e4, 1e10, 0.1};
  if (name == "kn_factor" || name == "ks_factor") return {1.0, 1e-2, 1e2, 0.02};
  if (name == "youngs_modulus") return {1.0, 1e8, 1e13, 0.02};
  if (name == "fracture_energy_I" || name == "fracture_energy_II") return {1.0, 1e-3, 1e6, 0.02};
  if (name == "time_offset") return {1e-6, -100e-6, 100e-6, 1e-3};
  if (name == "offset_x" || name == "offset_y") return {1e-4, -1e-2, 1e-2, 1e-3};
  if (name == "pixel_scale") return {0.01, 0.5, 2.0, 1e-3};
  return {1.0, -INFINITY, INFINITY, 0.02};
}

}  // namespace

double Parameter::to_internal(double p) const {
  return scale == Scale::log ? std::log(p) : p / typical;
}
double Parameter::from_internal(double z) const {
  return scale == Scale::log ? std::exp(z) : z * typical;
}
double Parameter::internal_lower() const {
  if (scale == Scale::log) return lower > 0.0 ? std::log(lower) : -INFINITY;
  return lower / typical;
}
double Parameter::internal_upper() const {
  if (scale == Scale::log) return std::log(upper);
  return upper / typical;
}

const std::vector<ParameterInfo>& parameter_catalogue() {
  static const std::vector<ParameterInfo> catalogue = {
      {"a", "1", Role::simulation, Scale::linear, "Eq. (5) constant a (extended Mohr-Coulomb)"},
      {"b", "1", Role::simulation, Scale::linear, "Eq. (5) constant b"},
      {"k", "1", Role::simulation, Scale::linear, "Eq. (5) exponent k"},
      {"tau0", "Pa", Role::simulation, Scale::log, "Eq. (4) cohesion tau0 (linear model)"},
      {"alpha", "1", Role::simulation, Scale::linear, "Eq. (4) pressure coefficient alpha"},
      {"tensile_strength", "Pa", Role::simulation, Scale::log, "spring tensile strength"},
      {"kn_factor", "1", Role::simulation, Scale::log,
       "normal spring stiffness factor (mesh.spring_normal_stiffness_factor)"},
      {"ks_factor", "1", Role::simulation, Scale::log,
       "shear spring stiffness factor (mesh.spring_shear_stiffness_factor)"},
      {"youngs_modulus", "Pa", Role::simulation, Scale::log, "specimen Young's modulus"},
      {"fracture_energy_I", "J/m2", Role::simulation, Scale::log, "mode I fracture energy"},
      {"fracture_energy_II", "J/m2", Role::simulation, Scale::log, "mode II fracture energy"},
      {"time_offset", "s", Role::comparison, Scale::linear,
       "camera clock to gauge clock: simulation time = frame time + time_offset"},
      {"offset_x", "m", Role::comparison, Scale::linear,
       "specimen placement in the image along x (specimen frame)"},
      {"offset_y", "m", Role::comparison, Scale::linear,
       "specimen placement in the image along y (specimen frame)"},
      {"pixel_scale", "1", Role::comparison, Scale::linear,
       "multiplier on the camera's pixel size"},
  };
  return catalogue;
}

bool is_known_parameter(const std::string& name) {
  for (const auto& info : parameter_catalogue()) {
    if (info.name == name) return true;
  }
  return false;
}

std::vector<Parameter> default_parameters(const data::Scenario& scenario) {
  const auto* emc = std::get_if<data::ExtendedMohrCoulombStrength>(&scenario.material.strength);
  const auto* lin = std::get_if<data::LinearPressureStrength>(&scenario.material.strength);
  std::vector<Parameter> out;
  for (const auto& info : parameter_catalogue()) {
    double value = 0.0;
    const std::string& n = info.name;
    if (n == "a" || n == "b" || n == "k") {
      if (!emc) continue;
      value = n == "a" ? emc->a : (n == "b" ? emc->b : emc->k);
    } else if (n == "tau0" || n == "alpha") {
      if (!lin) continue;
      value = n == "tau0" ? lin->tau0_Pa : lin->alpha;
      if (n == "tau0" && !(value > 0.0)) continue;  // a log parameter needs a positive start
    } else if (n == "tensile_strength") {
      value = scenario.material.tensile_strength_Pa;
    } else if (n == "kn_factor") {
      value = scenario.mesh.spring_normal_stiffness_factor;
    } else if (n == "ks_factor") {
      value = scenario.mesh.spring_shear_stiffness_factor;
    } else if (n == "youngs_modulus") {
      value = scenario.material.youngs_modulus_Pa;
    } else if (n == "fracture_energy_I") {
      if (!scenario.material.fracture_energy_I_J_m2) continue;
      value = *scenario.material.fracture_energy_I_J_m2;
    } else if (n == "fracture_energy_II") {
      if (!scenario.material.fracture_energy_II_J_m2) continue;
      value = *scenario.material.fracture_energy_II_J_m2;
    } else if (n == "pixel_scale") {
      value = 1.0;
    }
    out.push_back(catalogue_parameter(n, value));
  }
  return out;
}

Parameter catalogue_parameter(const std::string& name, double value) {
  for (const auto& info : parameter_catalogue()) {
    if (info.name != name) continue;
    const Defaults d = defaults_for(name);
    Parameter p;
    p.name = name;
    p.unit = info.unit;
    p.role = info.role;
    p.scale = info.scale;
    p.value = value;
    p.typical = d.typical;
    p.lower = d.lower;
    p.upper = d.upper;
    p.fd_step = d.fd_step;
    // The breaking thresholds are scanned before the fit (docs/calibration.md "Strength
    // fits from above") at the spacing of their finite-difference step.
    if (name == "tensile_strength" || name == "tau0") p.scan_step = d.fd_step;
    return p;
  }
  throw data::InputError("unknown calibration parameter '" + name + "'");
}

data::Scenario apply_parameters(const data::Scenario& scenario, const ParameterValues& values) {
  data::Scenario s = scenario;
  for (const auto& [name, value] : values) {
    auto need_emc = [&]() -> data::ExtendedMohrCoulombStrength& {
      auto* emc = std::get_if<data::ExtendedMohrCoulombStrength>(&s.material.strength);
      if (!emc) {
        throw data::InputError("calibration parameter '" + name +
                               "' belongs to the extended Mohr-Coulomb model (Eq. 5), but the "
                               "scenario uses the linear model (Eq. 4)");
      }
      return *emc;
    };
    auto need_lin = [&]() -> data::LinearPressureStrength& {
      auto* lin = std::get_if<data::LinearPressureStrength>(&s.material.strength);
      if (!lin) {
        throw data::InputError("calibration parameter '" + name +
                               "' belongs to the linear model (Eq. 4), but the scenario uses "
                               "the extended Mohr-Coulomb model (Eq. 5)");
      }
      return *lin;
    };
    if (name == "a") {
      need_emc().a = value;
    } else if (name == "b") {
      need_emc().b = value;
    } else if (name == "k") {
      need_emc().k = value;
    } else if (name == "tau0") {
      need_lin().tau0_Pa = value;
    } else if (name == "alpha") {
      need_lin().alpha = value;
    } else if (name == "tensile_strength") {
      s.material.tensile_strength_Pa = value;
    } else if (name == "kn_factor") {
      s.mesh.spring_normal_stiffness_factor = value;
    } else if (name == "ks_factor") {
      s.mesh.spring_shear_stiffness_factor = value;
    } else if (name == "youngs_modulus") {
      s.material.youngs_modulus_Pa = value;
    } else if (name == "fracture_energy_I") {
      s.material.fracture_energy_I_J_m2 = value;
    } else if (name == "fracture_energy_II") {
      s.material.fracture_energy_II_J_m2 = value;
    } else if (!is_known_parameter(name)) {
      throw data::InputError("unknown calibration parameter '" + name + "'");
    }
  }
  return s;
}

ParameterValues values_of(const std::vector<Parameter>& parameters) {
  ParameterValues v;
  for (const auto& p : parameters) v[p.name] = p.value;
  return v;
}

ParameterValues simulation_values_of(const std::vector<Parameter>& parameters) {
  ParameterValues v;
  for (const auto& p : parameters) {
    if (p.role == Role::simulation) v[p.name] = p.value;
  }
  return v;
}

Parameter* find_parameter(std::vector<Parameter>& parameters, const std::string& name) {
  for (auto& p : parameters) {
    if (p.name == name) return &p;
  }
  return nullptr;
}
const Parameter* find_parameter(const std::vector<Parameter>& parameters, const std::string& name) {
  for (const auto& p : parameters) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

const char* channel_name(GaugeChannel channel) {
  switch (channel) {
    case GaugeChannel::incident:
      return "incident";
    case GaugeChannel::reflected:
      return "reflected";
    case GaugeChannel::transmitted:
      return "transmitted";
    case GaugeChannel::stress:
      return "stress";
  }
  return "unknown";
}

}  // namespace kolsky::calibrate
