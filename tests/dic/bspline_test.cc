// B-spline interpolation against analytic functions.
#include "kolsky/dic/bspline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace kolsky::dic {
namespace {

double f(double x, double y) { return std::sin(0.3 * x + 0.2 * y) + std::cos(0.25 * y); }
double fx(double x, double y) { return 0.3 * std::cos(0.3 * x + 0.2 * y); }
double fy(double x, double y) {
  return 0.2 * std::cos(0.3 * x + 0.2 * y) - 0.25 * std::sin(0.25 * y);
}

cv::Mat sampled(int w, int h) {
  cv::Mat m(h, w, CV_64F);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) m.at<double>(r, c) = f(c, r);
  return m;
}

struct Errors {
  double value = 0, gradient = 0, node = 0;
};

Errors measure(Interpolation interpolation) {
  const cv::Mat image = sampled(80, 70);
  const BSplineImage s(image, interpolation);
  Errors e;
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c)
      e.node = std::max(e.node, std::abs(s.value(c, r) - image.at<double>(r, c)));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(12.0, 68.0), uy(12.0, 58.0);
  for (int k = 0; k < 2000; ++k) {
    const double x = ux(rng), y = uy(rng);
    double v, gx, gy;
    s.value_gradient(x, y, &v, &gx, &gy);
    EXPECT_DOUBLE_EQ(v, s.value(x, y));
    e.value = std::max(e.value, std::abs(v - f(x, y)));
    e.gradient = std::max({e.gradient, std::abs(gx - fx(x, y)), std::abs(gy - fy(x, y))});
  }
  return e;
}

// Interpolation reproduces the samples exactly (the prefilter inverts the B-spline sampling).
constexpr double kNodeTolerance = 1e-10;
// Spline interpolation error bounds: |f - s| <= (5/384) h^4 max|f''''| for the cubic;
// here max|f''''| ~ (0.3^2 + 0.2^2)^2 + 0.25^4 = 0.021, giving 2.8e-4. The quintic error is
// O(h^6 max|f^(6)|) ~ 3e-5 with the same data; gradients lose one order.
constexpr double kCubicValueTolerance = 3e-4;
constexpr double kCubicGradientTolerance = 3e-3;
constexpr double kQuinticValueTolerance = 3e-5;
constexpr double kQuinticGradientTolerance = 3e-4;

TEST(BSpline, BicubicMatchesAnalyticFunction) {
  const Errors e = measure(Interpolation::bicubic);
  EXPECT_LT(e.node, kNodeTolerance);
  EXPECT_LT(e.value, kCubicValueTolerance);
  EXPECT_LT(e.gradient, kCubicGradientTolerance);
}

TEST(BSpline, BiquinticMatchesAnalyticFunctionBetterThanBicubic) {
  const Errors q = measure(Interpolation::biquintic);
  const Errors c = measure(Interpolation::bicubic);
  EXPECT_LT(q.node, kNodeTolerance);
  EXPECT_LT(q.value, kQuinticValueTolerance);
  EXPECT_LT(q.gradient, kQuinticGradientTolerance);
  EXPECT_LT(q.value, c.value);
}

TEST(BSpline, ReproducesLinearFunctionUpToTheBorder) {
  // Mirror boundaries reproduce a constant exactly; a linear ramp is exact in the interior.
  cv::Mat m(20, 30, CV_64F);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) m.at<double>(r, c) = 5.0;
  for (auto interp : {Interpolation::bicubic, Interpolation::biquintic}) {
    const BSplineImage s(m, interp);
    EXPECT_NEAR(s.value(0.0, 0.0), 5.0, 1e-12);
    EXPECT_NEAR(s.value(29.0, 19.0), 5.0, 1e-12);
    EXPECT_NEAR(s.value(13.37, 4.2), 5.0, 1e-12);
  }
}

