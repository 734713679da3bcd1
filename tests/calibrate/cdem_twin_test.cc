// Elastic twin experiment through the CDEM solver: synthetic gauges and DIC displacements from
// a known specimen modulus, with realistic noise; the calibrator recovers the modulus from a
// start 30 % off (issue 7).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "disc_twin.h"
#include "kolsky/calibrate/calibrator.h"
#include "kolsky/calibrate/cdem_forward_model.h"

namespace kolsky::calibrate {
namespace {

constexpr double kRecoveryTolerance = 0.02;  // relative, issue 7
constexpr double kSigmaCoverage = 2.0;
constexpr double kGaugeNoise = 1e-6;  // strain
constexpr double kDicNoisePx = 0.02;
constexpr double kTrueModulus = 44.9e9;

data::Bar steel_bar() {
  data::Bar b;
  b.length_m = 2.0;
  b.diameter_m = 0.075;
  b.youngs_modulus_Pa = 210e9;
  b.poisson_ratio = 0.3;
  b.density_kg_m3 = 7800.0;
  b.gauge_distance_m = 0.5;
  return b;
}

// A coarse elastic scene: a 10 mm x 20 mm rectangle, 20 mm thick, 1.5 mm blocks, a 20 MPa
// trapezoidal pulse, 110 us.
data::Scenario coarse_scene() {
  data::Scenario s;
  s.name = "calibrate-twin";
  s.bars = {steel_bar(), steel_bar()};
  s.specimen.outline.shape = data::OutlineShape::rectangle;
  s.specimen.outline.length_m = 0.01;
  s.specimen.outline.height_m = 0.02;
  s.specimen.thickness_m = 0.02;
  s.material.name = "granite";
  s.material.density_kg_m3 = 3310.0;
  s.material.youngs_modulus_Pa = kTrueModulus;
  s.material.poisson_ratio = 0.22;
  s.material.tensile_strength_Pa = 12.8e6;
  s.loading.shape = data::PulseShape::trapezoid;
  s.loading.peak_Pa = 20e6;
  s.loading.duration_s = 100e-6;
  s.loading.rise_s = 40e-6;
  s.mesh.max_element_size_m = 1.5e-3;
  s.output.end_time_s = 110e-6;
  s.output.gauge_sample_interval_s = 1e-7;
  return s;
}

// The coarse scene's model, with one fixed step for all runs, stable up to 1.6 times the
// true modulus.
CdemForwardModel coarse_model() {
  const data::Scenario scene = coarse_scene();
  CdemOptions copt;
  CdemForwardModel probe(scene, copt);
  copt.time_step_s = 0.9 * probe.stable_time_step_s({{"youngs_modulus", 1.6 * kTrueModulus}});
  return CdemForwardModel(scene, probe.mesh(), copt);
}

// Noisy reflected and transmitted face waves and 45 DIC points x 50 frames of a truth run.
Measurements twin_data(const data::Scenario& scene, const SimulatedShot& truth) {
  std::mt19937 rng(5);
  std::normal_distribution<double> gauge_noise(0.0, kGaugeNoise), dic_noise(0.0, kDicNoisePx);
  Measurements data;
  for (GaugeChannel c : {GaugeChannel::reflected, GaugeChannel::transmitted}) {
    data.gauges.push_back(testing::noisy_face_wave(truth, c, -10e-6, 110e-6, gauge_noise, rng));
  }
  DicSeries d;
  d.centre_px = scene.camera.specimen_centre_px;
  d.pixel_size_m = scene.camera.pixel_size_m;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 9; ++j) {
      d.x_px.push_back(d.centre_px.x + (-4e-3 + 2e-3 * i) / d.pixel_size_m);
      d.y_px.push_back(d.centre_px.y - (-8e-3 + 2e-3 * j) / d.pixel_size_m);
    }
  }
  testing::sample_dic_frames(scene, truth, 50, dic_noise, rng, &d);
  data.dic.push_back(d);
  return data;
}

