#pragma once
// Fracture twins of one material at several loads (issue 26; multi_shot_test.cc,
// cmd_calibrate_shots_test.cc, the calibrate benchmark): the shear twin's coarse granite disc
// (30 mm x 15 mm, 3 mm blocks, docs/calibration.md "Shear twin through CDEM") with the Eq. (5)
// envelope of that twin, broken through CDEM with softening; its DIC frames are stamped on the
// camera clock with a per-shot time offset, as a lab whose trigger differs from shot to shot.
#include <cmath>
#include <random>
#include <string>
#include <variant>

#include "disc_twin.h"
#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/data/material.h"
#include "kolsky/data/scenario.h"

namespace kolsky::calibrate::testing {

constexpr double kTwinStrength = 12.8e6;  // f_t, the study's granite
constexpr double kTwinHel = 4.5e9;        // assumed HEL (docs/fracture.md)
constexpr double kTwinK = 1.78;           // the study's k
// a and b with the cohesion (a + b) tau_HEL = 30 MPa and initial slope 0.6 (the shear twin's).
constexpr double kTwinCohesion = 30e6, kTwinSlope = 0.6;
constexpr double kTwinWindowEnd = 62e-6;  // records to 62 us
constexpr double kTwinGaugeNoise = 1e-6;  // strain
constexpr double kTwinDicNoisePx = 0.02;

inline double twin_tau_hel(double nu) { return kTwinHel * (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu)); }
inline double twin_p_hel(double nu) { return kTwinHel * (1.0 + nu) / (3.0 * (1.0 - nu)); }

// The disc under a trapezoidal pulse (40 us rise, 100 us long) of `peak_Pa`.
inline data::Scenario fracture_twin_scene(double peak_Pa) {
  data::Bar bar;
  bar.length_m = 2.0;
  bar.diameter_m = 0.075;
  bar.youngs_modulus_Pa = 210e9;
  bar.poisson_ratio = 0.3;
  bar.density_kg_m3 = 7800.0;
  bar.gauge_distance_m = 0.5;
  data::Scenario s;
  s.name = "multi-shot-twin";
  s.bars = {bar, bar};
  s.specimen.outline.shape = data::OutlineShape::disc;
  s.specimen.outline.diameter_m = 0.03;
  s.specimen.thickness_m = 0.015;
  s.material.name = "granite";
  s.material.density_kg_m3 = 3310.0;
  s.material.youngs_modulus_Pa = 44.9e9;
  s.material.poisson_ratio = 0.22;
  s.material.tensile_strength_Pa = kTwinStrength;
  s.material.fracture_energy_I_J_m2 = 50.0;
  s.material.fracture_energy_II_J_m2 = 500.0;
  const double nu = s.material.poisson_ratio;
  const double b = -kTwinSlope * twin_p_hel(nu) / (kTwinK * twin_tau_hel(nu));
  const double a = kTwinCohesion / twin_tau_hel(nu) - b;
  s.material.strength = data::ExtendedMohrCoulombStrength{a, b, kTwinK, kTwinHel};
  s.loading.shape = data::PulseShape::trapezoid;
  s.loading.peak_Pa = peak_Pa;
  s.loading.duration_s = 100e-6;
  s.loading.rise_s = 40e-6;
  s.mesh.max_element_size_m = 3e-3;
  s.output.end_time_s = kTwinWindowEnd;
  s.output.gauge_sample_interval_s = 1e-7;
  return s;
}

// The true Eq. (5) envelope at P.
struct TwinEnvelope {
  double a, b, k, tau_hel, p_hel;
  double at(double p) const { return tau_hel * (a + b * std::exp(-k * p / p_hel)); }
};
inline TwinEnvelope twin_envelope(const data::Scenario& scene) {
  const auto& emc = std::get<data::ExtendedMohrCoulombStrength>(scene.material.strength);
  const double nu = scene.material.poisson_ratio;
  return {emc.a, emc.b, emc.k, twin_tau_hel(nu), twin_p_hel(nu)};
}

// Noisy reflected and transmitted face waves and DIC (as disc_twin_data), with the DIC frames
// stamped on a camera clock `time_offset_s` behind the simulation: frame f is recorded at
// camera time t_f and shows the truth at t_f + time_offset_s (Parameter time_offset).
inline Measurements offset_twin_data(const data::Scenario& scene, const SimulatedShot& truth,
                                     unsigned seed, double time_offset_s) {
  Measurements m =
      disc_twin_data(scene, truth, seed, kTwinWindowEnd, kTwinGaugeNoise, kTwinDicNoisePx);
  DicSeries& d = m.dic.front();
  std::mt19937 rng(seed + 7919u);
  std::normal_distribution<double> noise(0.0, kTwinDicNoisePx);
  for (std::size_t f = 0; f < d.frame_time_s.size(); ++f) {
    for (std::size_t q = 0; q < d.x_px.size(); ++q) {
      double ux = 0.0, uy = 0.0;
      truth.displacement((d.x_px[q] - d.centre_px.x) * d.pixel_size_m,
                         -(d.y_px[q] - d.centre_px.y) * d.pixel_size_m,
                         d.frame_time_s[f] + time_offset_s, &ux, &uy);
      d.u_px(f, q) = ux / d.pixel_size_m + noise(rng);
      d.v_px(f, q) = -uy / d.pixel_size_m + noise(rng);
    }
  }
  d.noise_sd_px = dic_noise_sd_px(d);
  return m;
}

}  // namespace kolsky::calibrate::testing
