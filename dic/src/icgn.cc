#include "icgn.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define KOLSKY_DIC_X86_AVX2 1
#endif

namespace kolsky::dic::detail {

ReferenceData make_reference_data(const cv::Mat& reference, const Roi& roi, const Options& o) {
  ReferenceData d;
  d.width = reference.cols;
  d.height = reference.rows;
  const BSplineImage spline(reference, o.interpolation, o.num_threads);
  d.f.create(d.height, d.width, CV_64F);
  d.fx.create(d.height, d.width, CV_64F);
  d.fy.create(d.height, d.width, CV_64F);
  for (int r = 0; r < d.height; ++r) {
    for (int c = 0; c < d.width; ++c) {
      spline.value_gradient(c, r, &d.f.at<double>(r, c), &d.fx.at<double>(r, c),
                            &d.fy.at<double>(r, c));
    }
  }
  d.labels = roi.labels;
  // Distance to the nearest pixel outside the ROI or outside the image.
  cv::Mat padded;
  cv::copyMakeBorder(roi.mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat distance;
  cv::distanceTransform(padded, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const int radius = o.subset_radius_px;
  d.interior = distance(cv::Rect(1, 1, d.width, d.height)) > radius + 1.0;
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      if (dx * dx + dy * dy <= radius * radius) {
        d.circle_dx.push_back(dx);
        d.circle_dy.push_back(dy);
      }
    }
  }
  return d;
}

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Pixels of the circle inside the ROI region of the centre and connected to it (4-connected).
void build_subset(const ReferenceData& ref, int xc, int yc, int radius, Workspace& ws) {
  ws.dx.clear();
  ws.dy.clear();
  if (ref.interior.at<unsigned char>(yc, xc)) {
    ws.dx = ref.circle_dx;
    ws.dy = ref.circle_dy;
    return;
  }
  const int side = 2 * radius + 1;
  ws.flood.assign(static_cast<std::size_t>(side) * side, 0);
  const int label = ref.labels.at<int>(yc, xc);
  auto allowed = [&](int dx, int dy) {
    if (dx * dx + dy * dy > radius * radius) return false;
    const int x = xc + dx, y = yc + dy;
    if (x < 0 || y < 0 || x >= ref.width || y >= ref.height) return false;
    return ref.labels.at<int>(y, x) == label;
  };
  std::vector<int>& stack = ws.map_count;  // reused as a stack here
  stack.clear();
  stack.push_back(radius * side + radius);
  ws.flood[radius * side + radius] = 1;
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    const int dx = k % side - radius, dy = k / side - radius;
    ws.dx.push_back(dx);
    ws.dy.push_back(dy);
    const int nbx[4] = {dx + 1, dx - 1, dx, dx};
    const int nby[4] = {dy, dy, dy + 1, dy - 1};
    for (int n = 0; n < 4; ++n) {
      if (!allowed(nbx[n], nby[n])) continue;
      const int kn = (nby[n] + radius) * side + nbx[n] + radius;
      if (ws.flood[kn]) continue;
      ws.flood[kn] = 1;
      stack.push_back(kn);
    }
  }
}

template <int N>
inline double interpolate(const double* coeffs, int stride, double x, double y) {
  const int ix = static_cast<int>(x);  // x >= 0 here
  const int iy = static_cast<int>(y);
  double wx[N], wy[N];
  if constexpr (N == 4) {
    cubic_weights(x - ix, wx);
    cubic_weights(y - iy, wy);
  } else {
    quintic_weights(x - ix, wx);
    quintic_weights(y - iy, wy);
  }
  constexpr int offset = N == 4 ? 1 : 2;
  const int pad = BSplineImage::padding();
  const double* c =
      coeffs + static_cast<std::ptrdiff_t>(iy - offset + pad) * stride + (ix - offset + pad);
  // Columns first (wy), then one dot product with wx: N independent accumulators.
  double col[N];
  for (int i = 0; i < N; ++i) col[i] = wy[0] * c[i];
  for (int j = 1; j < N; ++j) {
    c += stride;
    for (int i = 0; i < N; ++i) col[i] += wy[j] * c[i];
  }
  double sum = 0.0;
  for (int i = 0; i < N; ++i) sum += wx[i] * col[i];
  return sum;
}