TEST(CdemTwin, ElasticModulusRecoveredWithin2PercentFrom30PercentOff) {
  const data::Scenario scene = coarse_scene();
  const CdemForwardModel model = coarse_model();
  ASSERT_GT(model.mesh().triangles.size(), 100u);
  const ForwardResult truth = model.run({{"youngs_modulus", kTrueModulus}});
  ASSERT_TRUE(truth.ok()) << truth.message;
  const Measurements data = twin_data(scene, *truth.shot);

  std::vector<Parameter> p = default_parameters(scene);
  for (auto& q : p) q.free = q.name == "youngs_modulus";
  find_parameter(p, "youngs_modulus")->value = 1.3 * kTrueModulus;
  Options opt;
  opt.num_threads = 2;
  opt.max_simulations = 40;
  const Summary s = calibrate(model, data, p, opt);
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  const double e = find_parameter(s.parameters, "youngs_modulus")->value;
  EXPECT_NEAR(e / kTrueModulus, 1.0, kRecoveryTolerance);
  ASSERT_TRUE(s.uncertainty.computed) << s.uncertainty.message;
  EXPECT_LT(std::abs(e - kTrueModulus), kSigmaCoverage * s.uncertainty.sd[0]);
  // A self-consistent twin has no model error: the sd must not be inflated.
  EXPECT_FALSE(s.uncertainty.model_error_detected) << s.uncertainty.message;
  std::printf("CDEM twin: %zu blocks, E %.4g GPa (sd %.3g GPa), %d simulations, %.2f s\n",
              model.mesh().triangles.size(), e / 1e9, s.uncertainty.sd[0] / 1e9, s.simulations,
              s.wall_time_s);
}

// kn_factor acts through the same effective modulus as youngs_modulus (the intact mesh's
// compliance is the blocks' plus 2 / (kn_factor * penalty) relative, model.h), so with both
// free the shot cannot tell them apart: the output must name the combination and not present
// kn_factor as measured, while the modulus, which carries almost all of the effective
// stiffness, is still recovered.
TEST(CdemTwin, ModulusAndSpringStiffnessFactorTogetherAreFlaggedNotIdentifiable) {
  const data::Scenario scene = coarse_scene();
  const CdemForwardModel model = coarse_model();
  const ForwardResult truth = model.run({{"youngs_modulus", kTrueModulus}, {"kn_factor", 1.0}});
  ASSERT_TRUE(truth.ok()) << truth.message;
  const Measurements data = twin_data(scene, *truth.shot);

  std::vector<Parameter> p = default_parameters(scene);
  for (auto& q : p) q.free = q.name == "youngs_modulus" || q.name == "kn_factor";
  find_parameter(p, "youngs_modulus")->value = 1.3 * kTrueModulus;
  find_parameter(p, "kn_factor")->value = 1.3;
  Options opt;
  opt.num_threads = 2;
  opt.max_simulations = 60;
  const Summary s = calibrate(model, data, p, opt);
  ASSERT_TRUE(s.uncertainty.computed)
      << termination_name(s.termination) << ": " << s.message << " / " << s.uncertainty.message;
  ASSERT_EQ(s.free_names, (std::vector<std::string>{"kn_factor", "youngs_modulus"}));
  ASSERT_FALSE(s.uncertainty.unidentified.empty()) << s.uncertainty.message;
  EXPECT_FALSE(s.uncertainty.identifiable[0]);  // kn_factor
  EXPECT_TRUE(std::isnan(s.uncertainty.sd[0]));
  EXPECT_NE(s.uncertainty.unidentified[0].description.find("kn_factor"), std::string::npos);
  const double e = find_parameter(s.parameters, "youngs_modulus")->value;
  EXPECT_NEAR(e / kTrueModulus, 1.0, kRecoveryTolerance);
  std::printf("CDEM twin, E and kn_factor free: %s; E %.4g GPa, kn_factor %.3f, %d simulations\n",
              s.uncertainty.unidentified[0].description.c_str(), e / 1e9,
              find_parameter(s.parameters, "kn_factor")->value, s.simulations);
}

}  // namespace
}  // namespace kolsky::calibrate
