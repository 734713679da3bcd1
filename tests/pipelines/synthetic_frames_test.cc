// Frames of a deformed block mesh against the DIC module's independent renderer (fixed-point
// inverse map of an analytic field), and an opened crack.
#include "kolsky/pipelines/synthetic_frames.h"

#include <gtest/gtest.h>

#include <cmath>

namespace kolsky::pipelines {
namespace {

// Full-scale tolerance for two pixel integrations of the same analytic pattern with 8 x 8
// sub-samples at identical positions (differences are round-off in the inverse maps).
constexpr double kSameImageTolerance = 2e-3;

// A grid of square cells split into two triangles each, every triangle with its own corners.
BlockCorners grid_blocks(double x0, double y0, double x1, double y1, int cells,
                         const dic::DisplacementField& u) {
  BlockCorners b;
  const double hx = (x1 - x0) / cells, hy = (y1 - y0) / cells;
  for (int j = 0; j < cells; ++j) {
    for (int i = 0; i < cells; ++i) {
      const double xa = x0 + i * hx, ya = y0 + j * hy, xb = xa + hx, yb = ya + hy;
      for (const auto& tri : {std::array<double, 6>{xa, ya, xb, ya, xb, yb},
                              std::array<double, 6>{xa, ya, xb, yb, xa, yb}}) {
        std::array<double, 6> cur{};
        for (int k = 0; k < 3; ++k) {
          const auto d = u(tri[2 * k], tri[2 * k + 1]);
          cur[2 * k] = tri[2 * k] + d.u;
          cur[2 * k + 1] = tri[2 * k + 1] + d.v;
        }
        b.reference_px.push_back(tri);
        b.current_px.push_back(cur);
      }
    }
  }
  return b;
}

TEST(SyntheticFrames, HomogeneousStrainMatchesTheAnalyticRenderer) {
  dic::SpeckleOptions so;
  so.x_min_px = -20;
  so.y_min_px = -20;
  so.x_max_px = 100;
  so.y_max_px = 100;
  const dic::SpecklePattern pattern(so);
  const auto field = dic::fields::homogeneous_strain(0.02, -0.01, 0.005, 40.0, 40.0);
  BodyImageOptions bo;
  bo.width_px = 80;
  bo.height_px = 80;
  bo.supersampling = 8;
  bo.bit_depth = 16;
  const cv::Mat ours = render_body_image(pattern, grid_blocks(-10, -10, 90, 90, 10, field), bo);
  dic::RenderOptions ro;
  ro.width_px = 80;
  ro.height_px = 80;
  ro.supersampling = 8;
  ro.bit_depth = 16;
  const cv::Mat theirs = dic::render_speckle(pattern, ro, field);
  double worst = 0.0, mean = 0.0;
  int count = 0;
  for (int y = 5; y < 75; ++y) {
    for (int x = 5; x < 75; ++x) {
      const double d =
          std::abs(double(ours.at<std::uint16_t>(y, x)) - theirs.at<std::uint16_t>(y, x)) / 65535.0;
      worst = std::max(worst, d);
      mean += d;
      ++count;
    }
  }
  EXPECT_LT(worst, kSameImageTolerance) << "mean " << mean / count;
}

TEST(SyntheticFrames, AnOpenCrackShowsTheGapAndFlawsStayDark) {
  dic::SpeckleOptions so;
  so.x_min_px = -20;
  so.y_min_px = -20;
  so.x_max_px = 80;
  so.y_max_px = 80;
  const dic::SpecklePattern pattern(so);
  const auto none = dic::fields::translation(0, 0);
  const auto shift = dic::fields::translation(4, 0);
  BlockCorners left = grid_blocks(0, 0, 30, 60, 6, none);
  const BlockCorners right = grid_blocks(30, 0, 60, 60, 6, shift);
  left.reference_px.insert(left.reference_px.end(), right.reference_px.begin(),
                           right.reference_px.end());
  left.current_px.insert(left.current_px.end(), right.current_px.begin(), right.current_px.end());
  BodyImageOptions bo;
  bo.width_px = 70;
  bo.height_px = 60;
  bo.bit_depth = 12;
  bo.gap_intensity = 0.0;
  const cv::Mat image = render_body_image(pattern, left, bo);
  // Columns 31..33 lie wholly inside the 4 px gap: exactly the gap intensity.
  for (int y = 0; y < 60; ++y) {
    for (int x = 31; x <= 33; ++x) EXPECT_EQ(image.at<std::uint16_t>(y, x), 0) << x << "," << y;
  }
  // Material either side is speckled (not uniform).
  double lo = 1e9, hi = 0;
  for (int y = 5; y < 55; ++y) {
    lo = std::min(lo, double(image.at<std::uint16_t>(y, 45)));
    hi = std::max(hi, double(image.at<std::uint16_t>(y, 45)));
  }
  EXPECT_GT(hi - lo, 0.2 * 4095);
  EXPECT_THROW(render_body_image(pattern, left, BodyImageOptions{.supersampling = 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace kolsky::pipelines
