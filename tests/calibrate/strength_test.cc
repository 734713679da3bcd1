// Strength twin with a closed-form model: a shot that samples the extended Mohr-Coulomb
// envelope (Eq. 5) along a pressure ramp. Over a wide pressure range a, b and k are each
// recovered; over a narrow one only a + b and b k are measurable and the fit says so.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "kolsky/calibrate/calibrator.h"

namespace kolsky::calibrate {
namespace {

constexpr double kStrengthTolerance = 0.05;  // relative, issue 7
constexpr double kHel = 4.5e9, kNu = 0.22;
constexpr double kRamp = 100e-6;
constexpr int kShearBreaks = 50;
constexpr double kSigmaCoverage = 2.0;

// tau(P) = tau_HEL (a + b exp(-k P / P_HEL)), P_HEL = HEL (1 + nu) / (3 (1 - nu)),
// tau_HEL = HEL (1 - 2 nu) / (2 (1 - nu)); P rises linearly to p_max over kRamp.
class EnvelopeShot : public SimulatedShot {
 public:
  EnvelopeShot(double a, double b, double k, double p_max) : a_(a), b_(b), k_(k), p_(p_max) {}
  double gauge(GaugeChannel, double t) const override {
    const double p_hel = kHel * (1 + kNu) / (3 * (1 - kNu));
    const double tau_hel = kHel * (1 - 2 * kNu) / (2 * (1 - kNu));
    const double p = p_ * std::clamp(t / kRamp, 0.0, 1.0);
    return tau_hel * (a_ + b_ * std::exp(-k_ * p / p_hel));
  }
  void displacement(double, double, double, double* ux, double* uy) const override {
    *ux = *uy = 0.0;
  }
  // The shot "breaks in shear" at kShearBreaks pressures spread evenly over the ramp, for the
  // calibrator's Eq. (5) envelope check (Options::envelope_min_relative_singular_value).
  std::optional<FractureRecord> fracture_record() const override {
    FractureRecord r;
    for (int i = 0; i < kShearBreaks; ++i)
      r.shear_pressures_Pa.push_back(p_ * i / (kShearBreaks - 1));
    r.shear = kShearBreaks;
    r.envelope_pressure_scale_Pa = kHel * (1 + kNu) / (3 * (1 - kNu));
    r.envelope_stress_scale_Pa = kHel * (1 - 2 * kNu) / (2 * (1 - kNu));
    return r;
  }

 private:
  double a_, b_, k_, p_;
};

class EnvelopeModel : public ForwardModel {
 public:
  explicit EnvelopeModel(double p_max) : p_(p_max) {}
  ForwardResult run(const ParameterValues& v) const override {
    return {ForwardStatus::ok, "",
            std::make_shared<EnvelopeShot>(v.at("a"), v.at("b"), v.at("k"), p_)};
  }

