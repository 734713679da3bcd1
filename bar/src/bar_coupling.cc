#include "kolsky/bar/bar_coupling.h"

#include <cassert>
#include <cmath>

namespace kolsky::bar {
namespace {
double axial_stiffness_N(const data::Bar& bar) { return bar.youngs_modulus_Pa * bar.area_m2(); }

// Linear interpolation of a uniformly sampled wave; zero outside its span.
double sample(const std::vector<double>& wave, double start_s, double dt_s, double t) {
  if (wave.empty()) return 0.0;
  const double s = (t - start_s) / dt_s;
  if (s < 0.0 || s > static_cast<double>(wave.size() - 1)) return 0.0;
  const auto k = static_cast<std::size_t>(std::floor(s));
  if (k + 1 >= wave.size()) return wave.back();
  const double w = s - static_cast<double>(k);
  return (1.0 - w) * wave[k] + w * wave[k + 1];
}
}  // namespace

double incident_face_velocity_m_s(const data::Bar& bar, double incident_strain,
                                  double face_force_N) {
  return bar.wave_speed_m_s() * (2.0 * incident_strain - face_force_N / axial_stiffness_N(bar));
}

double reflected_strain(const data::Bar& bar, double incident_strain, double face_force_N) {
  return face_force_N / axial_stiffness_N(bar) - incident_strain;
}

double transmitted_face_velocity_m_s(const data::Bar& bar, double face_force_N) {
  return bar.wave_speed_m_s() * face_force_N / axial_stiffness_N(bar);
}

double transmitted_strain(const data::Bar& bar, double face_force_N) {
  return face_force_N / axial_stiffness_N(bar);
}

GaugeSignals gauge_signals(const data::BarSetup& bars, const FaceWaves& waves,
                           const std::vector<double>& times_s) {
  assert(waves.dt_s > 0.0);
  GaugeSignals out;
  out.time_s = times_s;
  out.incident_gauge.resize(times_s.size());
  out.transmitted_gauge.resize(times_s.size());
  const double lag_i = bars.incident.gauge_distance_m / bars.incident.wave_speed_m_s();
  const double lag_t = bars.transmitted.gauge_distance_m / bars.transmitted.wave_speed_m_s();
  for (std::size_t k = 0; k < times_s.size(); ++k) {
    const double t = times_s[k];
    out.incident_gauge[k] = sample(waves.incident, waves.start_s, waves.dt_s, t + lag_i) +
                            sample(waves.reflected, waves.start_s, waves.dt_s, t - lag_i);
    out.transmitted_gauge[k] = sample(waves.transmitted, waves.start_s, waves.dt_s, t - lag_t);
  }
  return out;
}

}  // namespace kolsky::bar