#ifdef KOLSKY_DIC_X86_AVX2
// Bicubic B-spline value with AVX2 (the same spline as interpolate<4>, equal to rounding): the
// four weights of each axis as one vector, the cubic B-spline pieces in Horner form
// w(t) = c0 + t (c1 + t (c2 + t c3)), w0 = (1-t)^3/6, w1 = (4 - 6t^2 + 3t^3)/6,
// w2 = (1 + 3t + 3t^2 - 3t^3)/6, w3 = t^3/6; then four row loads of four coefficients, each
// scaled by its row weight, and one dot product with the column weights.
__attribute__((target("avx2,fma"))) inline double interpolate_cubic_avx2(const double* coeffs,
                                                                         std::ptrdiff_t stride,
                                                                         double x, double y) {
  const int ix = static_cast<int>(x);  // x >= 0 here
  const int iy = static_cast<int>(y);
  constexpr double k6 = 1.0 / 6.0;
  const __m256d c3 = _mm256_setr_pd(-k6, 3.0 * k6, -3.0 * k6, k6);
  const __m256d c2 = _mm256_setr_pd(3.0 * k6, -6.0 * k6, 3.0 * k6, 0.0);
  const __m256d c1 = _mm256_setr_pd(-3.0 * k6, 0.0, 3.0 * k6, 0.0);
  const __m256d c0 = _mm256_setr_pd(k6, 4.0 * k6, k6, 0.0);
  const __m256d tx = _mm256_set1_pd(x - ix), ty = _mm256_set1_pd(y - iy);
  const __m256d wx = _mm256_fmadd_pd(_mm256_fmadd_pd(_mm256_fmadd_pd(c3, tx, c2), tx, c1), tx, c0);
  const __m256d wy = _mm256_fmadd_pd(_mm256_fmadd_pd(_mm256_fmadd_pd(c3, ty, c2), ty, c1), ty, c0);
  constexpr int pad = BSplineImage::padding();
  const double* c = coeffs + static_cast<std::ptrdiff_t>(iy - 1 + pad) * stride + (ix - 1 + pad);
  __m256d acc = _mm256_mul_pd(_mm256_permute4x64_pd(wy, 0x00), _mm256_loadu_pd(c));
  acc = _mm256_fmadd_pd(_mm256_permute4x64_pd(wy, 0x55), _mm256_loadu_pd(c + stride), acc);
  acc = _mm256_fmadd_pd(_mm256_permute4x64_pd(wy, 0xAA), _mm256_loadu_pd(c + 2 * stride), acc);
  acc = _mm256_fmadd_pd(_mm256_permute4x64_pd(wy, 0xFF), _mm256_loadu_pd(c + 3 * stride), acc);
  const __m256d p = _mm256_mul_pd(acc, wx);
  const __m128d h = _mm_add_pd(_mm256_castpd256_pd128(p), _mm256_extractf128_pd(p, 1));
  return _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
}

// Biquintic B-spline value with AVX2 (the same spline as interpolate<6>, equal to rounding):
// the six weights of each axis as a vector of four and a vector of two, the quintic B-spline
// pieces (quintic_weights) expanded in powers of t, times 120:
// w0 = 1 - 5t + 10t^2 - 10t^3 + 5t^4 - t^5, w1 = 26 - 50t + 20t^2 + 20t^3 - 20t^4 + 5t^5,
// w2 = 66 - 60t^2 + 30t^4 - 10t^5, w3 = 26 + 50t + 20t^2 - 20t^3 - 20t^4 + 10t^5,
// w4 = 1 + 5t + 10t^2 + 10t^3 + 5t^4 - 5t^5, w5 = t^5 (Horner form); six rows of six
// coefficients, each scaled by its row weight, then dot products with the column weights.
// The six quintic weights at t by Horner's rule on the coefficient vectors (lo: w0..w3, hi: w4,
// w5).
__attribute__((target("avx2,fma"))) inline void quintic_weights_avx2(const __m256d* lo,
                                                                     const __m128d* hi, double t,
                                                                     __m256d* wl, __m128d* wh) {
  const __m256d t4 = _mm256_set1_pd(t);
  const __m128d t2 = _mm_set1_pd(t);
  __m256d a = lo[5];
  __m128d b = hi[5];
  for (int d = 4; d >= 0; --d) {
    a = _mm256_fmadd_pd(a, t4, lo[d]);
    b = _mm_fmadd_pd(b, t2, hi[d]);
  }
  *wl = a;
  *wh = b;
}

__attribute__((target("avx2,fma"))) inline double interpolate_quintic_avx2(const double* coeffs,
                                                                           std::ptrdiff_t stride,
                                                                           double x, double y) {
  const int ix = static_cast<int>(x);  // x >= 0 here
  const int iy = static_cast<int>(y);
  constexpr double k = 1.0 / 120.0;
  const __m256d lo[6] = {_mm256_setr_pd(1.0 * k, 26.0 * k, 66.0 * k, 26.0 * k),
                         _mm256_setr_pd(-5.0 * k, -50.0 * k, 0.0, 50.0 * k),
                         _mm256_setr_pd(10.0 * k, 20.0 * k, -60.0 * k, 20.0 * k),
                         _mm256_setr_pd(-10.0 * k, 20.0 * k, 0.0, -20.0 * k),
                         _mm256_setr_pd(5.0 * k, -20.0 * k, 30.0 * k, -20.0 * k),
                         _mm256_setr_pd(-1.0 * k, 5.0 * k, -10.0 * k, 10.0 * k)};
  const __m128d hi[6] = {_mm_setr_pd(1.0 * k, 0.0),  _mm_setr_pd(5.0 * k, 0.0),
                         _mm_setr_pd(10.0 * k, 0.0), _mm_setr_pd(10.0 * k, 0.0),
                         _mm_setr_pd(5.0 * k, 0.0),  _mm_setr_pd(-5.0 * k, 1.0 * k)};
  __m256d wxl, wyl;
  __m128d wxh, wyh;
  quintic_weights_avx2(lo, hi, x - ix, &wxl, &wxh);
  quintic_weights_avx2(lo, hi, y - iy, &wyl, &wyh);
  alignas(32) double wy[8];
  _mm256_store_pd(wy, wyl);
  _mm_store_pd(wy + 4, wyh);
  constexpr int pad = BSplineImage::padding();
  const double* c = coeffs + static_cast<std::ptrdiff_t>(iy - 2 + pad) * stride + (ix - 2 + pad);
  __m256d al = _mm256_setzero_pd();
  __m128d ah = _mm_setzero_pd();
  for (int j = 0; j < 6; ++j, c += stride) {
    al = _mm256_fmadd_pd(_mm256_broadcast_sd(wy + j), _mm256_loadu_pd(c), al);
    ah = _mm_fmadd_pd(_mm_set1_pd(wy[j]), _mm_loadu_pd(c + 4), ah);
  }
  const __m256d p = _mm256_mul_pd(al, wxl);
  __m128d h = _mm_add_pd(_mm256_castpd256_pd128(p), _mm256_extractf128_pd(p, 1));
  h = _mm_fmadd_pd(ah, wxh, h);
  return _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
}

