// The predicted displacement sd (PointSolution::displacement_sd_px, the Gauss-Newton covariance)
// against the scatter the image noise really leaves, and the `imprecise` status it drives. The
// images come from the analytic speckle (render_speckle), never from the DIC's B-splines.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "dic_test_util.h"
#include "kolsky/dic/cracks.h"

namespace kolsky::dic {
namespace {

constexpr int kSize = 256;
// The predicted sd and the measured scatter of u and v over the full subsets agree within this
// factor either way (the prediction is first order in the noise and ignores the interpolation's
// own error; the scatter of some hundred overlapping subsets is itself uncertain by ~10 %).
constexpr double kSdAgreementFactor = 1.35;
constexpr double kSilentErrorPx = 0.1;  // issue 22

struct Pair {
  cv::Mat reference, deformed;
};

Pair render(const SpeckleOptions& speckle, double noise, int bit_depth, double u, double v) {
  const SpecklePattern pattern(speckle);
  RenderOptions r;
  r.width_px = r.height_px = kSize;
  r.supersampling = 2;
  r.noise_std = noise;
  r.bit_depth = bit_depth;
  r.noise_seed = 3;
  Pair p;
  p.reference = render_speckle(pattern, r);
  r.noise_seed = 4;
  p.deformed = render_speckle(pattern, r, fields::translation(u, v));
  return p;
}

Options options() {
  Options o;
  o.subset_radius_px = 15;
  o.spacing_px = 6;
  o.num_threads = 2;
  return o;
}

// For each noise level: the scatter of u and v over the full subsets, and the median predicted
// sd, agree within kSdAgreementFactor.
TEST(DisplacementSd, PredictsTheScatterOfTheNoise) {
  for (double noise : {0.02, 0.04}) {
    const Pair images = render(testing::test_speckle(kSize), noise, 8, 0.37, -0.21);
    Options o = options();
    o.max_displacement_sd_px = 0.0;  // keep every point: the test measures the prediction
    const Correlator c(images.reference, whole_frame_roi(kSize, kSize), o);
    const FrameResult r = c.correlate(images.deformed);
    std::vector<double> eu, ev, sd;
    for (const auto& p : r.field.solution) {
      if (!p || p->truncated_at_roi) continue;
      eu.push_back(p->p.u - 0.37);
      ev.push_back(p->p.v + 0.21);
      sd.push_back(p->displacement_sd_px);
    }
    ASSERT_GT(eu.size(), 500u);
    std::nth_element(sd.begin(), sd.begin() + sd.size() / 2, sd.end());
    const double predicted = sd[sd.size() / 2];
    const double su = testing::stats(eu).std, sv = testing::stats(ev).std;
    std::printf("noise %.0f %%: predicted sd %.4f px, measured std u %.4f v %.4f px (%zu points)\n",
                100 * noise, predicted, su, sv, eu.size());
    for (double measured : {su, sv}) {
      EXPECT_LT(measured, kSdAgreementFactor * predicted) << "noise " << noise;
      EXPECT_GT(measured, predicted / kSdAgreementFactor) << "noise " << noise;
    }
    EXPECT_EQ(r.summary.median_displacement_sd_px > 0.0, true);
  }
}

// A coarse, sparse speckle at 2 % noise: the half subsets at the image's edge are much less
// precise than the field; they, and only points whose subsets are cut, become `imprecise`, and
// every point still valid is within the silent-error bound. With the check off they are valid.
TEST(DisplacementSd, ImpreciseMarksCutSubsetsOfACoarseSpeckle) {
  SpeckleOptions coarse = testing::test_speckle(kSize, 31);
  coarse.spot_sigma_px = 1.6;
  coarse.spots_per_px2 = 0.06;
  const Pair images = render(coarse, 0.02, 12, 0.62, 0.18);
  const Options o = options();
  const int radius = o.subset_radius_px;
  const Correlator c(images.reference, whole_frame_roi(kSize, kSize), o);
  const FrameResult r = c.correlate(images.deformed);
  int imprecise = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k < r.field.status.size(); ++k) {
    const int x = c.grid().x_px[k], y = c.grid().y_px[k];
    const bool near_edge =
        x < radius || y < radius || x > kSize - 1 - radius || y > kSize - 1 - radius;
    if (r.field.status[k] == PointStatus::imprecise) {
      ++imprecise;
      EXPECT_TRUE(near_edge) << "(" << x << ", " << y << ")";
    }
    if (const auto& p = r.field.solution[k]) {
      worst = std::max(worst, std::hypot(p->p.u - 0.62, p->p.v - 0.18));
    }
  }
  std::printf("%s\n", r.summary.message.c_str());
  EXPECT_GT(imprecise, 0);
  // An intact field: whatever the pass split, no crack is measured.
  std::vector<std::optional<Displacement>> point(r.field.solution.size());
  for (std::size_t k = 0; k < point.size(); ++k) {
    if (const auto& p = r.field.solution[k]) point[k] = Displacement{p->p.u, p->p.v};
  }
  EXPECT_TRUE(measure_cracks(c.grid(), point, r.crack_sites, radius).empty())
      << r.crack_sites.size() << " sites";
  EXPECT_EQ(imprecise, r.summary.status_counts[static_cast<int>(PointStatus::imprecise)]);
  EXPECT_LE(worst, kSilentErrorPx);
  EXPECT_NE(r.summary.message.find("imprecise"), std::string::npos);

  Options off = o;
  off.max_displacement_sd_px = 0.0;
  const Correlator c_off(images.reference, whole_frame_roi(kSize, kSize), off);
  const FrameResult r_off = c_off.correlate(images.deformed);
  EXPECT_EQ(r_off.summary.status_counts[static_cast<int>(PointStatus::imprecise)], 0);
  EXPECT_GT(r_off.field.valid_count(), r.field.valid_count());
}

// A uniformly noisy frame keeps its points: the bound follows twice the frame's median.
TEST(DisplacementSd, NoisyFrameKeepsItsField) {
  const Pair images = render(testing::test_speckle(kSize), 0.04, 8, 0.2, 0.3);
  Options small = options();
  small.subset_radius_px = 7;  // sd about 0.03 px at this noise, above the absolute bound
  const Correlator c(images.reference, whole_frame_roi(kSize, kSize), small);
  const FrameResult r = c.correlate(images.deformed);
  std::printf("%s\n", r.summary.message.c_str());
  EXPECT_GT(r.summary.median_displacement_sd_px, options().max_displacement_sd_px);
  EXPECT_GT(r.field.valid_count(), 0.85 * r.field.status.size());
}

TEST(DisplacementSd, OptionIsValidated) {
  Options o = options();
  o.max_displacement_sd_px = -0.01;
  std::string error;
  EXPECT_FALSE(o.validate(&error));
  EXPECT_NE(error.find("max_displacement_sd_px"), std::string::npos);
}

}  // namespace
}  // namespace kolsky::dic
