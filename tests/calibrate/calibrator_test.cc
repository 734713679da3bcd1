// Twin experiments with closed-form forward models (analytic_models.h): the truth is known.
#include "kolsky/calibrate/calibrator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <random>

#include "analytic_models.h"

namespace kolsky::calibrate {
namespace {

using testing::SpringModel;
using testing::SpringShot;
using testing::SpringSpecimen;
using testing::WavyModel;

constexpr double kRecoveryTolerance = 0.02;  // relative, issue 7
constexpr double kSigmaCoverage = 2.0;       // truth within two reported standard deviations
constexpr double kFrameInterval = 2e-6;      // camera at 5e5 fps
constexpr double kPixel = 1e-4;              // 0.1 mm per pixel
constexpr double kGaugeNoise = 2e-6;         // strain, a realistic gauge noise level
constexpr double kDicNoisePx = 0.02;         // a realistic DIC noise level

// Noisy gauge series of `shot` from -20 us (pre-pulse baseline) to 160 us at 0.5 us.
GaugeSeries make_gauge(const SimulatedShot& shot, GaugeChannel c, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, kGaugeNoise);
  GaugeSeries s;
  s.name = channel_name(c);
  s.channel = c;
  for (double t = -20e-6; t <= 160e-6; t += 0.5e-6) {
    s.time_s.push_back(t);
    s.value.push_back(shot.gauge(c, t) + noise(rng));
  }
  s.window_start_s = 0.0;
  s.window_end_s = 160e-6;
  s.noise_sd = baseline_noise_sd(s.time_s, s.value, 0.0);
  return s;
}

// DIC points on a grid over [-hx, hx] x [-hy, hy] (specimen frame at nominal placement),
// frames at camera times; simulated at camera time + time_offset and material points at
// offset + nominal position * pixel_scale.
DicSeries make_dic(const SimulatedShot& shot, double hx, double hy, int nx, int ny, int frames,
                   double time_offset, double offset_x, double offset_y, double pixel_scale,
                   std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, kDicNoisePx);
  DicSeries d;
  d.centre_px = {462.0, 384.0};
  d.pixel_size_m = kPixel;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x = -hx + 2.0 * hx * i / (nx - 1);
      const double y = -hy + 2.0 * hy * j / (ny - 1);
      d.x_px.push_back(d.centre_px.x + x / kPixel);
      d.y_px.push_back(d.centre_px.y - y / kPixel);
    }
  }
  const int n = static_cast<int>(d.x_px.size());
  d.u_px.resize(frames, n);
  d.v_px.resize(frames, n);
  d.valid.setOnes(frames, n);
  const double p = kPixel * pixel_scale;
  for (int f = 0; f < frames; ++f) {
    d.frame_time_s.push_back(f * kFrameInterval);
    for (int q = 0; q < n; ++q) {
      const double x = offset_x + (d.x_px[q] - d.centre_px.x) * p;
      const double y = offset_y - (d.y_px[q] - d.centre_px.y) * p;
      double ux = 0.0, uy = 0.0;
      shot.displacement(x, y, d.frame_time_s[f] + time_offset, &ux, &uy);
      d.u_px(f, q) = ux / p + noise(rng);
      d.v_px(f, q) = -uy / p + noise(rng);
    }
  }
  d.noise_sd_px = dic_noise_sd_px(d);
  return d;
}

std::vector<Parameter> spring_parameters(double kn_start) {
  Parameter kn;
  kn.name = "kn_factor";
  kn.scale = Scale::log;
  kn.value = kn_start;
  kn.lower = 0.1;
  kn.upper = 10.0;
  kn.free = true;
  Parameter e;
  e.name = "youngs_modulus";
  e.unit = "Pa";
  e.scale = Scale::log;
  e.value = 44.9e9;
  e.lower = 1e9;
  e.upper = 1e12;
  Parameter dt;
  dt.name = "time_offset";
  dt.unit = "s";
  dt.role = Role::comparison;
  dt.typical = 1e-6;
  dt.value = 0.0;
  dt.lower = -20e-6;
  dt.upper = 20e-6;
  dt.fd_step = 1e-3;
  return {kn, e, dt};
}