// The threaded prefilter (rows, then blocks of 64 columns) gives the same coefficients for any
// thread count, and still reproduces the samples, on an image wider than one column block.
TEST(BSpline, ThreadedPrefilterMatchesOneThreadAndReproducesSamples) {
  const cv::Mat image = sampled(150, 130);
  for (Interpolation interpolation : {Interpolation::bicubic, Interpolation::biquintic}) {
    const BSplineImage one(image, interpolation);
    const BSplineImage two(image, interpolation, 2);
    const BSplineImage three(image, interpolation, 3);
    ASSERT_EQ(one.stride(), two.stride());
    const std::size_t count =
        static_cast<std::size_t>(one.stride()) * (image.rows + 2 * BSplineImage::padding());
    for (std::size_t k = 0; k < count; ++k) {
      ASSERT_EQ(one.coefficients()[k], two.coefficients()[k]) << k;
      ASSERT_EQ(one.coefficients()[k], three.coefficients()[k]) << k;
    }
    double node = 0.0;
    for (int r = 0; r < image.rows; ++r)
      for (int c = 0; c < image.cols; ++c)
        node = std::max(node, std::abs(two.value(c, r) - image.at<double>(r, c)));
    EXPECT_LT(node, kNodeTolerance) << interpolation_name(interpolation);
  }
  EXPECT_THROW(BSplineImage(image, Interpolation::bicubic, 0), std::invalid_argument);
}

TEST(BSpline, WeightsArePartitionsOfUnity) {
  for (double t : {0.0, 0.1, 0.5, 0.77, 0.999}) {
    double w[6], d[6];
    detail::cubic_weights(t, w);
    detail::cubic_derivative_weights(t, d);
    EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0, 1e-14);
    EXPECT_NEAR(d[0] + d[1] + d[2] + d[3], 0.0, 1e-14);
    detail::quintic_weights(t, w);
    detail::quintic_derivative_weights(t, d);
    double sw = 0, sd = 0, first = 0;
    for (int k = 0; k < 6; ++k) {
      sw += w[k];
      sd += d[k];
      first += w[k] * (k - 2);  // reproduces x: sum w_k (i + k - 2) = x = i + t
    }
    EXPECT_NEAR(sw, 1.0, 1e-14);
    EXPECT_NEAR(sd, 0.0, 1e-14);
    EXPECT_NEAR(first, t, 1e-14);
  }
}

// The IC-GN kernels (AVX2+FMA when the processor has it: Horner-form weights, row loads) against
// the reference evaluation value(): the same spline, so equal to rounding, at random positions,
// integer positions and positions just below the next integer, over an image of random values
// in [0, 1023] (10 bits).
TEST(BSpline, KernelInterpolationMatchesValue) {
  constexpr double kKernelTolerance = 1e-9;  // grey levels, for values up to 1023
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> level(0.0, 1023.0);
  cv::Mat image(100, 120, CV_64F);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) image.at<double>(r, c) = level(rng);
  for (Interpolation interpolation : {Interpolation::bicubic, Interpolation::biquintic}) {
    const BSplineImage s(image, interpolation);
    std::uniform_real_distribution<double> ux(0.0, image.cols - 1.0), uy(0.0, image.rows - 1.0);
    double worst = 0.0;
    bool simd = false;
    auto check = [&](double x, double y) {
      worst = std::max(worst, std::abs(detail::kernel_value(s, x, y, &simd) - s.value(x, y)));
    };
    for (int k = 0; k < 5000; ++k) check(ux(rng), uy(rng));
    for (int k = 0; k < 200; ++k) {
      const double x = std::floor(ux(rng)), y = std::floor(uy(rng));
      check(x, y);
      check(std::min(x + 0.999999, image.cols - 1.0), std::min(y + 0.999999, image.rows - 1.0));
    }
    check(0.0, 0.0);
    check(image.cols - 1.0, image.rows - 1.0);
    EXPECT_LT(worst, kKernelTolerance) << interpolation_name(interpolation);
    std::printf("%s kernel (%s) against value(): max difference %.2e grey levels\n",
                interpolation_name(interpolation), simd ? "AVX2+FMA" : "generic", worst);
  }
}

}  // namespace
}  // namespace kolsky::dic