// The 18 moment sums of hessian_moments() with AVX2, four pixels per step.
__attribute__((target("avx2,fma"))) inline void hessian_moments_avx2(
    const double* __restrict gx, const double* __restrict gy, const double* __restrict dx,
    const double* __restrict dy, std::size_t n, double* moments) {
  __m256d acc[18];
  for (auto& a : acc) a = _mm256_setzero_pd();
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d x = _mm256_loadu_pd(gx + k), y = _mm256_loadu_pd(gy + k);
    const __m256d u = _mm256_loadu_pd(dx + k), v = _mm256_loadu_pd(dy + k);
    const __m256d g[3] = {_mm256_mul_pd(x, x), _mm256_mul_pd(x, y), _mm256_mul_pd(y, y)};
    const __m256d w[5] = {u, v, _mm256_mul_pd(u, u), _mm256_mul_pd(u, v), _mm256_mul_pd(v, v)};
    for (int m = 0; m < 3; ++m) {
      acc[6 * m] = _mm256_add_pd(acc[6 * m], g[m]);
      for (int i = 0; i < 5; ++i)
        acc[6 * m + 1 + i] = _mm256_fmadd_pd(g[m], w[i], acc[6 * m + 1 + i]);
    }
  }
  for (int q = 0; q < 18; ++q) {
    alignas(32) double lanes[4];
    _mm256_store_pd(lanes, acc[q]);
    moments[q] = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
  }
  for (; k < n; ++k) {
    const double g[3] = {gx[k] * gx[k], gx[k] * gy[k], gy[k] * gy[k]};
    const double w[6] = {1.0, dx[k], dy[k], dx[k] * dx[k], dx[k] * dy[k], dy[k] * dy[k]};
    for (int m = 0; m < 3; ++m) {
      for (int i = 0; i < 6; ++i) moments[6 * m + i] += g[m] * w[i];
    }
  }
}
#endif

// Gauss-Newton Hessian of the first-order shape function, H = SD^T SD with
// SD = (gx, gx dx, gx dy, gy, gy dx, gy dy): H[(a,i),(b,j)] = sum g_a g_b w_i w_j, so 18 sums
// M[ab][q] = sum g_a g_b w_q (ab in {xx, xy, yy}, w = 1, dx, dy, dx^2, dx dy, dy^2) give all 36
// entries. Four independent partial sums per moment (vectorisable, no reassociation needed).
inline void hessian_moments(const double* __restrict gx, const double* __restrict gy,
                            const double* __restrict dx, const double* __restrict dy, std::size_t n,
                            double* moments) {
  double acc[18][4] = {};
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    for (int l = 0; l < 4; ++l) {
      const double x = gx[k + l], y = gy[k + l], u = dx[k + l], v = dy[k + l];
      const double g[3] = {x * x, x * y, y * y};
      const double w[6] = {1.0, u, v, u * u, u * v, v * v};
      for (int m = 0; m < 3; ++m) {
        for (int i = 0; i < 6; ++i) acc[6 * m + i][l] += g[m] * w[i];
      }
    }
  }
  for (int q = 0; q < 18; ++q) moments[q] = (acc[q][0] + acc[q][1]) + (acc[q][2] + acc[q][3]);
  for (; k < n; ++k) {
    const double g[3] = {gx[k] * gx[k], gx[k] * gy[k], gy[k] * gy[k]};
    const double w[6] = {1.0, dx[k], dy[k], dx[k] * dx[k], dx[k] * dy[k], dy[k] * dy[k]};
    for (int m = 0; m < 3; ++m) {
      for (int i = 0; i < 6; ++i) moments[6 * m + i] += g[m] * w[i];
    }
  }
}

