#include "kolsky/dic/bspline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kolsky::dic {

const char* interpolation_name(Interpolation interpolation) {
  return interpolation == Interpolation::bicubic ? "bicubic" : "biquintic";
}

namespace detail {

void prefilter_line(double* line, int n, int stride, const double* poles, int pole_count) {
  if (n < 2) return;
  auto at = [&](int k) -> double& { return line[static_cast<std::ptrdiff_t>(k) * stride]; };
  double gain = 1.0;
  for (int p = 0; p < pole_count; ++p) gain *= (1.0 - poles[p]) * (1.0 - 1.0 / poles[p]);
  for (int k = 0; k < n; ++k) at(k) *= gain;
  for (int p = 0; p < pole_count; ++p) {
    const double z = poles[p];
    // Causal initial value for a whole-sample mirror extension.
    const int horizon = static_cast<int>(std::ceil(std::log(1e-16) / std::log(std::abs(z))));
    double c0 = 0.0;
    if (horizon < n) {
      double zk = 1.0;
      for (int k = 0; k < horizon; ++k) {
        c0 += zk * at(k);
        zk *= z;
      }
    } else {
      const double zn = std::pow(z, n - 1);
      const double z2n = zn * zn;
      double zk = z;
      double zr = z2n / z;
      c0 = at(0) + zn * at(n - 1);
      for (int k = 1; k < n - 1; ++k) {
        c0 += (zk + zr) * at(k);
        zk *= z;
        zr /= z;
      }
      c0 /= 1.0 - z2n;
    }
    at(0) = c0;
    for (int k = 1; k < n; ++k) at(k) += z * at(k - 1);
    at(n - 1) = z / (z * z - 1.0) * (at(n - 1) + z * at(n - 2));
    for (int k = n - 2; k >= 0; --k) at(k) = z * (at(k + 1) - at(k));
  }
}

}  // namespace detail

namespace {

// The prefilter of prefilter_line applied down the columns [c0, c1) of a row-major array, with
// the recursions running across the columns (contiguous, vectorisable) instead of one strided
// column at a time. Same arithmetic per column as prefilter_line when the causal initial value
// is the truncated sum (rows > horizon); shorter images use prefilter_line per column.
void prefilter_columns(double* data, int rows, int row_stride, int c0, int c1, const double* poles,
                       int pole_count, std::vector<double>& init) {
  if (rows < 2 || c1 <= c0) return;
  const int width = c1 - c0;
  auto row = [&](int r) { return data + static_cast<std::ptrdiff_t>(r) * row_stride + c0; };
  double gain = 1.0;
  for (int p = 0; p < pole_count; ++p) gain *= (1.0 - poles[p]) * (1.0 - 1.0 / poles[p]);
  for (int p = 0; p < pole_count; ++p) {
    const int horizon = static_cast<int>(std::ceil(std::log(1e-16) / std::log(std::abs(poles[p]))));
    if (horizon >= rows) {
      for (int c = c0; c < c1; ++c) {
        detail::prefilter_line(data + c, rows, row_stride, poles, pole_count);
      }
      return;
    }
  }
  for (int r = 0; r < rows; ++r) {
    double* a = row(r);
    for (int c = 0; c < width; ++c) a[c] *= gain;
  }
  init.resize(static_cast<std::size_t>(width));
  for (int p = 0; p < pole_count; ++p) {
    const double z = poles[p];
    const int horizon = static_cast<int>(std::ceil(std::log(1e-16) / std::log(std::abs(z))));
    std::fill(init.begin(), init.end(), 0.0);
    double zk = 1.0;
    for (int k = 0; k < horizon; ++k) {
      const double* a = row(k);
      for (int c = 0; c < width; ++c) init[c] += zk * a[c];
      zk *= z;
    }
    std::copy(init.begin(), init.end(), row(0));
    for (int r = 1; r < rows; ++r) {
      double* a = row(r);
      const double* prev = row(r - 1);
      for (int c = 0; c < width; ++c) a[c] += z * prev[c];
    }
    {
      double* last = row(rows - 1);
      const double* before = row(rows - 2);
      const double q = z / (z * z - 1.0);
      for (int c = 0; c < width; ++c) last[c] = q * (last[c] + z * before[c]);
    }
    for (int r = rows - 2; r >= 0; --r) {
      double* a = row(r);
      const double* next = row(r + 1);
      for (int c = 0; c < width; ++c) a[c] = z * (next[c] - a[c]);
    }
  }
}

}  // namespace

BSplineImage::BSplineImage(const cv::Mat& image, Interpolation interpolation)
    : BSplineImage(image, interpolation, 1) {}

