#pragma once
// Exact one-dimensional coupling of the bars to the specimen (DESIGN.md physics notes), and
// the strain a gauge sees. Convention: x from the incident bar toward the transmitted bar;
// compression positive in bar strains and face forces; velocities positive along +x.
//
//   incident face:    F_1 = E_b A_b (eps_i + eps_r),  v_1 = C_b (eps_i - eps_r)
//                     => v_1 = C_b (2 eps_i - F_1 / (E_b A_b))
//   transmitted face: F_2 = E_b A_b eps_t,            v_2 = C_b eps_t = C_b F_2 / (E_b A_b)
//
// A gauge at distance x_g from its face sees the incident wave x_g / C_b before the face does
// and the reflected (or transmitted) wave x_g / C_b after the face emits it.
#include <vector>

#include "kolsky/data/bars.h"

namespace kolsky::bar {

// Velocity (+x) of the incident bar's face given the incident strain arriving at the face and
// the compressive force the specimen exerts on it.
double incident_face_velocity_m_s(const data::Bar& bar, double incident_strain,
                                  double face_force_N);
// Reflected strain at the incident face implied by the same two quantities.
double reflected_strain(const data::Bar& bar, double incident_strain, double face_force_N);
// Velocity (+x) of the transmitted bar's face under a compressive face force.
double transmitted_face_velocity_m_s(const data::Bar& bar, double face_force_N);
double transmitted_strain(const data::Bar& bar, double face_force_N);

// Strain histories of the three waves at the specimen faces, on a uniform time base
// t_k = start_s + k * dt_s.
struct FaceWaves {
  double start_s = 0.0;
  double dt_s = 0.0;
  std::vector<double> incident;     // eps_i at the incident face
  std::vector<double> reflected;    // eps_r at the incident face
  std::vector<double> transmitted;  // eps_t at the transmitted face
};

// The gauge records the two bars' gauges would show, sampled at `times_s`: the incident gauge
// sees eps_i(t + x_g/C_b) + eps_r(t - x_g/C_b), the transmitted gauge eps_t(t - x_g/C_b).
// Waves are zero outside their recorded span; linear interpolation between samples.
struct GaugeSignals {
  std::vector<double> time_s;
  std::vector<double> incident_gauge;
  std::vector<double> transmitted_gauge;
};
GaugeSignals gauge_signals(const data::BarSetup& bars, const FaceWaves& waves,
                           const std::vector<double>& times_s);

}  // namespace kolsky::bar