// Assembles H (parameter order u, ux, uy, v, vx, vy) from the 18 moments.
inline Eigen::Matrix<double, 6, 6> hessian_from_moments(const double* moments) {
  // w_i w_j as an index into (1, dx, dy, dx^2, dx dy, dy^2), i, j in (1, dx, dy).
  constexpr int kProduct[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
  constexpr int kGradient[2][2] = {{0, 1}, {1, 2}};  // (x, x) -> xx, (x, y) -> xy, (y, y) -> yy
  Eigen::Matrix<double, 6, 6> h;
  for (int a = 0; a < 2; ++a) {
    for (int i = 0; i < 3; ++i) {
      for (int b = 0; b < 2; ++b) {
        for (int j = 0; j < 3; ++j) {
          h(3 * a + i, 3 * b + j) = moments[6 * kGradient[a][b] + kProduct[i][j]];
        }
      }
    }
  }
  return h;
}

struct Fit {
  PointStatus status = PointStatus::not_converged;
  ShapeParameters p;
  double zncc = 0.0;
  double residual_grey = 0.0;  // sqrt(ZNSSD * sum (f - fm)^2 / n) at the last iteration
  // sqrt of the (u, u) and (v, v) entries of H^-1: the standard deviation of u and v per grey
  // level of residual (the Gauss-Newton covariance sigma_r^2 H^-1).
  double u_sensitivity = 0.0, v_sensitivity = 0.0;
  int iterations = 0;
};

using SdMatrix = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 6>>;
using ColumnMap = Eigen::Map<const Eigen::VectorXd>;

// IC-GN on the subset ws.dx, ws.dy (Blaber et al. 2015, Eqs. 10-22 in their numbering: ZNSSD,
// first-order shape function, inverse composition). Everything that depends only on the
// reference is computed once per call: the zero-mean subset f - fm, its norm, the steepest-
// descent images SD (stored column-major, n x 6) and the Gauss-Newton Hessian H = SD^T SD. Each
// iteration is then one pass that interpolates the warped subset (no allocation: the workspace
// vectors keep their capacity) followed by vectorised reductions.
template <int N, bool kAvx2>
[[gnu::always_inline]] inline Fit gauss_newton(const ReferenceData& ref,
                                               const BSplineImage& deformed, int xc, int yc,
                                               const ShapeParameters& guess, const Options& o,
                                               Workspace& ws) {
  Fit fit;
  const std::size_t n = ws.dx.size();
  const auto ni = static_cast<Eigen::Index>(n);
  ws.f.resize(n);
  ws.sd.resize(6 * n);
  ws.g.resize(n);
  ws.ddx.resize(n);
  ws.ddy.resize(n);
  double* __restrict sd = ws.sd.data();
  double* __restrict fw = ws.f.data();
  double* __restrict ddxw = ws.ddx.data();
  double* __restrict ddyw = ws.ddy.data();
  const int* __restrict dxs = ws.dx.data();
  const int* __restrict dys = ws.dy.data();
  const std::size_t fstep = ref.f.step1();
  const double* f0 = ref.f.ptr<double>(0);
  const double* fx0 = ref.fx.ptr<double>(0);
  const double* fy0 = ref.fy.ptr<double>(0);
  double fm = 0.0;
  int dx_min = 0, dx_max = 0, dy_min = 0, dy_max = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const int dxk = dxs[k], dyk = dys[k];
    const std::size_t at = static_cast<std::size_t>(yc + dyk) * fstep + (xc + dxk);
    const double gx = fx0[at], gy = fy0[at];
    fw[k] = f0[at];
    fm += fw[k];
    ddxw[k] = dxk;
    ddyw[k] = dyk;
    sd[k] = gx;
    sd[n + k] = gx * dxk;
    sd[2 * n + k] = gx * dyk;
    sd[3 * n + k] = gy;
    sd[4 * n + k] = gy * dxk;
    sd[5 * n + k] = gy * dyk;
    dx_min = std::min(dx_min, dxk);
    dx_max = std::max(dx_max, dxk);
    dy_min = std::min(dy_min, dyk);
    dy_max = std::max(dy_max, dyk);
  }
  fm /= static_cast<double>(n);
  double ss = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = ws.f[k] - fm;
    ws.f[k] = d;
    ss += d * d;
  }
  const double df = std::sqrt(ss);
  if (!(df > 1e-9 * n)) {
    fit.status = PointStatus::no_texture;
    return fit;
  }
  // Steepest-descent images SD_k = grad f . dW/dp, Hessian H = SD^T SD, and the sums
  // A = SD^T (f - fm), S = SD^T 1 that let one pass per iteration form the ZNSSD gradient:
  // SD^T ((f - fm) - r (g - gm)) = A - r (SD^T g - gm S).
  const SdMatrix sdm(sd, ni, 6);
  const ColumnMap fz(ws.f.data(), ni);
  double moments[18];
  if constexpr (kAvx2) {
#ifdef KOLSKY_DIC_X86_AVX2
    hessian_moments_avx2(sd, sd + 3 * n, ddxw, ddyw, n, moments);
#endif
  } else {
    hessian_moments(sd, sd + 3 * n, ddxw, ddyw, n, moments);
  }
  const Mat6 hm = hessian_from_moments(moments);
  const Eigen::LLT<Mat6> llt(hm);
  if (llt.info() != Eigen::Success) {
    fit.status = PointStatus::no_texture;
    return fit;
  }
  const Vec6 a = sdm.transpose() * fz;
  const Vec6 ssd = sdm.colwise().sum().transpose();
  const double* coeffs = deformed.coefficients();
  const int stride = deformed.stride();
  const double radius = o.subset_radius_px;
  const double xmax = deformed.width() - 1.0, ymax = deformed.height() - 1.0;
  const double nd = static_cast<double>(n);
  const double* ddx = ws.ddx.data();
  const double* ddy = ws.ddy.data();
  double* g = ws.g.data();
  const ColumnMap gv(g, ni);
  ShapeParameters p = guess;
  for (int it = 1; it <= o.max_iterations; ++it) {
    fit.iterations = it;
    const double a11 = 1.0 + p.ux, a12 = p.uy, a21 = p.vx, a22 = 1.0 + p.vy;
    const double x0 = xc + p.u, y0 = yc + p.v;
    // The warped subset lies in the warped bounding box (affine map): when its four corners
    // are inside the image, so is every sample and the per-sample test is skipped.
    bool box_inside = true;
    for (int corner = 0; corner < 4; ++corner) {
      const double cx = corner & 1 ? dx_max : dx_min, cy = corner & 2 ? dy_max : dy_min;
      const double x = x0 + a11 * cx + a12 * cy, y = y0 + a21 * cx + a22 * cy;
      box_inside = box_inside && x >= 0.0 && y >= 0.0 && x <= xmax && y <= ymax;
    }
    if (box_inside) {
      for (std::size_t k = 0; k < n; ++k) {
        const double x = x0 + a11 * ddx[k] + a12 * ddy[k];
        const double y = y0 + a21 * ddx[k] + a22 * ddy[k];
        if constexpr (kAvx2 && N == 4) {
#ifdef KOLSKY_DIC_X86_AVX2
          g[k] = interpolate_cubic_avx2(coeffs, stride, x, y);
#endif
        } else if constexpr (kAvx2 && N == 6) {
#ifdef KOLSKY_DIC_X86_AVX2
          g[k] = interpolate_quintic_avx2(coeffs, stride, x, y);
#endif
        } else {
          g[k] = interpolate<N>(coeffs, stride, x, y);
        }
      }
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        const double x = x0 + a11 * ddx[k] + a12 * ddy[k];
        const double y = y0 + a21 * ddx[k] + a22 * ddy[k];
        if (!(x >= 0.0 && y >= 0.0 && x <= xmax && y <= ymax)) {
          fit.status = PointStatus::left_image;
          return fit;
        }
        if constexpr (kAvx2 && N == 4) {
#ifdef KOLSKY_DIC_X86_AVX2
          g[k] = interpolate_cubic_avx2(coeffs, stride, x, y);
#endif
        } else if constexpr (kAvx2 && N == 6) {
#ifdef KOLSKY_DIC_X86_AVX2
          g[k] = interpolate_quintic_avx2(coeffs, stride, x, y);
#endif
        } else {
          g[k] = interpolate<N>(coeffs, stride, x, y);
        }
      }
    }
    const double sg = gv.sum();
    const double gm = sg / nd;
    const double gg = gv.squaredNorm() - nd * gm * gm;
    const double dgn = std::sqrt(std::max(gg, 0.0));
    if (!(dgn > 1e-9 * nd)) {
      fit.status = PointStatus::low_correlation;
      return fit;
    }
    fit.zncc = fz.dot(gv) / (df * dgn);
    const double ratio = df / dgn;
    const Vec6 sdg = sdm.transpose() * gv;
    const Vec6 b = a - ratio * (sdg - gm * ssd);
    const Vec6 dp = -llt.solve(b);
    // W(p) <- W(p) o W(dp)^-1 (inverse composition), W = [1+ux uy u; vx 1+vy v; 0 0 1].
    // W(dp)^-1 = [B^-1, -B^-1 t] with B = I + grad(dp), t = (du, dv).
    const double b11 = 1.0 + dp[1], b12 = dp[2], b21 = dp[4], b22 = 1.0 + dp[5];
    const double det = b11 * b22 - b12 * b21;
    if (!(std::abs(det) > 1e-12)) {
      fit.status = PointStatus::not_converged;
      return fit;
    }
    const double i11 = b22 / det, i12 = -b12 / det, i21 = -b21 / det, i22 = b11 / det;
    const double it1 = -(i11 * dp[0] + i12 * dp[3]), it2 = -(i21 * dp[0] + i22 * dp[3]);
    p.ux = a11 * i11 + a12 * i21 - 1.0;
    p.uy = a11 * i12 + a12 * i22;
    p.u = a11 * it1 + a12 * it2 + p.u;
    p.vx = a21 * i11 + a22 * i21;
    p.vy = a21 * i12 + a22 * i22 - 1.0;
    p.v = a21 * it1 + a22 * it2 + p.v;
    const double norm = std::sqrt(
        dp[0] * dp[0] + dp[3] * dp[3] +
        radius * radius * (dp[1] * dp[1] + dp[2] * dp[2] + dp[4] * dp[4] + dp[5] * dp[5]));
    if (!std::isfinite(norm) || std::abs(p.u - guess.u) > 4.0 * radius ||
        std::abs(p.v - guess.v) > 4.0 * radius) {
      fit.status = PointStatus::not_converged;
      return fit;
    }
    if (norm < o.convergence_tolerance_px) {
      fit.p = p;
      fit.residual_grey = std::sqrt(std::max(0.0, 2.0 * (1.0 - fit.zncc)) * ss / nd);
      const Mat6 covariance = llt.solve(Mat6::Identity());
      fit.u_sensitivity = std::sqrt(std::max(0.0, covariance(0, 0)));
      fit.v_sensitivity = std::sqrt(std::max(0.0, covariance(3, 3)));
      fit.status = PointStatus::valid;
      return fit;
    }
  }
  fit.status = PointStatus::not_converged;
  return fit;
}

