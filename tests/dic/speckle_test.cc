// The speckle generator: the pattern moves with the material (exact for integer shifts and
// quarter turns, inverse map for strains), bit depth, noise and blur statistics.
#include "kolsky/dic/speckle.h"

#include <gtest/gtest.h>

#include <cmath>

#include "dic_test_util.h"

namespace kolsky::dic {
namespace {

RenderOptions clean16(int size) {
  RenderOptions r;
  r.width_px = r.height_px = size;
  r.bit_depth = 16;
  r.supersampling = 2;
  return r;
}

TEST(Speckle, IntegerTranslationShiftsThePixelsExactly) {
  const SpecklePattern pattern(testing::test_speckle(64));
  const RenderOptions r = clean16(64);
  const cv::Mat a = render_speckle(pattern, r);
  const cv::Mat b = render_speckle(pattern, r, fields::translation(3.0, -2.0));
  int compared = 0;
  for (int y = 0; y < 60; ++y) {
    for (int x = 3; x < 64; ++x) {
      ASSERT_EQ(b.at<std::uint16_t>(y, x), a.at<std::uint16_t>(y + 2, x - 3)) << x << "," << y;
      ++compared;
    }
  }
  EXPECT_GT(compared, 3000);
}

TEST(Speckle, QuarterTurnRotatesTowardPlusY) {
  // Positive angle turns +x toward +y: the material at (c + d, c) appears at (c, c + d).
  const int size = 65;
  const double c = 32.0;
  const SpecklePattern pattern(testing::test_speckle(size));
  const RenderOptions r = clean16(size);
  const cv::Mat a = render_speckle(pattern, r);
  const cv::Mat b = render_speckle(pattern, r, fields::rotation(std::acos(0.0), c, c));
  for (int d = -30; d <= 30; ++d) {
    for (int e = -30; e <= 30; e += 5) {
      // x = c + R (X - c) with R = [0 -1; 1 0]: X = (c + d, c + e) -> x = (c - e, c + d).
      const int ax = static_cast<int>(c) + d, ay = static_cast<int>(c) + e;
      const int bx = static_cast<int>(c) - e, by = static_cast<int>(c) + d;
      ASSERT_NEAR(b.at<std::uint16_t>(by, bx), a.at<std::uint16_t>(ay, ax), 1.0);
    }
  }
}

TEST(Speckle, InverseMapSolvesXPlusUEqualsx) {
  const auto field = fields::sum(fields::homogeneous_strain(0.05, -0.02, 0.01, 10.0, 20.0),
                                 fields::sinusoid(0.5, 0.2, 40.0, 0.3));
  for (double x : {0.0, 17.3, 100.5}) {
    for (double y : {-4.0, 33.3}) {
      double X = 0, Y = 0;
      ASSERT_TRUE(material_point(field, x, y, &X, &Y));
      const Displacement d = field(X, Y);
      EXPECT_NEAR(X + d.u, x, 1e-9);
      EXPECT_NEAR(Y + d.v, y, 1e-9);
    }
  }
  // Homogeneous strain alone: X = c + F^-1 (x - c).
  const auto h = fields::linear(0.1, 0.02, -0.03, 0.05, 0.0, 0.0);
  double X = 0, Y = 0;
  ASSERT_TRUE(material_point(h, 50.0, 20.0, &X, &Y));
  const double f11 = 1.1, f12 = 0.02, f21 = -0.03, f22 = 1.05, det = f11 * f22 - f12 * f21;
  EXPECT_NEAR(X, (f22 * 50.0 - f12 * 20.0) / det, 1e-9);
  EXPECT_NEAR(Y, (-f21 * 50.0 + f11 * 20.0) / det, 1e-9);
}

TEST(Speckle, OpenCrackShowsTheGap) {
  const SpecklePattern pattern(testing::test_speckle(64));
  RenderOptions r = clean16(64);
  r.gap_intensity = 0.0;
  // Vertical line x = 30 (angle 90 deg); its left normal (-1, 0) points to x < 30, which moves
  // by -3 px: material is missing on 27 < x < 30.
  const cv::Mat b = render_speckle(pattern, r, fields::crack(30.0, 0.0, std::acos(0.0), -3.0, 0));
  for (int y = 0; y < 64; ++y) {
    EXPECT_EQ(b.at<std::uint16_t>(y, 28), 0);
    EXPECT_EQ(b.at<std::uint16_t>(y, 29), 0);
    EXPECT_GT(b.at<std::uint16_t>(y, 31) + b.at<std::uint16_t>(y, 25), 0);
  }
}

TEST(Speckle, BitDepthLimitsTheValues) {
  const SpecklePattern pattern(testing::test_speckle(48));
  for (int bits : {8, 10, 12, 16}) {
    RenderOptions r = clean16(48);
    r.bit_depth = bits;
    r.noise_std = 0.3;  // drives values to both ends
    double lo = 0, hi = 0;
    cv::minMaxLoc(render_speckle(pattern, r), &lo, &hi);
    EXPECT_EQ(hi, std::ldexp(1.0, bits) - 1.0) << bits;
    EXPECT_EQ(lo, 0.0);
  }
}

TEST(Speckle, NoiseHasTheRequestedStatistics) {
  const SpecklePattern pattern(testing::test_speckle(128));
  RenderOptions r = clean16(128);
  const cv::Mat clean = render_speckle(pattern, r);
  cv::Mat c64, n64;
  clean.convertTo(c64, CV_64F, 1.0 / 65535.0);
  r.noise_std = 0.02;
  render_speckle(pattern, r).convertTo(n64, CV_64F, 1.0 / 65535.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(n64 - c64, mean, sd);
  // 16384 samples: the sample std is within 2 % of sigma at > 4 standard errors.
  EXPECT_NEAR(sd[0], 0.02, 0.02 * 0.03);
  EXPECT_NEAR(mean[0], 0.0, 0.001);
  // Shot noise: variance = I / full_well in full-scale units.
  r.noise_std = 0.0;
  r.poisson_full_well = 2000.0;
  render_speckle(pattern, r).convertTo(n64, CV_64F, 1.0 / 65535.0);
  const cv::Mat d = n64 - c64;
  const double expected_var = cv::mean(c64)[0] / 2000.0;
  cv::meanStdDev(d, mean, sd);
  EXPECT_NEAR(sd[0] * sd[0], expected_var, 0.05 * expected_var);
}

TEST(Speckle, BlurSmoothsTheImage) {
  const SpecklePattern pattern(testing::test_speckle(64));
  RenderOptions r = clean16(64);
  cv::Scalar m, sharp, soft;
  cv::meanStdDev(render_speckle(pattern, r), m, sharp);
  r.blur_sigma_px = 1.5;
  cv::meanStdDev(render_speckle(pattern, r), m, soft);
  EXPECT_LT(soft[0], 0.8 * sharp[0]);
}

TEST(Speckle, RejectsBadOptions) {
  const SpecklePattern pattern(testing::test_speckle(16));
  RenderOptions r = clean16(16);
  r.bit_depth = 9;
  EXPECT_THROW(render_speckle(pattern, r), std::invalid_argument);
  SpeckleOptions s = testing::test_speckle(16);
  s.spot_sigma_px = 0;
  EXPECT_THROW(SpecklePattern{s}, std::invalid_argument);
}

}  // namespace
}  // namespace kolsky::dic