BSplineImage::BSplineImage(const cv::Mat& image, Interpolation interpolation, int num_threads)
    : interpolation_(interpolation), width_(image.cols), height_(image.rows) {
  if (image.empty() || image.channels() != 1) {
    throw std::invalid_argument("BSplineImage: need a non-empty one-channel image");
  }
  if (num_threads < 1) throw std::invalid_argument("BSplineImage: num_threads must be >= 1");
  cv::Mat data;
  image.convertTo(data, CV_64F);
  static constexpr double kCubicPoles[] = {-0.2679491924311228};  // sqrt(3) - 2
  static constexpr double kQuinticPoles[] = {-0.4305753470999738, -0.04309628820326465};
  const double* poles = interpolation == Interpolation::bicubic ? kCubicPoles : kQuinticPoles;
  const int pole_count = interpolation == Interpolation::bicubic ? 1 : 2;
  const int row_stride = static_cast<int>(data.step1());
  const int pad = padding();
  stride_ = width_ + 2 * pad;
  coefficients_.resize(static_cast<std::size_t>(stride_) * (height_ + 2 * pad));
  auto mirror = [](int k, int n) {
    if (n == 1) return 0;
    const int period = 2 * (n - 1);
    k = ((k % period) + period) % period;
    return k < n ? k : period - k;
  };
  // Every row, every block of columns and every padded row is independent, so the result does
  // not depend on the thread count.
  constexpr int kColumnBlock = 64;
  const int blocks = (width_ + kColumnBlock - 1) / kColumnBlock;
  const int height = height_, width = width_;
#pragma omp parallel num_threads(num_threads)
  {
#pragma omp for schedule(static)
    for (int r = 0; r < height; ++r) {
      detail::prefilter_line(data.ptr<double>(r), width, 1, poles, pole_count);
    }
    std::vector<double> init;
#pragma omp for schedule(static)
    for (int b = 0; b < blocks; ++b) {
      prefilter_columns(data.ptr<double>(0), height, row_stride, b * kColumnBlock,
                        std::min(width, (b + 1) * kColumnBlock), poles, pole_count, init);
    }
#pragma omp for schedule(static)
    for (int r = -pad; r < height + pad; ++r) {
      const double* src = data.ptr<double>(mirror(r, height));
      double* dst = &coefficients_[static_cast<std::size_t>(r + pad) * stride_ + pad];
      for (int c = -pad; c < width + pad; ++c) dst[c] = src[mirror(c, width)];
    }
  }
}

double BSplineImage::value(double x, double y) const {
  const int ix = static_cast<int>(std::floor(x));
  const int iy = static_cast<int>(std::floor(y));
  double wx[6], wy[6];
  const int pad = padding();
  if (interpolation_ == Interpolation::bicubic) {
    detail::cubic_weights(x - ix, wx);
    detail::cubic_weights(y - iy, wy);
    const double* c =
        &coefficients_[static_cast<std::size_t>(iy - 1 + pad) * stride_ + ix - 1 + pad];
    double sum = 0.0;
    for (int j = 0; j < 4; ++j, c += stride_) {
      sum += wy[j] * (wx[0] * c[0] + wx[1] * c[1] + wx[2] * c[2] + wx[3] * c[3]);
    }
    return sum;
  }
  detail::quintic_weights(x - ix, wx);
  detail::quintic_weights(y - iy, wy);
  const double* c = &coefficients_[static_cast<std::size_t>(iy - 2 + pad) * stride_ + ix - 2 + pad];
  double sum = 0.0;
  for (int j = 0; j < 6; ++j, c += stride_) {
    sum += wy[j] * (wx[0] * c[0] + wx[1] * c[1] + wx[2] * c[2] + wx[3] * c[3] + wx[4] * c[4] +
                    wx[5] * c[5]);
  }
  return sum;
}

void BSplineImage::value_gradient(double x, double y, double* f, double* fx, double* fy) const {
  const int ix = static_cast<int>(std::floor(x));
  const int iy = static_cast<int>(std::floor(y));
  double wx[6], wy[6], dx[6], dy[6];
  const bool cubic = interpolation_ == Interpolation::bicubic;
  const int n = cubic ? 4 : 6;
  const int offset = cubic ? 1 : 2;
  if (cubic) {
    detail::cubic_weights(x - ix, wx);
    detail::cubic_weights(y - iy, wy);
    detail::cubic_derivative_weights(x - ix, dx);
    detail::cubic_derivative_weights(y - iy, dy);
  } else {
    detail::quintic_weights(x - ix, wx);
    detail::quintic_weights(y - iy, wy);
    detail::quintic_derivative_weights(x - ix, dx);
    detail::quintic_derivative_weights(y - iy, dy);
  }
  const int pad = padding();
  const double* c =
      &coefficients_[static_cast<std::size_t>(iy - offset + pad) * stride_ + ix - offset + pad];
  double s = 0.0, sx = 0.0, sy = 0.0;
  for (int j = 0; j < n; ++j, c += stride_) {
    double row = 0.0, row_dx = 0.0;
    for (int i = 0; i < n; ++i) {
      row += wx[i] * c[i];
      row_dx += dx[i] * c[i];
    }
    s += wy[j] * row;
    sx += wy[j] * row_dx;
    sy += dy[j] * row;
  }
  *f = s;
  *fx = sx;
  *fy = sy;
}

}  // namespace kolsky::dic