// The same IC-GN compiled twice: for any x86-64, and with AVX2 and FMA (wider vectors and
// fused multiply-adds in the interpolation and the reductions), chosen once at run time from the
// processor's features. Both give the same answer to rounding; on one machine every thread uses
// the same one.
#define KOLSKY_DIC_FIT_ARGS                                               \
  const ReferenceData &ref, const BSplineImage &deformed, int xc, int yc, \
      const ShapeParameters &guess, const Options &o, Workspace &ws
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) Fit gauss_newton_cubic_avx2(KOLSKY_DIC_FIT_ARGS) {
  return gauss_newton<4, true>(ref, deformed, xc, yc, guess, o, ws);
}
__attribute__((target("avx2,fma"))) Fit gauss_newton_quintic_avx2(KOLSKY_DIC_FIT_ARGS) {
  return gauss_newton<6, true>(ref, deformed, xc, yc, guess, o, ws);
}
bool has_avx2_fma() {
#ifdef KOLSKY_DIC_GENERIC_ONLY  // for comparing the two builds
  return false;
#endif
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}
#else
bool has_avx2_fma() { return false; }
#endif
Fit gauss_newton_cubic(KOLSKY_DIC_FIT_ARGS) {
  return gauss_newton<4, false>(ref, deformed, xc, yc, guess, o, ws);
}
Fit gauss_newton_quintic(KOLSKY_DIC_FIT_ARGS) {
  return gauss_newton<6, false>(ref, deformed, xc, yc, guess, o, ws);
}

