// A crack: a displacement jump across a line (issue 6). Points farther than one subset radius
// from the crack are within the translation tolerances; points near it are correct (with
// truncation) or marked invalid; none is silently wrong by more than 0.1 px.
#include <gtest/gtest.h>

#include <cstdio>

#include "dic_test_util.h"

namespace kolsky::dic {
namespace {

constexpr double kMaxBiasPx = 0.003;
constexpr double kMaxStdPx = 0.01;
constexpr double kMaxSilentErrorPx = 0.1;

TEST(Crack, FarPointsAccurateNearPointsTruncatedOrInvalid) {
  const int size = 256;
  const int radius = 15;
  const double crack_x = 128.5, jump_u = 2.0, jump_v = 1.0;  // opening and sliding, px
  const SpecklePattern pattern(testing::test_speckle(size));
  RenderOptions r;
  r.width_px = r.height_px = size;
  r.supersampling = 2;
  r.noise_std = 0.02;
  r.bit_depth = 8;
  const cv::Mat reference = render_speckle(pattern, r);
  r.noise_seed = 2;
  // Everything moves by (0.3, 0.2); the material right of the line (the left normal of a line
  // pointing in -y is +x) moves by the jump in addition.
  const auto field = fields::sum(fields::translation(0.3, 0.2),
                                 fields::crack(crack_x, 0.0, -std::acos(0.0), jump_u, jump_v));
  const cv::Mat deformed = render_speckle(pattern, r, field);
  Options o;
  o.subset_radius_px = radius;
  o.spacing_px = 4;
  o.num_threads = 2;
  const Correlator c(reference, whole_frame_roi(size, size), o);
  const FrameResult res = c.correlate(deformed);
  std::vector<double> far_u, far_v;
  int near_valid = 0, near_invalid = 0, near_truncated = 0;
  double worst_near = 0.0;
  for (std::size_t k = 0; k < res.field.status.size(); ++k) {
    const double x = c.grid().x_px[k], y = c.grid().y_px[k];
    const bool right = x > crack_x;
    const double eu = 0.3 + (right ? jump_u : 0.0), ev = 0.2 + (right ? jump_v : 0.0);
    const auto& p = res.field.solution[k];
    if (std::abs(x - crack_x) > radius) {
      if (p && !p->truncated_at_roi) {
        far_u.push_back(p->p.u - eu);
        far_v.push_back(p->p.v - ev);
      }
      continue;
    }
    if (!p) {
      ++near_invalid;
      continue;
    }
    ++near_valid;
    near_truncated += p->truncated_at_discontinuity;
    const double err = std::hypot(p->p.u - eu, p->p.v - ev);
    worst_near = std::max(worst_near, err);
    EXPECT_LT(err, kMaxSilentErrorPx) << "point (" << x << ", " << y << ") zncc " << p->zncc;
  }
  const auto su = testing::stats(far_u), sv = testing::stats(far_v);
  std::printf(
      "crack: far points %d, bias u %+.5f v %+.5f, std u %.5f v %.5f; near: %d valid "
      "(%d truncated at the discontinuity, worst error %.4f px), %d invalid\n",
      su.n, su.mean, sv.mean, su.std, sv.std, near_valid, near_truncated, worst_near, near_invalid);
  EXPECT_GT(su.n, 1000);
  EXPECT_LT(std::abs(su.mean), kMaxBiasPx);
  EXPECT_LT(std::abs(sv.mean), kMaxBiasPx);
  EXPECT_LT(su.std, kMaxStdPx);
  EXPECT_LT(sv.std, kMaxStdPx);
  EXPECT_GT(near_truncated, 0);  // the truncation does work near the crack
}

}  // namespace
}  // namespace kolsky::dic