// The elastic twin: truth kn_factor = 1 and a camera 3.3 us late on the gauge clock.
struct ElasticTwin {
  static constexpr double kTrueKn = 1.0;
  static constexpr double kTrueOffset = 3.3e-6;
  SpringModel model;
  Measurements data;
  ElasticTwin() {
    std::mt19937 rng(7);
    const SpringShot truth(SpringSpecimen{}, 44.9e9 * kTrueKn);
    data.gauges.push_back(make_gauge(truth, GaugeChannel::reflected, rng));
    data.gauges.push_back(make_gauge(truth, GaugeChannel::transmitted, rng));
    data.dic.push_back(make_dic(truth, 9e-3, 9e-3, 7, 5, 60, kTrueOffset, 0, 0, 1, rng));
  }
};

TEST(Noise, BaselineAndSecondDifferenceEstimatesMatchTheTrueNoise) {
  constexpr double kSd = 3e-6;
  constexpr double kTolerance = 0.1;  // relative; 2000 samples give about 3 % scatter
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, kSd);
  std::vector<double> t, v;
  for (int k = 0; k < 4000; ++k) {
    t.push_back(k * 1e-7 - 2e-4);
    v.push_back((t.back() > 0 ? 1e-3 * std::sin(2e4 * t.back()) : 0.0) + noise(rng));
  }
  EXPECT_NEAR(baseline_noise_sd(t, v, 0.0), kSd, kTolerance * kSd);
  EXPECT_NEAR(second_difference_noise_sd(v), kSd, kTolerance * kSd);
}

TEST(Calibrator, ElasticTwinRecoversStiffnessAndTimeOffsetFrom30PercentOff) {
  ElasticTwin twin;
  auto p = spring_parameters(1.3 * ElasticTwin::kTrueKn);
  find_parameter(p, "time_offset")->free = true;
  Options opt;
  opt.num_threads = 2;
  const Summary s = calibrate(twin.model, twin.data, p, opt);
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  const double kn = find_parameter(s.parameters, "kn_factor")->value;
  const double dt = find_parameter(s.parameters, "time_offset")->value;
  EXPECT_NEAR(kn, ElasticTwin::kTrueKn, kRecoveryTolerance * ElasticTwin::kTrueKn);
  EXPECT_NEAR(dt, ElasticTwin::kTrueOffset, kFrameInterval);
  ASSERT_TRUE(s.uncertainty.computed) << s.uncertainty.message;
  ASSERT_EQ(s.free_names, (std::vector<std::string>{"kn_factor", "time_offset"}));
  EXPECT_TRUE(s.uncertainty.identifiable[0] && s.uncertainty.identifiable[1]);
  EXPECT_LT(std::abs(kn - ElasticTwin::kTrueKn), kSigmaCoverage * s.uncertainty.sd[0]);
  EXPECT_LT(std::abs(dt - ElasticTwin::kTrueOffset), kSigmaCoverage * s.uncertainty.sd[1]);
  EXPECT_GT(s.uncertainty.sd[0], 0.0);
  EXPECT_TRUE(s.uncertainty.unidentified.empty());
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_EQ(s.blocks.size(), 3u);
  EXPECT_GT(s.simulations, 0);
  EXPECT_LE(s.simulations, opt.max_simulations);
  EXPECT_FALSE(s.iterations.empty());
}

