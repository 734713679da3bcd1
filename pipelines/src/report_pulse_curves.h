#pragma once
// Internal: the pulse histories the report plots (report_pulses.cc), measured and simulated, on
// the face clock (t = 0 when the incident pulse reaches the incident face).
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"

namespace kolsky::pipelines::detail {

struct PulseCurves {
  std::vector<double> time_us, eps_i, eps_r, eps_t, stress_MPa, strain, rate, equilibrium;
  double peak_stress_Pa = NAN, strain_at_peak = NAN, rate_mean = NAN, equilibrium_mean = NAN;
};

// /experiment/pulses, or empty with `why` saying what is missing or unusable.
std::optional<PulseCurves> measured_pulse_curves(const data::CaseReader& r, std::string* why);
// /simulation/gauges put through the same analysis (bar/pulse_analysis.h), or empty with `why`.
std::optional<PulseCurves> simulated_pulse_curves(const data::CaseReader& r, std::string* why);

}  // namespace kolsky::pipelines::detail
