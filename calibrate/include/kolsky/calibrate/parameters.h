#pragma once
// Calibration parameters by name (docs/calibration.md). Each parameter has an SI value, bounds,
// a scale and a free/fixed flag. The optimiser works in internal coordinates z:
//   linear scale: z = p / typical,   log scale: z = ln(p)   (p > 0),
// so one internal unit is "one typical magnitude" or "a factor e"; finite-difference steps,
// bounds and identifiability thresholds are stated in z.
//
// Roles: simulation parameters change the scenario and need a forward run; comparison
// parameters (time_offset, offset_x, offset_y, pixel_scale) only change how DIC data are
// compared with a simulation, so their derivatives cost no simulation.
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "kolsky/data/scenario.h"

namespace kolsky::calibrate {

enum class Scale { linear, log };
enum class Role { simulation, comparison };

// Values of named parameters in SI units (e.g. tensile_strength in Pa, time_offset in s).
using ParameterValues = std::map<std::string, double>;

struct Parameter {
  std::string name;
  std::string unit;  // SI unit for outputs ("1" for dimensionless)
  Role role = Role::simulation;
  Scale scale = Scale::linear;
  double value = 0.0;  // start value before a fit, result after (SI)
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double typical = 1.0;  // linear scale: internal unit (SI)
  bool free = false;
  // Finite-difference step in internal units (docs/calibration.md, "Step sizes").
  double fd_step = 0.02;
  // Breaking thresholds (tensile_strength, tau0): spacing in internal units of the scan that
  // precedes the Ceres fit (Options::threshold_scan_points, docs/calibration.md "Strength
  // fits from above"); 0: not scanned.
  double scan_step = 0.0;

  double to_internal(double p) const;
  double from_internal(double z) const;
  // Bounds in internal units (log of a non-positive lower bound is -inf).
  double internal_lower() const;
  double internal_upper() const;
};

// One entry of the catalogue: the names the calibrator knows, for --help and the docs.
struct ParameterInfo {
  std::string name;
  std::string unit;
  Role role;
  Scale scale;
  std::string description;
};
const std::vector<ParameterInfo>& parameter_catalogue();
bool is_known_parameter(const std::string& name);

// Every catalogue parameter with its value taken from `scenario` (strength parameters of the
// model the scenario does not use are left out), default bounds and steps, all fixed.
std::vector<Parameter> default_parameters(const data::Scenario& scenario);

// A catalogue parameter with default bounds, step and scale, fixed, at `value`. Throws
// data::InputError for an unknown name.
Parameter catalogue_parameter(const std::string& name, double value);

// The scenario with the simulation parameters of `values` applied (kn_factor ->
// mesh.spring_normal_stiffness_factor, a/b/k -> the extended Mohr-Coulomb model, tau0/alpha ->
// the linear model, ...). Comparison parameters are ignored. Throws data::InputError for a
// strength parameter of a model the scenario does not use, or an unknown name.
data::Scenario apply_parameters(const data::Scenario& scenario, const ParameterValues& values);

// Values of all parameters / of the simulation-role ones.
ParameterValues values_of(const std::vector<Parameter>& parameters);
ParameterValues simulation_values_of(const std::vector<Parameter>& parameters);

Parameter* find_parameter(std::vector<Parameter>& parameters, const std::string& name);
const Parameter* find_parameter(const std::vector<Parameter>& parameters, const std::string& name);

}  // namespace kolsky::calibrate