TEST(Calibrator, ProductOfModulusAndStiffnessFactorIsFlaggedNotIdentifiable) {
  ElasticTwin twin;
  auto p = spring_parameters(1.3);
  find_parameter(p, "youngs_modulus")->free = true;
  const Summary s = calibrate(twin.model, twin.data, p, Options{});
  ASSERT_TRUE(s.uncertainty.computed) << s.message << " / " << s.uncertainty.message;
  ASSERT_EQ(s.uncertainty.unidentified.size(), 1u);
  const auto& dir = s.uncertainty.unidentified.front();
  ASSERT_EQ(dir.components.size(), 2u) << dir.description;
  // Only E * kn_factor enters: the null direction is ln(kn) - ln(E), components 1/sqrt(2).
  EXPECT_NEAR(std::abs(dir.components[0].second), std::sqrt(0.5), 0.05);
  EXPECT_LT(dir.components[0].second * dir.components[1].second, 0.0);
  EXPECT_FALSE(s.uncertainty.identifiable[0]);
  EXPECT_FALSE(s.uncertainty.identifiable[1]);
  EXPECT_TRUE(std::isnan(s.uncertainty.sd[0]));
  EXPECT_NE(dir.description.find("kn_factor"), std::string::npos);
  EXPECT_NE(dir.description.find("youngs_modulus"), std::string::npos);
  // The measurable product is still recovered.
  const double product = find_parameter(s.parameters, "kn_factor")->value *
                         find_parameter(s.parameters, "youngs_modulus")->value;
  EXPECT_NEAR(product, 44.9e9, kRecoveryTolerance * 44.9e9);
}

TEST(Calibrator, PlacementAndTimeOffsetRecoveredWithinOneFrameAndATenthOfAPixel) {
  constexpr double kPlacementTolerancePx = 0.1;
  constexpr double kScaleTolerance = 1e-3;
  const double truth_dt = -2.7e-6, truth_x = 0.43e-3, truth_y = -0.21e-3, truth_s = 1.004;
  WavyModel model;
  std::mt19937 rng(11);
  auto shot = model.run({}).shot;
  Measurements data;
  data.dic.push_back(
      make_dic(*shot, 8e-3, 8e-3, 9, 9, 30, truth_dt, truth_x, truth_y, truth_s, rng));
  std::vector<Parameter> p;
  for (const char* name : {"time_offset", "offset_x", "offset_y", "pixel_scale"}) {
    Parameter q;
    q.name = name;
    q.role = Role::comparison;
    q.typical = std::string(name) == "time_offset" ? 1e-6 : (name[0] == 'o' ? 1e-4 : 0.01);
    q.value = std::string(name) == "pixel_scale" ? 1.0 : 0.0;
    q.lower = q.value - 20 * q.typical;
    q.upper = q.value + 20 * q.typical;
    q.fd_step = 1e-3;
    q.free = true;
    p.push_back(q);
  }
  const Summary s = calibrate(model, data, p, Options{});
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  EXPECT_NEAR(find_parameter(s.parameters, "time_offset")->value, truth_dt, kFrameInterval);
  EXPECT_NEAR(find_parameter(s.parameters, "offset_x")->value, truth_x,
              kPlacementTolerancePx * kPixel);
  EXPECT_NEAR(find_parameter(s.parameters, "offset_y")->value, truth_y,
              kPlacementTolerancePx * kPixel);
  EXPECT_NEAR(find_parameter(s.parameters, "pixel_scale")->value, truth_s, kScaleTolerance);
  EXPECT_EQ(s.simulations, 1);  // comparison parameters need no further forward run
}

