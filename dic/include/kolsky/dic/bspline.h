#pragma once
// B-spline image interpolation with precomputed coefficients (Unser, Aldroubi and Eden 1993;
// as used by Ncorr): the coefficients c solve sum_k c[k] beta^n(x - k) = image(x) at every
// pixel centre, with mirror-symmetric extension at the borders. Pixel (col, row) has its centre
// at (x, y) = (col, row); x to the right, y downward.
#include <opencv2/core.hpp>
#include <vector>

namespace kolsky::dic {

enum class Interpolation { bicubic, biquintic };

const char* interpolation_name(Interpolation interpolation);

class BSplineImage {
 public:
  BSplineImage() = default;
  // `image`: one channel, any depth; values are used as they are (no rescaling).
  BSplineImage(const cv::Mat& image, Interpolation interpolation);
  // The same coefficients, computed with `num_threads` OpenMP threads (rows, then blocks of
  // columns); the result does not depend on the thread count.
  BSplineImage(const cv::Mat& image, Interpolation interpolation, int num_threads);

  int width() const { return width_; }
  int height() const { return height_; }
  Interpolation interpolation() const { return interpolation_; }
  // True where value() may be called: [0, width-1] x [0, height-1].
  bool inside(double x, double y) const {
    return x >= 0.0 && y >= 0.0 && x <= width_ - 1.0 && y <= height_ - 1.0;
  }
  // Interpolated value; requires inside(x, y).
  double value(double x, double y) const;
  // Value and gradient (d/dx, d/dy); requires inside(x, y).
  void value_gradient(double x, double y, double* f, double* fx, double* fy) const;

  // Coefficient access for the inner loops of the correlation: padded row-major array with
  // `padding()` extra coefficients on each side.
  const double* coefficients() const { return coefficients_.data(); }
  int stride() const { return stride_; }
  static constexpr int padding() { return 4; }

 private:
  Interpolation interpolation_ = Interpolation::biquintic;
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
  std::vector<double> coefficients_;
};

namespace detail {
// Weights of the 4 (cubic) or 6 (quintic) coefficients around x = floor(x) + t, t in [0, 1):
// indices floor(x) - 1 .. floor(x) + 2 (cubic) or floor(x) - 2 .. floor(x) + 3 (quintic).
// The weights multiply by the reciprocals of 6 and 120 (no divisions: they sit in the IC-GN
// inner loop, twice per sample).
inline void cubic_weights(double t, double* w) {
  constexpr double k6 = 1.0 / 6.0;
  const double t2 = t * t, t3 = t2 * t, s = 1.0 - t;
  w[0] = s * s * s * k6;
  w[1] = (0.5 * t3 - t2) + 4.0 * k6;
  w[3] = t3 * k6;
  w[2] = 1.0 - w[0] - w[1] - w[3];  // partition of unity
}
inline void cubic_derivative_weights(double t, double* w) {
  const double s = 1.0 - t;
  w[0] = -0.5 * s * s;
  w[1] = 1.5 * t * t - 2.0 * t;
  w[2] = -1.5 * t * t + t + 0.5;
  w[3] = 0.5 * t * t;
}
inline void quintic_weights(double t, double* w) {
  // beta^5 at distances t+2, t+1, t, 1-t, 2-t, 3-t (piecewise polynomial form).
  const double a = 1.0 - t;
  const double t2 = t * t, t4 = t2 * t2, t5 = t4 * t;
  const double a2 = a * a, a4 = a2 * a2, a5 = a4 * a;
  const double tp = 1.0 + t, ap = 1.0 + a;  // distances in [1, 2)
  constexpr double k120 = 1.0 / 120.0;
  auto mid = [](double d) {
    const double d2 = d * d, d3 = d2 * d, d4 = d2 * d2, d5 = d4 * d;
    return (51.0 + 75.0 * d - 210.0 * d2 + 150.0 * d3 - 45.0 * d4 + 5.0 * d5) * k120;
  };
  w[0] = a5 * k120;
  w[1] = mid(tp);
  w[2] = (66.0 - 60.0 * t2 + 30.0 * t4 - 10.0 * t5) * k120;
  w[3] = (66.0 - 60.0 * a2 + 30.0 * a4 - 10.0 * a5) * k120;
  w[4] = mid(ap);
  w[5] = t5 * k120;
}
inline void quintic_derivative_weights(double t, double* w) {
  // d/dx of the weights above; distance to coefficient k is t - k.
  const double a = 1.0 - t;
  auto inner = [](double d) {  // d/dd of beta^5 for 0 <= d < 1
    return (-120.0 * d + 120.0 * d * d * d - 50.0 * d * d * d * d) / 120.0;
  };
  auto mid = [](double d) {  // d/dd for 1 <= d < 2
    const double d2 = d * d, d3 = d2 * d, d4 = d2 * d2;
    return (75.0 - 420.0 * d + 450.0 * d2 - 180.0 * d3 + 25.0 * d4) / 120.0;
  };
  w[0] = -5.0 * (a * a * a * a) / 120.0;  // distance t + 2 in [2, 3)
  w[1] = mid(1.0 + t);
  w[2] = inner(t);
  w[3] = -inner(a);
  w[4] = -mid(1.0 + a);
  w[5] = 5.0 * t * t * t * t / 120.0;
}
// The IC-GN kernel's interpolation (dic/src/icgn.cc): AVX2+FMA code when the processor has it
// (`*used_simd` = true), else the generic loop; equal to value() to rounding. Requires
// inside(x, y). Exposed so that tests check the kernels against value().
double kernel_value(const BSplineImage& image, double x, double y, bool* used_simd = nullptr);
// In-place coefficient prefilter of one line (mirror boundaries) for the given poles.
void prefilter_line(double* line, int n, int stride, const double* poles, int pole_count);
}  // namespace detail

}  // namespace kolsky::dic
