#pragma once
// The incident pulse: axial stress in the incident bar (compression positive) arriving at the
// specimen's incident face, t = 0 at the arrival of its front. SI units.
#include <vector>

namespace kolsky::data {

enum class PulseShape { half_sine, trapezoid, table };

struct IncidentPulse {
  PulseShape shape = PulseShape::half_sine;
  double peak_Pa = 0.0;
  double duration_s = 0.0;
  double rise_s = 0.0;  // trapezoid: rise and fall time; plateau = duration - 2 rise
  // table: stress against time, linear between samples, zero outside.
  std::vector<double> table_time_s;
  std::vector<double> table_stress_Pa;

  double stress_Pa(double time_s) const;
  double end_s() const;  // time after which the pulse is zero
};

}  // namespace kolsky::data
