// Derived quantities of bars, specimen, material and loading.
#include <algorithm>
#include <cassert>
#include <cmath>

#include "kolsky/data/bars.h"
#include "kolsky/data/loading.h"
#include "kolsky/data/material.h"
#include "kolsky/data/specimen.h"
#include "kolsky/data/units.h"

namespace kolsky::data {

double Bar::area_m2() const { return units::pi * diameter_m * diameter_m / 4.0; }
double Bar::wave_speed_m_s() const { return std::sqrt(youngs_modulus_Pa / density_kg_m3); }
double Bar::impedance_kg_s() const { return density_kg_m3 * wave_speed_m_s() * area_m2(); }

double Outline::loaded_length_m() const {
  return shape == OutlineShape::disc ? diameter_m : length_m;
}

namespace {
double flaw_area(const Flaw& flaw) {
  if (const auto* slot = std::get_if<SlotFlaw>(&flaw)) {
    const double straight =
        slot->length_m - (slot->ends == SlotEnds::rounded ? slot->width_m : 0.0);
    const double caps =
        slot->ends == SlotEnds::rounded ? units::pi * slot->width_m * slot->width_m / 4.0 : 0.0;
    return straight * slot->width_m + caps;
  }
  const auto& e = std::get<EllipseFlaw>(flaw);
  return units::pi * e.axis_1_m * e.axis_2_m / 4.0;
}
}  // namespace

double Specimen::area_m2() const {
  double area = outline.shape == OutlineShape::disc
                    ? units::pi * outline.diameter_m * outline.diameter_m / 4.0
                    : outline.length_m * outline.height_m;
  for (const auto& flaw : flaws) area -= flaw_area(flaw);
  return area;
}

double Specimen::cross_section_m2() const {
  const double across = outline.shape == OutlineShape::disc ? outline.diameter_m : outline.height_m;
  return across * thickness_m;
}

const std::string& flaw_name(const Flaw& flaw) {
  return std::visit([](const auto& f) -> const std::string& { return f.name; }, flaw);
}

double Material::bulk_modulus_Pa() const {
  return youngs_modulus_Pa / (3.0 * (1.0 - 2.0 * poisson_ratio));
}
double Material::shear_modulus_Pa() const {
  return youngs_modulus_Pa / (2.0 * (1.0 + poisson_ratio));
}

double hel_pressure_Pa(double hel_Pa, double nu) {
  return hel_Pa * (1.0 + nu) / (3.0 * (1.0 - nu));
}
double hel_shear_stress_Pa(double hel_Pa, double nu) {
  return 0.5 * hel_Pa * (1.0 - 2.0 * nu) / (1.0 - nu);
}

double shear_strength_Pa(const Material& material, double pressure_Pa) {
  if (const auto* lin = std::get_if<LinearPressureStrength>(&material.strength)) {
    return lin->tau0_Pa + lin->alpha * pressure_Pa;  // Eq. (4)
  }
  const auto& emc = std::get<ExtendedMohrCoulombStrength>(material.strength);
  const double p_hel = hel_pressure_Pa(emc.hel_Pa, material.poisson_ratio);
  const double tau_hel = hel_shear_stress_Pa(emc.hel_Pa, material.poisson_ratio);
  return tau_hel * (emc.a + emc.b * std::exp(-emc.k * pressure_Pa / p_hel));  // Eq. (5)
}

double eos_pressure_Pa(const Material& material, double mu) {
  return material.bulk_modulus_Pa() * mu;  // Eq. (6)
}

double IncidentPulse::end_s() const {
  if (shape == PulseShape::table) return table_time_s.empty() ? 0.0 : table_time_s.back();
  return duration_s;
}

double IncidentPulse::stress_Pa(double t) const {
  switch (shape) {
    case PulseShape::half_sine:
      if (t <= 0.0 || t >= duration_s) return 0.0;
      return peak_Pa * std::sin(units::pi * t / duration_s);
    case PulseShape::trapezoid: {
      if (t <= 0.0 || t >= duration_s) return 0.0;
      if (t < rise_s) return peak_Pa * t / rise_s;
      if (t > duration_s - rise_s) return peak_Pa * (duration_s - t) / rise_s;
      return peak_Pa;
    }
    case PulseShape::table: {
      if (table_time_s.empty() || t < table_time_s.front() || t > table_time_s.back()) return 0.0;
      const auto it = std::upper_bound(table_time_s.begin(), table_time_s.end(), t);
      if (it == table_time_s.end()) return table_stress_Pa.back();
      const auto k = static_cast<std::size_t>(it - table_time_s.begin());
      if (k == 0) return table_stress_Pa.front();
      const double w = (t - table_time_s[k - 1]) / (table_time_s[k] - table_time_s[k - 1]);
      return (1.0 - w) * table_stress_Pa[k - 1] + w * table_stress_Pa[k];
    }
  }
  assert(false && "unknown pulse shape");
  return 0.0;
}

}  // namespace kolsky::data