Fit run_fit(KOLSKY_DIC_FIT_ARGS) {
  const bool cubic = deformed.interpolation() == Interpolation::bicubic;
#if defined(__x86_64__) && defined(__GNUC__)
  if (has_avx2_fma()) {
    return cubic ? gauss_newton_cubic_avx2(ref, deformed, xc, yc, guess, o, ws)
                 : gauss_newton_quintic_avx2(ref, deformed, xc, yc, guess, o, ws);
  }
#endif
  return cubic ? gauss_newton_cubic(ref, deformed, xc, yc, guess, o, ws)
               : gauss_newton_quintic(ref, deformed, xc, yc, guess, o, ws);
}
#undef KOLSKY_DIC_FIT_ARGS

#ifdef KOLSKY_DIC_X86_AVX2
__attribute__((target("avx2,fma"))) double kernel_value_avx2(const BSplineImage& image, double x,
                                                             double y) {
  return image.interpolation() == Interpolation::bicubic
             ? interpolate_cubic_avx2(image.coefficients(), image.stride(), x, y)
             : interpolate_quintic_avx2(image.coefficients(), image.stride(), x, y);
}
#endif

}  // namespace

double kernel_value(const BSplineImage& image, double x, double y, bool* used_simd) {
  if (used_simd) *used_simd = false;
#ifdef KOLSKY_DIC_X86_AVX2
  if (has_avx2_fma()) {
    if (used_simd) *used_simd = true;
    return kernel_value_avx2(image, x, y);
  }
#endif
  return image.interpolation() == Interpolation::bicubic
             ? interpolate<4>(image.coefficients(), image.stride(), x, y)
             : interpolate<6>(image.coefficients(), image.stride(), x, y);
}

