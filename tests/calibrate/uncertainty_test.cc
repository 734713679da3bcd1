// Honest standard deviations (issue 7, docs/calibration.md "Model error"): twin experiments
// with the closed-form spring specimen (analytic_models.h). Without model error the reported
// sd matches the scatter of the estimates over noise realisations and is not inflated; with a
// known model error (a transmitted gauge reading 3 % high, which the forward model does not
// have) the noise-only sd puts
// the truth many sd away, the segment-consistency check detects it and the inflated sd covers
// the truth within two sd.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analytic_models.h"
#include "kolsky/calibrate/calibrator.h"

namespace kolsky::calibrate {
namespace {

using testing::SpringModel;
using testing::SpringShot;
using testing::SpringSpecimen;

constexpr double kSigmaCoverage = 2.0;  // truth within two reported standard deviations
constexpr double kGaugeNoise = 2e-6;    // strain
constexpr double kDicNoisePx = 0.02;
constexpr double kPixel = 1e-4;
constexpr double kFrameInterval = 2e-6;
// The known model error: the transmitted gauge reads 3 % high (a gauge-factor or bar-modulus
// error), which the forward model does not have.
constexpr double kTransmittedGaugeError = 1.03;
constexpr int kRealisations = 30;
// Sample sd of kRealisations estimates has a relative scatter of about 1 / sqrt(2 (N - 1)) =
// 13 %; 0.3 is more than two of those.
constexpr double kSdRatioTolerance = 0.3;
constexpr double kMaxNoiseOnlyScale = 1.05;  // reduced chi-square floor at 1, no inflation

GaugeSeries gauge(const SimulatedShot& shot, GaugeChannel c, double scale, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, kGaugeNoise);
  GaugeSeries s;
  s.name = channel_name(c);
  s.channel = c;
  for (double t = -20e-6; t <= 160e-6; t += 0.5e-6) {
    s.time_s.push_back(t);
    s.value.push_back(scale * shot.gauge(c, t) + noise(rng));
  }
  s.window_start_s = 0.0;
  s.window_end_s = 160e-6;
  s.noise_sd = baseline_noise_sd(s.time_s, s.value, 0.0);
  return s;
}

// 7 x 5 points over the 20 mm specimen, 60 frames.
DicSeries dic(const SimulatedShot& shot, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, kDicNoisePx);
  DicSeries d;
  d.centre_px = {462.0, 384.0};
  d.pixel_size_m = kPixel;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 5; ++j) {
      d.x_px.push_back(d.centre_px.x + (-9e-3 + 3e-3 * i) / kPixel);
      d.y_px.push_back(d.centre_px.y - (-9e-3 + 4.5e-3 * j) / kPixel);
    }
  }
  const int frames = 60, n = static_cast<int>(d.x_px.size());
  d.u_px.resize(frames, n);
  d.v_px.resize(frames, n);
  d.valid.setOnes(frames, n);
  for (int f = 0; f < frames; ++f) {
    d.frame_time_s.push_back(f * kFrameInterval);
    for (int q = 0; q < n; ++q) {
      double ux = 0.0, uy = 0.0;
      shot.displacement((d.x_px[q] - d.centre_px.x) * kPixel, -(d.y_px[q] - d.centre_px.y) * kPixel,
                        d.frame_time_s[f], &ux, &uy);
      d.u_px(f, q) = ux / kPixel + noise(rng);
      d.v_px(f, q) = -uy / kPixel + noise(rng);
    }
  }
  d.noise_sd_px = dic_noise_sd_px(d);
  return d;
}

Measurements twin_data(double transmitted_scale, unsigned seed) {
  std::mt19937 rng(seed);
  const SpringShot truth(SpringSpecimen{}, 44.9e9);
  Measurements m;
  m.gauges.push_back(gauge(truth, GaugeChannel::reflected, 1.0, rng));
  m.gauges.push_back(gauge(truth, GaugeChannel::transmitted, transmitted_scale, rng));
  m.dic.push_back(dic(truth, rng));
  return m;
}