TEST(Calibrator, StartOutsideBoundsIsRefusedWithTheParameterNamed) {
  ElasticTwin twin;
  auto p = spring_parameters(20.0);
  const Summary s = calibrate(twin.model, twin.data, p, Options{});
  EXPECT_EQ(s.termination, Termination::invalid_start);
  EXPECT_NE(s.message.find("kn_factor"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("outside its bounds"), std::string::npos) << s.message;
  EXPECT_EQ(s.simulations, 0);
  EXPECT_FALSE(s.converged());
}

TEST(Calibrator, FailedStartRunStopsWithTheModelsReason) {
  ElasticTwin twin;
  twin.model.fail_above = 1.2;
  const Summary s = calibrate(twin.model, twin.data, spring_parameters(1.3), Options{});
  EXPECT_EQ(s.termination, Termination::invalid_start);
  EXPECT_NE(s.message.find("diverged"), std::string::npos) << s.message;
}

TEST(Calibrator, NaNInATrialStepRejectsTheStepAndTheFitContinues) {
  ElasticTwin twin;
  // Run 1 is the start, runs 2-3 the central differences, run 4 the first trial step.
  twin.model.nan_run = 4;
  Options opt;
  opt.num_threads = 1;
  const Summary s = calibrate(twin.model, twin.data, spring_parameters(1.3), opt);
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  EXPECT_NEAR(find_parameter(s.parameters, "kn_factor")->value, 1.0, kRecoveryTolerance);
  const bool rejected = std::any_of(s.iterations.begin(), s.iterations.end(),
                                    [](const IterationRecord& r) { return !r.step_accepted; });
  EXPECT_TRUE(rejected);
  EXPECT_EQ(s.failed_simulations, 1);
}

TEST(Calibrator, FailureOnBothSidesOfADifferenceStopsWithAClearReason) {
  ElasticTwin twin;
  twin.model.fail_above = 1.3;  // the start 1.3 runs, its + side fails
  twin.model.nan_run = 2;       // and the - side gives NaN
  const Summary s = calibrate(twin.model, twin.data, spring_parameters(1.3), Options{});
  EXPECT_EQ(s.termination, Termination::failed);
  EXPECT_NE(s.message.find("both sides"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("kn_factor"), std::string::npos) << s.message;
}

TEST(Calibrator, BudgetKeepsTheBestPointMarkedNotConverged) {
  ElasticTwin twin;
  Options opt;
  opt.max_simulations = 5;  // start + one Jacobian + one trial; the next Jacobian is refused
  const Summary s = calibrate(twin.model, twin.data, spring_parameters(1.3), opt);
  EXPECT_EQ(s.termination, Termination::budget_exhausted) << s.message;
  EXPECT_FALSE(s.converged());
  EXPECT_LE(s.simulations, opt.max_simulations);
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_LT(std::abs(find_parameter(s.parameters, "kn_factor")->value - 1.0), 0.3);
}

TEST(Calibrator, InterruptKeepsTheBestPointMarkedNotConverged) {
  ElasticTwin twin;
  std::atomic<bool> stop{false};
  Options opt;
  opt.interrupt = &stop;
  int calls = 0;
  const Summary s =
      calibrate(twin.model, twin.data, spring_parameters(1.3), opt, [&](const IterationRecord& r) {
        if (r.iteration >= 1) stop = true;
        ++calls;
      });
  EXPECT_EQ(s.termination, Termination::interrupted) << s.message;
  EXPECT_GE(calls, 2);
  EXPECT_LT(s.final_cost, s.initial_cost);
}

TEST(Calibrator, StagedFitRunsElasticFirstThenAllAndFlagsAParameterWithoutEffect) {
  ElasticTwin twin;
  auto p = spring_parameters(1.3);
  // The spring model ignores tensile_strength: stage 1 fits kn_factor on t < 60 us, stage 2
  // both on all data, and tensile_strength must come out as not identifiable.
  Parameter extra;
  extra.name = "tensile_strength";
  extra.unit = "Pa";
  extra.scale = Scale::log;
  extra.value = 12.8e6;
  extra.lower = 1e6;
  extra.upper = 1e8;
  extra.free = true;
  p.push_back(extra);
  Options opt;
  opt.staged = true;
  opt.pre_fracture_end_s = 60e-6;
  const Summary s = calibrate(twin.model, twin.data, p, opt);
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  EXPECT_NEAR(find_parameter(s.parameters, "kn_factor")->value, 1.0, kRecoveryTolerance);
  ASSERT_FALSE(s.iterations.empty());
  EXPECT_EQ(s.iterations.front().stage, 1);
  EXPECT_EQ(s.iterations.back().stage, 2);
  ASSERT_EQ(s.free_names, (std::vector<std::string>{"kn_factor", "tensile_strength"}));
  EXPECT_TRUE(s.uncertainty.identifiable[0]);
  EXPECT_FALSE(s.uncertainty.identifiable[1]);
  ASSERT_EQ(s.uncertainty.unidentified.size(), 1u);
  EXPECT_EQ(s.uncertainty.unidentified[0].components.size(), 1u);
}

// The reflected series as `kolsky pulses` cuts it from the incident-bar gauge when the pulse
// is longer than the round trip: the gauge record eps_i(g + lag) + eps_r(g - lag) sampled at
// gauge time g = t + lag, lag = round_trip / 2 (issue 8's demo bug: the tail of the incident
// pulse sits at the start of the measured reflected pulse).
GaugeSeries reflected_from_incident_gauge(const SimulatedShot& shot, double round_trip_s,
                                          std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, kGaugeNoise);
  const double lag = 0.5 * round_trip_s;
  auto gauge_record = [&](double g) {
    return shot.gauge(GaugeChannel::incident, g + lag) +
           shot.gauge(GaugeChannel::reflected, g - lag);
  };
  GaugeSeries s;
  s.name = "reflected";
  s.channel = GaugeChannel::reflected;
  for (double t = -20e-6; t <= 160e-6; t += 0.5e-6) {
    s.time_s.push_back(t);
    s.value.push_back(gauge_record(t + lag) + noise(rng));
  }
  s.window_start_s = -20e-6;
  s.window_end_s = 160e-6;
  s.noise_sd = kGaugeNoise;
  s.incident_overlap_s = round_trip_s;
  return s;
}

TEST(Calibrator, IncidentTailInTheReflectedRecordIsModelledAndTheTruthFitsWithinNoise) {
  constexpr double kRoundTrip = 80e-6;         // shorter than the 100 us pulse: 20 us overlap
  constexpr double kNoiseLevelsAtTruth = 1.3;  // rms of normalised residuals at the truth
  std::mt19937 rng(11);
  const SpringShot truth(SpringSpecimen{}, 44.9e9);
  Measurements data;
  data.gauges.push_back(reflected_from_incident_gauge(truth, kRoundTrip, rng));
  data.gauges.push_back(make_gauge(truth, GaugeChannel::transmitted, rng));
  SpringModel model;
  Options opt;
  opt.num_threads = 2;
  // At the truth every block fits within its noise.
  Options once = opt;
  once.max_simulations = 1;
  const Summary at_truth = calibrate(model, data, spring_parameters(1.0), once);
  ASSERT_EQ(at_truth.blocks.size(), 2u);
  for (const auto& b : at_truth.blocks) EXPECT_LT(b.rms_start, kNoiseLevelsAtTruth) << b.name;
  // Without the superposition the same data misfit by many noise levels at the truth.
  Measurements plain = data;
  plain.gauges[0].incident_overlap_s = 0.0;
  const Summary naive = calibrate(model, plain, spring_parameters(1.0), once);
  EXPECT_GT(naive.blocks[0].rms_start, 10.0 * kNoiseLevelsAtTruth);
  // And the fit from 30 % off recovers the truth.
  const Summary s = calibrate(model, data, spring_parameters(1.3), opt);
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  const double kn = find_parameter(s.parameters, "kn_factor")->value;
  EXPECT_NEAR(kn, 1.0, kRecoveryTolerance);
  ASSERT_TRUE(s.uncertainty.computed) << s.uncertainty.message;
  EXPECT_LT(std::abs(kn - 1.0), kSigmaCoverage * s.uncertainty.sd[0]);
}

// The spring specimen breaking at t_f = kBreakTime * tensile_strength / kTrueStrength: from
// then on the transmitted wave decays with time constant kDecay (the load path is cut) and
// the reflected wave follows from the bar coupling, eps_r = eps_t - eps_i. The fracture time
// is reported as the first broken spring.
constexpr double kTrueStrength = 12.8e6;
constexpr double kBreakTime = 60e-6;
constexpr double kDecay = 5e-6;

class BreakingShot : public SimulatedShot {
 public:
  BreakingShot(double modulus_Pa, double strength_Pa)
      : elastic_(SpringSpecimen{}, modulus_Pa), t_f_(kBreakTime * strength_Pa / kTrueStrength) {}
  double gauge(GaugeChannel c, double t) const override {
    const double cut = t < t_f_ ? 1.0 : std::exp(-(t - t_f_) / kDecay);
    const double eps_t = elastic_.eps_t(t) * cut;
    switch (c) {
      case GaugeChannel::incident:
        return elastic_.eps_i(t);
      case GaugeChannel::reflected:
        return eps_t - elastic_.eps_i(t);
      case GaugeChannel::transmitted:
        return eps_t;
      case GaugeChannel::stress:
        break;
    }
    return elastic_.gauge(c, t) * cut;
  }
  void displacement(double x, double y, double t, double* ux, double* uy) const override {
    elastic_.displacement(x, y, t, ux, uy);
  }
  std::optional<double> first_fracture_time_s() const override { return t_f_; }

 private:
  SpringShot elastic_;
  double t_f_;
};

class BreakingModel : public ForwardModel {
 public:
  ForwardResult run(const ParameterValues& p) const override {
    const double kn = p.count("kn_factor") ? p.at("kn_factor") : 1.0;
    const double e = p.count("youngs_modulus") ? p.at("youngs_modulus") : 44.9e9;
    const double ft = p.count("tensile_strength") ? p.at("tensile_strength") : kTrueStrength;
    return {ForwardStatus::ok, "", std::make_shared<BreakingShot>(e * kn, ft)};
  }
};

TEST(Calibrator, StagedElasticStageUsesOnlyTheRecordBeforeTheFirstBreak) {
  std::mt19937 rng(21);
  const BreakingShot truth(44.9e9, kTrueStrength);
  Measurements data;
  data.gauges.push_back(make_gauge(truth, GaugeChannel::reflected, rng));
  data.gauges.push_back(make_gauge(truth, GaugeChannel::transmitted, rng));
  const BreakingModel model;
  auto p = spring_parameters(1.3);
  Parameter ft = catalogue_parameter("tensile_strength", 0.8 * kTrueStrength);
  ft.free = true;
  p.push_back(ft);

  // The post-fracture record biases the stiffness: kn_factor alone on all the data, with the
  // start's (wrong) strength, lands far from the truth.
  auto elastic_only = p;
  find_parameter(elastic_only, "tensile_strength")->free = false;
  const Summary biased = calibrate(model, data, elastic_only, Options{});
  const double kn_biased = find_parameter(biased.parameters, "kn_factor")->value;
  EXPECT_GT(std::abs(kn_biased - 1.0), 2.0 * kRecoveryTolerance) << kn_biased;

  // Staged: the window ends at the start run's first break (48 us, before the true 60 us),
  // so stage 1 sees only intact-specimen data and finds kn_factor; stage 2 then finds both.
  Options opt;
  opt.staged = true;
  const Summary s = calibrate(model, data, p, opt);
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  EXPECT_NE(s.message.find("before 48 us"), std::string::npos) << s.message;
  const IterationRecord* last_stage1 = nullptr;
  for (const auto& r : s.iterations) {
    if (r.stage == 1 && r.step_accepted) last_stage1 = &r;
  }
  ASSERT_NE(last_stage1, nullptr);
  ASSERT_EQ(last_stage1->values.size(), 1u);  // kn_factor only
  EXPECT_NEAR(last_stage1->values[0], 1.0, kRecoveryTolerance);
  EXPECT_NEAR(find_parameter(s.parameters, "kn_factor")->value, 1.0, kRecoveryTolerance);
  EXPECT_NEAR(find_parameter(s.parameters, "tensile_strength")->value / kTrueStrength, 1.0,
              kRecoveryTolerance);
  std::printf("staged: all-data elastic fit kn %.4f; stage 1 kn %.4f; final kn %.4f, f_t %.4g\n",
              kn_biased, last_stage1->values[0], find_parameter(s.parameters, "kn_factor")->value,
              find_parameter(s.parameters, "tensile_strength")->value);
}

}  // namespace
}  // namespace kolsky::calibrate