namespace {

// Keeps the subset pixels outside a coherent patch of large normalised residuals (5 x 5 local
// mean of N r^2 above max(4 median, 0.25); N r^2 ~ 2 for uncorrelated pixels), connected to
// the centre and farther than the interpolation stencil from the cut. Returns false when the
// centre itself lies in the patch or within that margin.
bool cut_discontinuity(const BSplineImage& deformed, int xc, int yc, const ShapeParameters* p,
                       int radius, Workspace& ws, double noise_level, bool* changed,
                       double* median_out = nullptr) {
  *changed = false;
  const std::size_t n = ws.dx.size();
  ws.g.resize(n);
  if (p) {
    const double a11 = 1.0 + p->ux, a12 = p->uy, a21 = p->vx, a22 = 1.0 + p->vy;
    for (std::size_t k = 0; k < n; ++k) {
      const double x = xc + p->u + a11 * ws.dx[k] + a12 * ws.dy[k];
      const double y = yc + p->v + a21 * ws.dx[k] + a22 * ws.dy[k];
      if (!deformed.inside(x, y)) return false;
      ws.g[k] = deformed.value(x, y);
    }
  }
  double fm = 0.0, gm = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    fm += ws.f[k];
    gm += ws.g[k];
  }
  fm /= n;
  gm /= n;
  double ff = 0.0, gg = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    ff += (ws.f[k] - fm) * (ws.f[k] - fm);
    gg += (ws.g[k] - gm) * (ws.g[k] - gm);
  }
  const double sf = 1.0 / std::sqrt(ff), sg = 1.0 / std::sqrt(gg);
  // N r^2 on the (2R+1)^2 square, with integral images of values and counts for the 5 x 5
  // local means.
  const int side = 2 * radius + 1, is = side + 1;
  ws.map.assign(static_cast<std::size_t>(is) * is * 2, 0.0);
  double* sum = ws.map.data();
  double* cnt = ws.map.data() + static_cast<std::size_t>(is) * is;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = (ws.f[k] - fm) * sf - (ws.g[k] - gm) * sg;
    const int idx = (ws.dy[k] + radius + 1) * is + ws.dx[k] + radius + 1;
    sum[idx] = static_cast<double>(n) * r * r;
    cnt[idx] = 1.0;
  }
  for (int y = 1; y < is; ++y) {
    for (int x = 1; x < is; ++x) {
      const int i = y * is + x;
      sum[i] += sum[i - 1] + sum[i - is] - sum[i - is - 1];
      cnt[i] += cnt[i - 1] + cnt[i - is] - cnt[i - is - 1];
    }
  }
  auto box = [&](const double* a, int x0, int y0, int x1, int y1) {  // inclusive, 1-based
    return a[y1 * is + x1] - a[(y0 - 1) * is + x1] - a[y1 * is + x0 - 1] +
           a[(y0 - 1) * is + x0 - 1];
  };
  ws.smooth.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int x = ws.dx[k] + radius + 1, y = ws.dy[k] + radius + 1;
    const int x0 = std::max(1, x - 2), x1 = std::min(side, x + 2);
    const int y0 = std::max(1, y - 2), y1 = std::min(side, y + 2);
    ws.smooth[k] = box(sum, x0, y0, x1, y1) / box(cnt, x0, y0, x1, y1);
  }
  std::vector<double>& sorted = ws.residual;
  sorted = ws.smooth;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  if (median_out) *median_out = sorted[n / 2];
  const double threshold = std::max(4.0 * (noise_level > 0.0 ? noise_level : sorted[n / 2]), 0.25);
  std::size_t below = 0, centre_k = n;
  ws.map_count.assign(static_cast<std::size_t>(side) * side, 0);  // 1 = kept candidate
  for (std::size_t k = 0; k < n; ++k) {
    if (ws.smooth[k] < threshold) {
      ws.map_count[(ws.dy[k] + radius) * side + ws.dx[k] + radius] = 1;
      ++below;
    }
    if (ws.dx[k] == 0 && ws.dy[k] == 0) centre_k = k;
  }
  if (centre_k == n || !(ws.smooth[centre_k] < threshold)) return false;
  if (below == n) return true;
  // Keep the part connected to the centre.
  ws.flood.assign(static_cast<std::size_t>(side) * side, 0);
  std::vector<int> stack{radius * side + radius};
  ws.flood[radius * side + radius] = 1;
  std::vector<int> kept_dx, kept_dy;
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    const int x = k % side, y = k / side;
    kept_dx.push_back(x - radius);
    kept_dy.push_back(y - radius);
    const int nb[4] = {k + 1, k - 1, k + side, k - side};
    const bool ok[4] = {x + 1 < side, x > 0, y + 1 < side, y > 0};
    for (int m = 0; m < 4; ++m) {
      if (!ok[m] || ws.flood[nb[m]] || !ws.map_count[nb[m]]) continue;
      ws.flood[nb[m]] = 1;
      stack.push_back(nb[m]);
    }
  }
  // Drop kept pixels within `margin` (Chebyshev) of a cut one: the interpolation stencil of
  // the deformed image (+-2 px bicubic, +-3 px biquintic) straddles the discontinuity there.
  const int margin = deformed.interpolation() == Interpolation::bicubic ? 2 : 3;
  std::fill(sum, sum + static_cast<std::size_t>(is) * is, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const int cell = (ws.dy[k] + radius) * side + ws.dx[k] + radius;
    if (!ws.flood[cell]) sum[(ws.dy[k] + radius + 1) * is + ws.dx[k] + radius + 1] = 1.0;
  }
  for (int y = 1; y < is; ++y) {
    for (int x = 1; x < is; ++x) {
      const int i = y * is + x;
      sum[i] += sum[i - 1] + sum[i - is] - sum[i - is - 1];
    }
  }
  ws.dx.clear();
  ws.dy.clear();
  bool centre_kept = false;
  for (std::size_t k = 0; k < kept_dx.size(); ++k) {
    const int x = kept_dx[k] + radius + 1, y = kept_dy[k] + radius + 1;
    const double near_cut = box(sum, std::max(1, x - margin), std::max(1, y - margin),
                                std::min(side, x + margin), std::min(side, y + margin));
    if (near_cut > 0.5) continue;
    ws.dx.push_back(kept_dx[k]);
    ws.dy.push_back(kept_dy[k]);
    centre_kept = centre_kept || (kept_dx[k] == 0 && kept_dy[k] == 0);
  }
  *changed = true;
  return centre_kept;
}

}  // namespace

double residual_level(const ReferenceData& ref, const BSplineImage& deformed, int xc, int yc,
                      const ShapeParameters& p, const Options& o, Workspace& ws) {
  build_subset(ref, xc, yc, o.subset_radius_px, ws);
  ws.f.resize(ws.dx.size());
  for (std::size_t k = 0; k < ws.dx.size(); ++k) {
    ws.f[k] = ref.f.at<double>(yc + ws.dy[k], xc + ws.dx[k]);
  }
  bool changed = false;
  double median = 0.0;
  if (!cut_discontinuity(deformed, xc, yc, &p, o.subset_radius_px, ws, 0.0, &changed, &median)) {
    return 0.0;
  }
  return median;
}