 private:
  double p_;
};

Summary fit_envelope(double p_max_over_p_hel, const Options& options = {}, unsigned seed = 2) {
  const double p_hel = kHel * (1 + kNu) / (3 * (1 - kNu));
  const EnvelopeModel model(p_max_over_p_hel * p_hel);
  const EnvelopeShot truth(1.15, -1.06, 1.78, p_max_over_p_hel * p_hel);
  std::mt19937 rng(seed);
  const double tau_hel = kHel * (1 - 2 * kNu) / (2 * (1 - kNu));
  std::normal_distribution<double> noise(0.0, 2e-3 * tau_hel);
  GaugeSeries g;
  g.name = "stress";
  g.channel = GaugeChannel::stress;
  for (double t = 0.0; t <= kRamp; t += 0.5e-6) {
    g.time_s.push_back(t);
    g.value.push_back(truth.gauge(GaugeChannel::stress, t) + noise(rng));
  }
  g.window_end_s = kRamp;
  g.noise_sd = second_difference_noise_sd(g.value);
  Measurements data;
  data.gauges.push_back(g);
  std::vector<Parameter> p;
  for (auto [name, start] : {std::pair{"a", 1.5}, {"b", -0.75}, {"k", 2.3}}) {
    Parameter q;
    q.name = name;
    q.value = start;
    q.lower = name == std::string("b") ? -5.0 : 0.05;
    q.upper = name == std::string("b") ? -0.05 : 5.0;
    q.free = true;
    p.push_back(q);
  }
  return calibrate(model, data, p, options);
}

TEST(Strength, WidePressureRangeRecoversABAndKWithin5Percent) {
  const Summary s = fit_envelope(3.0);
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  EXPECT_NEAR(find_parameter(s.parameters, "a")->value, 1.15, kStrengthTolerance * 1.15);
  EXPECT_NEAR(find_parameter(s.parameters, "b")->value, -1.06, kStrengthTolerance * 1.06);
  EXPECT_NEAR(find_parameter(s.parameters, "k")->value, 1.78, kStrengthTolerance * 1.78);
  ASSERT_TRUE(s.uncertainty.computed);
  EXPECT_TRUE(s.uncertainty.unidentified.empty());
}

TEST(Strength, NarrowPressureRangeFlagsTheEnvelopeConstantsAsNotIdentifiable) {
  // P <= 0.02 P_HEL: tau ~ tau_HEL ((a + b) - b k P*), two numbers for three constants.
  const Summary s = fit_envelope(0.02);
  ASSERT_TRUE(s.uncertainty.computed)
      << termination_name(s.termination) << ": " << s.message << " / " << s.uncertainty.message
      << " sims " << s.simulations;
  ASSERT_FALSE(s.uncertainty.unidentified.empty());
  int flagged = 0;
  for (bool ok : s.uncertainty.identifiable) flagged += ok ? 0 : 1;
  EXPECT_GE(flagged, 2);
  // The measurable combination a + b is still found.
  const double sum =
      find_parameter(s.parameters, "a")->value + find_parameter(s.parameters, "b")->value;
  EXPECT_NEAR(sum, 1.15 - 1.06, 0.01);
}

// The envelope check on its own (the finite-difference identifiability tests switched off):
// it flags a, b, k over P <= 0.02 P_HEL, naming Eq. 5, stays silent over P <= 3 P_HEL, and
// switched off flags nothing.
TEST(Strength, EnvelopeCheckFlagsANarrowPressureRangeOnItsOwnAndNotAWideOne) {
  Options opt;
  opt.min_relative_singular_value = 0.0;
  opt.max_identifiable_sd = 1e30;
  const Summary narrow = fit_envelope(0.02, opt);
  ASSERT_TRUE(narrow.uncertainty.computed) << narrow.uncertainty.message;
  std::printf("narrow, envelope check alone: %s (%s), %d simulations; %s\n",
              termination_name(narrow.termination), narrow.message.c_str(), narrow.simulations,
              narrow.uncertainty.message.c_str());
  ASSERT_EQ(narrow.uncertainty.unidentified.size(), 1u);
  const std::string& text = narrow.uncertainty.unidentified[0].description;
  EXPECT_NE(text.find("Eq. 5"), std::string::npos) << text;
  for (std::size_t j = 0; j < narrow.free_names.size(); ++j) {
    EXPECT_FALSE(narrow.uncertainty.identifiable[j]) << narrow.free_names[j] << ": " << text;
    EXPECT_TRUE(std::isnan(narrow.uncertainty.sd[j]));
  }
  const Summary wide = fit_envelope(3.0, opt);
  ASSERT_TRUE(wide.uncertainty.computed);
  EXPECT_TRUE(wide.uncertainty.unidentified.empty());
  opt.envelope_min_relative_singular_value = 0.0;
  const Summary off = fit_envelope(0.02, opt);
  ASSERT_TRUE(off.uncertainty.computed);
  EXPECT_TRUE(off.uncertainty.unidentified.empty());
}

// Over P <= 0.02 P_HEL a, b, k are flagged, but the envelope quantities the shot determines
// are derived with an sd by the delta method over the covariance with the envelope's null
// direction projected out (DerivedQuantity): tau_s at the median break pressure P*, the
// cohesion tau_HEL (a + b) and the initial slope -b k tau_HEL / P_HEL. On this smooth model the
// Jacobian is exact, so the truth must lie within two sd in each of several noise realisations,
// and the reported sd must match the scatter of the estimates.
TEST(Strength, NarrowPressureRangeDerivesTauAtPStarCohesionAndSlopeWithHonestSd) {
  constexpr unsigned kRealisations = 8;
  constexpr double kSdScatterRatioTolerance = 0.5;  // |mean sd / rms error - 1| (8 samples)
  constexpr double kSecantRatioTolerance = 0.1;
  const double p_hel = kHel * (1 + kNu) / (3 * (1 - kNu));
  const double tau_hel = kHel * (1 - 2 * kNu) / (2 * (1 - kNu));
  const double p_max = 0.02 * p_hel;
  // The fracture record's 50 breaks are spread evenly over [0, p_max]: their median is p_max / 2.
  const double p_star = 0.5 * p_max;
  const double truth[] = {tau_hel * (1.15 - 1.06 * std::exp(-1.78 * p_star / p_hel)),
                          tau_hel * (1.15 - 1.06), 1.06 * 1.78 * tau_hel / p_hel};
  const char* names[] = {"shear_strength_at_p_star", "cohesion", "initial_pressure_slope"};
  double sum_sd[3] = {0, 0, 0}, sum_err2[3] = {0, 0, 0};
  for (unsigned seed = 1; seed <= kRealisations; ++seed) {
    const Summary s = fit_envelope(0.02, {}, seed);
    ASSERT_TRUE(s.uncertainty.computed) << s.message;
    ASSERT_FALSE(s.uncertainty.unidentified.empty());
    EXPECT_NEAR(s.uncertainty.representative_shear_pressure_Pa, p_star, 1e-6 * p_star);
    ASSERT_EQ(s.uncertainty.derived.size(), 3u);
    for (int q = 0; q < 3; ++q) {
      const DerivedQuantity& d = s.uncertainty.derived[q];
      ASSERT_EQ(d.name, names[q]);
      ASSERT_TRUE(d.determined) << d.name << " component " << d.undetermined_component;
      EXPECT_NEAR(d.value, truth[q], kSigmaCoverage * d.sd) << d.name << ", seed " << seed;
      EXPECT_NEAR(d.value / truth[q], 1.0, kStrengthTolerance) << d.name << ", seed " << seed;
      // The model is smooth: the cost rises over +-2 sd as the Gauss-Newton model says, so the
      // secant check measures the ratio near 1 and does not widen the sd.
      EXPECT_NEAR(d.secant_curvature_ratio, 1.0, kSecantRatioTolerance) << d.name;
      EXPECT_LT(d.secant_scale, 1.0 + kSecantRatioTolerance) << d.name;
      sum_sd[q] += d.sd;
      sum_err2[q] += std::pow(d.value - truth[q], 2);
    }
  }
  for (int q = 0; q < 3; ++q) {
    const double mean_sd = sum_sd[q] / kRealisations;
    const double rms_err = std::sqrt(sum_err2[q] / kRealisations);
    std::printf("%s: mean sd %.4g, rms error %.4g over %u realisations (truth %.4g)\n", names[q],
                mean_sd, rms_err, kRealisations, truth[q]);
    EXPECT_NEAR(mean_sd / rms_err, 1.0, kSdScatterRatioTolerance) << names[q];
  }
}

}  // namespace
}  // namespace kolsky::calibrate