std::vector<Parameter> kn_only(double start) {
  Parameter kn;
  kn.name = "kn_factor";
  kn.scale = Scale::log;
  kn.value = start;
  kn.lower = 0.1;
  kn.upper = 10.0;
  kn.free = true;
  return {kn};
}

TEST(Uncertainty, WithoutModelErrorTheSdMatchesTheScatterAndIsNotInflated) {
  const SpringModel model;
  double sum = 0.0, sum2 = 0.0, reported = 0.0;
  int detected = 0;
  for (int k = 0; k < kRealisations; ++k) {
    const Summary s = calibrate(model, twin_data(1.0, 100 + k), kn_only(1.3), Options{});
    ASSERT_EQ(s.termination, Termination::converged) << s.message;
    ASSERT_TRUE(s.uncertainty.computed) << s.uncertainty.message;
    const double kn = s.parameters[0].value;
    sum += kn;
    sum2 += kn * kn;
    reported += s.uncertainty.sd[0] / kRealisations;
    detected += s.uncertainty.model_error_detected ? 1 : 0;
    EXPECT_LE(s.uncertainty.residual_scale, kMaxNoiseOnlyScale);
    EXPECT_GT(s.uncertainty.consistency_dof, 0);
  }
  const double mean = sum / kRealisations;
  const double scatter = std::sqrt((sum2 - kRealisations * mean * mean) / (kRealisations - 1));
  std::printf("noise only: mean kn %.6f, scatter %.3g, mean reported sd %.3g, flagged %d/%d\n",
              mean, scatter, reported, detected, kRealisations);
  EXPECT_NEAR(reported / scatter, 1.0, kSdRatioTolerance);
  // At p = 0.05 about 1.5 of 30 realisations are flagged by chance; more than 5 would mean the
  // check fires on noise.
  EXPECT_LE(detected, 5);
}

TEST(Uncertainty, KnownModelErrorIsDetectedAndTheInflatedSdCoversTheTruth) {
  const SpringModel model;
  const Measurements data = twin_data(kTransmittedGaugeError, 7);
  // The noise-only covariance: the truth lies many sd away (the demo's symptom).
  Options plain;
  plain.consistency_segments = 1;
  const Summary naive = calibrate(model, data, kn_only(1.3), plain);
  ASSERT_EQ(naive.termination, Termination::converged) << naive.message;
  const double kn_naive = naive.parameters[0].value;
  EXPECT_GT(std::abs(kn_naive - 1.0), kSigmaCoverage * naive.uncertainty.sd[0])
      << "the model error must bias the fit beyond the noise-only sd for this test to mean "
         "anything";
  EXPECT_FALSE(naive.uncertainty.model_error_detected);
  // With the consistency check the same fit reports the disagreement and a wider sd.
  const Summary s = calibrate(model, data, kn_only(1.3), Options{});
  ASSERT_EQ(s.termination, Termination::converged) << s.message;
  ASSERT_TRUE(s.uncertainty.computed);
  const double kn = s.parameters[0].value;
  std::printf(
      "model error: kn %.5f, naive sd %.3g (%.1f sd off), inflated sd %.3g (%.2f sd off), "
      "chi2 %.1f / %d dof, scale %.2f\n",
      kn, naive.uncertainty.sd[0], std::abs(kn_naive - 1.0) / naive.uncertainty.sd[0],
      s.uncertainty.sd[0], std::abs(kn - 1.0) / s.uncertainty.sd[0],
      s.uncertainty.consistency_chi_square, s.uncertainty.consistency_dof,
      s.uncertainty.model_error_scale);
  EXPECT_TRUE(s.uncertainty.model_error_detected) << s.uncertainty.message;
  EXPECT_GT(s.uncertainty.model_error_scale, 1.0);
  EXPECT_NE(s.uncertainty.message.find("model error"), std::string::npos);
  EXPECT_LT(std::abs(kn - 1.0), kSigmaCoverage * s.uncertainty.sd[0]);
}

}  // namespace
}  // namespace kolsky::calibrate