bool subset_large_enough(const ReferenceData& ref, int xc, int yc, const Options& o,
                         Workspace& ws) {
  build_subset(ref, xc, yc, o.subset_radius_px, ws);
  return ws.dx.size() >= o.min_subset_fraction * ref.circle_dx.size() && ws.dx.size() >= 6;
}

SubsetOutcome solve_pixels(const ReferenceData& ref, const BSplineImage& deformed, int xc, int yc,
                           const ShapeParameters& guess, const Options& o, Workspace& ws) {
  SubsetOutcome out;
  const Fit fit = run_fit(ref, deformed, xc, yc, guess, o, ws);
  out.status = fit.status;
  if (fit.status == PointStatus::valid && fit.zncc < o.min_correlation) {
    out.status = PointStatus::low_correlation;
  }
  out.solution.p = fit.p;
  out.solution.zncc = fit.zncc;
  out.solution.residual_grey = fit.residual_grey;
  out.solution.displacement_sd_px =
      fit.residual_grey * std::max(fit.u_sensitivity, fit.v_sensitivity);
  out.solution.iterations = fit.iterations;
  out.solution.pixels = static_cast<int>(ws.dx.size());
  return out;
}

void subset_pixels(const ReferenceData& ref, int xc, int yc, const Options& o, Workspace& ws) {
  build_subset(ref, xc, yc, o.subset_radius_px, ws);
}

SubsetOutcome solve_subset(const ReferenceData& ref, const BSplineImage& deformed, int xc, int yc,
                           const ShapeParameters& guess, bool guess_converged, double noise_level,
                           const Options& o, Workspace& ws) {
  SubsetOutcome out;
  build_subset(ref, xc, yc, o.subset_radius_px, ws);
  const std::size_t full = ref.circle_dx.size();
  const bool truncated_at_roi = ws.dx.size() < full;
  auto enough = [&] { return ws.dx.size() >= o.min_subset_fraction * full && ws.dx.size() >= 6; };
  if (!enough()) {
    out.status = PointStatus::too_few_pixels;
    return out;
  }
  Fit fit = run_fit(ref, deformed, xc, yc, guess, o, ws);
  bool cut = false;
  // The check is skipped when the subset's ZNSSD (the mean of N r^2 over it) exceeds the frame's
  // noise level by less than 0.02: a 5 x 5 patch at the threshold (3.5 % of a radius-15 subset)
  // already adds about 0.03.
  const bool suspicious = !(noise_level > 0.0) || 2.0 * (1.0 - fit.zncc) > noise_level + 0.02;
  if (fit.status == PointStatus::valid && o.truncate_discontinuities && suspicious) {
    // Residuals at the converged parameters (the last iteration's samples) show a patch that
    // does not follow the subset's deformation. If there is one, segment at the converged
    // neighbour's parameters, which match the neighbour's side of a crack exactly while the
    // fit may have bent into a compromise across it; cut, refit, and check once more.
    const std::vector<int> all_dx = ws.dx, all_dy = ws.dy;
    bool changed = false;
    const bool centre_ok =
        cut_discontinuity(deformed, xc, yc, nullptr, o.subset_radius_px, ws, noise_level, &changed);
    if (!centre_ok || changed) {
      // The threshold follows the frame's noise level (from the unit's seed) when known, so a
      // refit that bends into a compromise fails the later checks.
      ws.dx = all_dx;
      ws.dy = all_dy;
      const ShapeParameters start_at = guess_converged ? guess : fit.p;
      ShapeParameters at = start_at;
      bool verified = false;
      for (int round = 0; round < 3; ++round) {
        if (!cut_discontinuity(deformed, xc, yc, &at, o.subset_radius_px, ws, noise_level,
                               &changed)) {
          out.status = PointStatus::discontinuity;
          return out;
        }
        if (!changed && round > 0) {
          verified = true;
          break;
        }
        if (!enough()) {
          out.status = PointStatus::discontinuity;
          return out;
        }
        cut = cut || changed;
        const int previous_iterations = fit.iterations;
        fit = run_fit(ref, deformed, xc, yc, start_at, o, ws);
        fit.iterations += previous_iterations;
        if (fit.status != PointStatus::valid) break;
        at = fit.p;
      }
      if (fit.status == PointStatus::valid && !verified) {
        out.status = PointStatus::discontinuity;
        return out;
      }
    }
  }
  if (fit.status != PointStatus::valid) {
    out.status = fit.status;
    return out;
  }
  if (fit.zncc < o.min_correlation) {
    out.status = PointStatus::low_correlation;
    return out;
  }
  out.status = PointStatus::valid;
  out.solution.p = fit.p;
  out.solution.zncc = fit.zncc;
  out.solution.residual_grey = fit.residual_grey;
  out.solution.displacement_sd_px =
      fit.residual_grey * std::max(fit.u_sensitivity, fit.v_sensitivity);
  out.solution.iterations = fit.iterations;
  out.solution.pixels = static_cast<int>(ws.dx.size());
  out.solution.truncated_at_roi = truncated_at_roi;
  out.solution.truncated_at_discontinuity = cut;
  return out;
}

}  // namespace kolsky::dic::detail
