// Rigid sub-pixel translations (issue 6): 0 to 1 px in 0.1 px steps, 2 % Gaussian noise on
// both images, 8-bit, subset radius 15. Biquintic: bias below 0.003 px and standard deviation
// below 0.01 px at every shift; bicubic figures recorded beside them.
#include <gtest/gtest.h>

#include <cstdio>

#include "dic_test_util.h"

namespace kolsky::dic {
namespace {

constexpr double kMaxBiasPx = 0.003;
constexpr double kMaxStdPx = 0.01;
constexpr int kSize = 288;

struct ShiftResult {
  double bias_u, std_u, bias_v, std_v;
  int points;
};

// For a pure translation every supersampling rule integrates the same effective pattern, so a
// coarse 2 x 2 rule keeps the images exact translates of each other at a quarter of the cost.
// Both interpolations correlate the same image pairs.
void run(std::vector<ShiftResult>* quintic, std::vector<ShiftResult>* cubic) {
  const SpecklePattern pattern(testing::test_speckle(kSize));
  RenderOptions r;
  r.width_px = r.height_px = kSize;
  r.supersampling = 2;
  r.noise_std = 0.02;
  r.bit_depth = 8;
  r.noise_seed = 1;
  const cv::Mat reference = render_speckle(pattern, r);
  Options o;
  o.subset_radius_px = 15;
  o.spacing_px = 8;
  o.num_threads = 2;
  o.interpolation = Interpolation::biquintic;
  const Correlator cq(reference, whole_frame_roi(kSize, kSize), o);
  o.interpolation = Interpolation::bicubic;
  const Correlator cc(reference, whole_frame_roi(kSize, kSize), o);
  for (int s = 0; s <= 10; ++s) {
    const double shift = 0.1 * s;
    r.noise_seed = 100 + s;
    const cv::Mat deformed = render_speckle(pattern, r, fields::translation(shift, -0.5 * shift));
    for (auto [correlator, out] : {std::pair{&cq, quintic}, std::pair{&cc, cubic}}) {
      const FrameResult result = correlator->correlate(deformed);
      std::vector<double> eu, ev;
      for (std::size_t k = 0; k < result.field.status.size(); ++k) {
        const auto& p = result.field.solution[k];
        EXPECT_EQ(p.has_value(), result.field.status[k] == PointStatus::valid);
        if (!p || p->truncated_at_roi) continue;  // full subsets only
        eu.push_back(p->p.u - shift);
        ev.push_back(p->p.v + 0.5 * shift);
      }
      const auto su = testing::stats(eu), sv = testing::stats(ev);
      out->push_back({su.mean, su.std, sv.mean, sv.std, su.n});
    }
  }
}

TEST(Translation, BiquinticWithinBoundsBicubicReported) {
  std::vector<ShiftResult> q, c;
  run(&q, &c);
  double worst_cubic = 0.0;
  for (std::size_t s = 0; s < q.size(); ++s) {
    std::printf(
        "shift %.1f px: biquintic bias u %+.5f v %+.5f, std u %.5f v %.5f (%d points); "
        "bicubic bias u %+.5f v %+.5f, std u %.5f v %.5f\n",
        0.1 * s, q[s].bias_u, q[s].bias_v, q[s].std_u, q[s].std_v, q[s].points, c[s].bias_u,
        c[s].bias_v, c[s].std_u, c[s].std_v);
    EXPECT_GT(q[s].points, 700);
    EXPECT_LT(std::abs(q[s].bias_u), kMaxBiasPx) << "shift " << 0.1 * s;
    EXPECT_LT(std::abs(q[s].bias_v), kMaxBiasPx) << "shift " << 0.1 * s;
    EXPECT_LT(q[s].std_u, kMaxStdPx) << "shift " << 0.1 * s;
    EXPECT_LT(q[s].std_v, kMaxStdPx) << "shift " << 0.1 * s;
    worst_cubic = std::max({worst_cubic, std::abs(c[s].bias_u), std::abs(c[s].bias_v)});
  }
  ::testing::Test::RecordProperty("bicubic_worst_bias_px", std::to_string(worst_cubic));
  // Bicubic shows the classic interpolation bias but stays far below a tenth of a pixel.
  EXPECT_LT(worst_cubic, 0.02);
}

}  // namespace
}  // namespace kolsky::dic
