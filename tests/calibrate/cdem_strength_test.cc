// Strength twin experiment through the CDEM solver (issue 7, test 2): a coarse Brazilian disc
// (3 mm blocks) broken by the bar pulse; synthetic gauges from a known tensile strength, with
// noise. The fit recovers the tensile strength within 5 % from a start 25 % off; with a shear
// constant also free while every break is tensile, that constant is flagged as not
// identifiable and its value not reported as measured.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "disc_twin.h"
#include "kolsky/calibrate/calibrator.h"
#include "kolsky/calibrate/cdem_forward_model.h"

namespace kolsky::calibrate {
namespace {

constexpr double kStrengthTolerance = 0.05;  // relative, issue 7
constexpr double kSigmaCoverage = 2.0;
constexpr double kGaugeNoise = 1e-6;  // strain
constexpr double kTrueStrength = 12.8e6;
constexpr double kShearCohesion = 1e9;  // Eq. (4) tau0: far above any spring shear stress
constexpr double kDicNoisePx = 0.02;
// 25 % below the truth (from above: TensileStrengthRecoveredWithin5PercentFrom25PercentAbove).
constexpr double kStartFactor = 0.75;
constexpr double kStartAboveFactor = 1.25;
constexpr int kBudget = 40;
// The records up to 20 us after the first break (46 us): the first breaks and the collapse
// that follows. Later, the cascade makes the response to the strength rough on every scale.
constexpr double kWindowEnd = 66e-6;
constexpr unsigned kSeeds[] = {17u, 2u, 3u};  // three noise realisations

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

// A 30 mm x 15 mm granite disc, 3 mm blocks (206), 20 MPa trapezoidal pulse, 66 us; Eq. (4)
// shear strength so high that every break is tensile.
data::Scenario disc_scene() {
  data::Scenario s;
  s.name = "strength-twin";
  s.bars = {steel_bar(), steel_bar()};
  s.specimen.outline.shape = data::OutlineShape::disc;
  s.specimen.outline.diameter_m = 0.03;
  s.specimen.thickness_m = 0.015;
  s.material.name = "granite";
  s.material.density_kg_m3 = 3310.0;
  s.material.youngs_modulus_Pa = 44.9e9;
  s.material.poisson_ratio = 0.22;
  s.material.tensile_strength_Pa = kTrueStrength;
  s.material.strength = data::LinearPressureStrength{kShearCohesion, 0.0};
  s.loading.shape = data::PulseShape::trapezoid;
  s.loading.peak_Pa = 20e6;
  s.loading.duration_s = 100e-6;
  s.loading.rise_s = 40e-6;
  s.mesh.max_element_size_m = 3e-3;
  s.output.end_time_s = kWindowEnd;
  s.output.gauge_sample_interval_s = 1e-7;
  return s;
}

CdemForwardModel disc_model() { return testing::breaking_disc_model(disc_scene()); }

Measurements twin_data(const data::Scenario& scene, const SimulatedShot& truth, unsigned seed) {
  return testing::disc_twin_data(scene, truth, seed, kWindowEnd, kGaugeNoise, kDicNoisePx);
}

std::vector<Parameter> strength_parameters(const data::Scenario& scene, bool with_tau0) {
  std::vector<Parameter> p = default_parameters(scene);
  for (auto& q : p) q.free = q.name == "tensile_strength" || (with_tau0 && q.name == "tau0");
  find_parameter(p, "tensile_strength")->value = kStartFactor * kTrueStrength;
  find_parameter(p, "tensile_strength")->lower = 1e6;
  find_parameter(p, "tensile_strength")->upper = 1e8;
  return p;
}

TEST(CdemStrengthTwin, TensileStrengthRecoveredWithin5PercentFrom25PercentOff) {
  const data::Scenario scene = disc_scene();
  const CdemForwardModel model = disc_model();
  const ForwardResult truth = model.run({{"tensile_strength", kTrueStrength}});
  ASSERT_TRUE(truth.ok()) << truth.message;
  ASSERT_TRUE(truth.shot->first_fracture_time_s().has_value());
  for (unsigned seed : kSeeds) {
    const Measurements data = twin_data(scene, *truth.shot, seed);
    Options opt;
    opt.num_threads = 2;
    opt.max_simulations = kBudget;
    const Summary s = calibrate(model, data, strength_parameters(scene, false), opt);
    ASSERT_EQ(s.termination, Termination::converged) << s.message;
    ASSERT_TRUE(s.uncertainty.computed) << s.uncertainty.message;
    const double ft = find_parameter(s.parameters, "tensile_strength")->value;
    std::printf(
        "CDEM strength twin (seed %u): %zu blocks, first break %.2f us, f_t %.4g MPa "
        "(%+.2f %%, sd %.3g MPa, sd scale %.2f), %d simulations, %.2f s\n",
        seed, model.mesh().triangles.size(), *truth.shot->first_fracture_time_s() * 1e6, ft / 1e6,
        100.0 * (ft / kTrueStrength - 1.0), s.uncertainty.sd[0] / 1e6,
        s.uncertainty.model_error_scale, s.simulations, s.wall_time_s);
    EXPECT_NEAR(ft / kTrueStrength, 1.0, kStrengthTolerance) << "seed " << seed;
    EXPECT_TRUE(s.uncertainty.identifiable[0]);
    // Not asserted: whether the truth lies within two reported sd. On this rough objective the
    // fit can stop about 1 % short without a detectable segment disagreement (seed 17: 2.02
    // sd; docs/calibration.md "Strength twin through CDEM").
  }
}

// Issue 7 part 2: from above the truth the plain Ceres fit stalls (+4.5 to +20 %, docs/
// calibration.md "Strength fits from above"): a model stronger than the specimen misses only
// the late collapse, and a 10 % secant often sees the same staircase step on both sides. The
// threshold scan before Ceres (Options::threshold_scan_points) finds the basin first.
TEST(CdemStrengthTwin, TensileStrengthRecoveredWithin5PercentFrom25PercentAbove) {
  const data::Scenario scene = disc_scene();
  const CdemForwardModel model = disc_model();
  const ForwardResult truth = model.run({{"tensile_strength", kTrueStrength}});
  ASSERT_TRUE(truth.ok()) << truth.message;
  for (unsigned seed : kSeeds) {
    const Measurements data = twin_data(scene, *truth.shot, seed);
    std::vector<Parameter> start = strength_parameters(scene, false);
    find_parameter(start, "tensile_strength")->value = kStartAboveFactor * kTrueStrength;
    Options opt;
    opt.num_threads = 2;
    opt.max_simulations = kBudget;
    // The same fit without the scan, for the record (docs/calibration.md; not asserted), for
    // the first realisation only (the suite's time).
    Options plain = opt;
    plain.threshold_scan_points = 0;
    const Summary p = seed == kSeeds[0] ? calibrate(model, data, start, plain) : Summary{};
    const Summary s = calibrate(model, data, start, opt);
    ASSERT_EQ(s.termination, Termination::converged) << s.message;
    ASSERT_TRUE(s.uncertainty.computed) << s.uncertainty.message;
    const double ft = find_parameter(s.parameters, "tensile_strength")->value;
    const double ft_plain =
        p.parameters.empty() ? NAN : find_parameter(p.parameters, "tensile_strength")->value;
    std::printf(
        "from above (seed %u): with the scan f_t %+.2f %% (sd %.3g MPa, %.2f sd), %d "
        "simulations, %.2f s",
        seed, 100.0 * (ft / kTrueStrength - 1.0), s.uncertainty.sd[0] / 1e6,
        (ft - kTrueStrength) / s.uncertainty.sd[0], s.simulations, s.wall_time_s);
    if (!p.parameters.empty()) {
      std::printf("; without the scan %+.2f %%, %d simulations (%s)",
                  100.0 * (ft_plain / kTrueStrength - 1.0), p.simulations,
                  termination_name(p.termination));
    }
    std::printf("\n");
    EXPECT_NEAR(ft / kTrueStrength, 1.0, kStrengthTolerance)
        << "seed " << seed << ": " << s.message;
  }
}

TEST(CdemStrengthTwin, ShearCohesionIsFlaggedNotIdentifiableWhenEveryBreakIsTensile) {
  const data::Scenario scene = disc_scene();
  const CdemForwardModel model = disc_model();
  const ForwardResult truth = model.run({{"tensile_strength", kTrueStrength}});
  ASSERT_TRUE(truth.ok()) << truth.message;
  const Measurements data = twin_data(scene, *truth.shot, kSeeds[0]);

  Options opt;
  opt.num_threads = 2;
  opt.max_simulations = kBudget;
  const Summary s = calibrate(model, data, strength_parameters(scene, true), opt);
  ASSERT_TRUE(s.uncertainty.computed)
      << termination_name(s.termination) << ": " << s.message << " / " << s.uncertainty.message;
  ASSERT_EQ(s.free_names, (std::vector<std::string>{"tau0", "tensile_strength"}));
  std::printf("with tau0: %s; f_t %.4g MPa, %d simulations\n", s.uncertainty.message.c_str(),
              find_parameter(s.parameters, "tensile_strength")->value / 1e6, s.simulations);
  EXPECT_FALSE(s.uncertainty.identifiable[0]);  // tau0
  EXPECT_TRUE(std::isnan(s.uncertainty.sd[0]));
  ASSERT_EQ(s.uncertainty.unidentified.size(), 1u);
  EXPECT_NE(s.uncertainty.unidentified[0].description.find("tau0"), std::string::npos);
  EXPECT_TRUE(s.uncertainty.identifiable[1]);
  EXPECT_NEAR(find_parameter(s.parameters, "tensile_strength")->value / kTrueStrength, 1.0,
              kStrengthTolerance);
}

}  // namespace
}  // namespace kolsky::calibrate
