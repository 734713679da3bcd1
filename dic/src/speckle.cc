#include "kolsky/dic/speckle.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

namespace kolsky::dic {

namespace fields {

DisplacementField translation(double u_px, double v_px) {
  return [=](double, double) { return Displacement{u_px, v_px}; };
}

DisplacementField linear(double ux, double uy, double vx, double vy, double cx, double cy) {
  return [=](double x, double y) {
    return Displacement{ux * (x - cx) + uy * (y - cy), vx * (x - cx) + vy * (y - cy)};
  };
}

DisplacementField homogeneous_strain(double exx, double eyy, double exy, double cx, double cy) {
  return linear(exx, exy, exy, eyy, cx, cy);
}

DisplacementField rotation(double angle_rad, double cx, double cy) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return [=](double x, double y) {
    const double dx = x - cx, dy = y - cy;
    return Displacement{c * dx - s * dy - dx, s * dx + c * dy - dy};
  };
}

DisplacementField sinusoid(double au, double av, double wavelength_px, double direction_rad,
                           double phase_rad) {
  const double kx = std::cos(direction_rad), ky = std::sin(direction_rad);
  const double k = 2.0 * 3.14159265358979323846 / wavelength_px;
  return [=](double x, double y) {
    const double s = std::sin(k * (kx * x + ky * y) + phase_rad);
    return Displacement{au * s, av * s};
  };
}

DisplacementField crack(double x0, double y0, double angle_rad, double ju, double jv) {
  const double nx = -std::sin(angle_rad), ny = std::cos(angle_rad);
  return [=](double x, double y) {
    return (x - x0) * nx + (y - y0) * ny > 0.0 ? Displacement{ju, jv} : Displacement{0.0, 0.0};
  };
}

DisplacementField sum(DisplacementField a, DisplacementField b) {
  return [a = std::move(a), b = std::move(b)](double x, double y) {
    const Displacement da = a(x, y), db = b(x, y);
    return Displacement{da.u + db.u, da.v + db.v};
  };
}

}  // namespace fields

SpecklePattern::SpecklePattern(const SpeckleOptions& options) : options_(options) {
  if (!(options.spot_sigma_px > 0.0) || !(options.spots_per_px2 > 0.0) ||
      !(options.x_max_px > options.x_min_px) || !(options.y_max_px > options.y_min_px)) {
    throw std::invalid_argument("SpecklePattern: bad options");
  }
  const double sigma_max = 1.25 * options.spot_sigma_px;
  const double cutoff = 5.0 * sigma_max;  // exp(-12.5) = 4e-6 of a spot's peak
  cutoff2_ = cutoff * cutoff;
  cell_ = cutoff;
  const double w = options.x_max_px - options.x_min_px, h = options.y_max_px - options.y_min_px;
  cells_x_ = static_cast<int>(std::ceil(w / cell_)) + 1;
  cells_y_ = static_cast<int>(std::ceil(h / cell_)) + 1;
  const auto count = static_cast<std::size_t>(std::llround(options.spots_per_px2 * w * h));
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> ux(options.x_min_px, options.x_max_px);
  std::uniform_real_distribution<double> uy(options.y_min_px, options.y_max_px);
  std::uniform_real_distribution<double> us(0.75, 1.25), ua(0.5, 1.5);
  std::vector<Spot> raw(count);
  std::vector<int> cell_of(count);
  std::vector<int> counts(static_cast<std::size_t>(cells_x_) * cells_y_ + 1, 0);
  for (std::size_t i = 0; i < count; ++i) {
    const double x = ux(rng), y = uy(rng);
    const double sigma = options.spot_sigma_px * us(rng);
    raw[i] = Spot{x, y, 1.0 / (2.0 * sigma * sigma), ua(rng)};
    const int cx = static_cast<int>((x - options.x_min_px) / cell_);
    const int cy = static_cast<int>((y - options.y_min_px) / cell_);
    cell_of[i] = cy * cells_x_ + cx;
    ++counts[cell_of[i] + 1];
  }
  for (std::size_t c = 1; c < counts.size(); ++c) counts[c] += counts[c - 1];
  cell_start_ = counts;
  spots_.resize(count);
  std::vector<int> fill(counts.begin(), counts.end() - 1);
  for (std::size_t i = 0; i < count; ++i) spots_[fill[cell_of[i]]++] = raw[i];
}

double SpecklePattern::intensity(double x, double y) const {
  const int cx = static_cast<int>(std::floor((x - options_.x_min_px) / cell_));
  const int cy = static_cast<int>(std::floor((y - options_.y_min_px) / cell_));
  double s = 0.0;
  for (int j = std::max(cy - 1, 0); j <= std::min(cy + 1, cells_y_ - 1); ++j) {
    for (int i = std::max(cx - 1, 0); i <= std::min(cx + 1, cells_x_ - 1); ++i) {
      const int c = j * cells_x_ + i;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const Spot& p = spots_[k];
        const double d2 = (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y);
        if (d2 < cutoff2_) s += p.amplitude * std::exp(-d2 * p.inv_two_sigma2);
      }
    }
  }
  return options_.background + options_.contrast * (1.0 - std::exp(-s));
}

bool material_point(const DisplacementField& field, double x, double y, double* X, double* Y) {
  // Fixed-point iteration X <- x - u(X) (converges for |grad u| < 1, the usual case) ...
  double px = x, py = y;
  for (int it = 0; it < 40; ++it) {
    const Displacement d = field(px, py);
    const double nx = x - d.u, ny = y - d.v;
    const double step = std::abs(nx - px) + std::abs(ny - py);
    px = nx;
    py = ny;
    if (step < 1e-12) break;
  }
  auto residual = [&](double a, double b, double* rx, double* ry) {
    const Displacement d = field(a, b);
    *rx = a + d.u - x;
    *ry = b + d.v - y;
  };
  double rx = 0, ry = 0;
  residual(px, py, &rx, &ry);
  if (std::abs(rx) + std::abs(ry) > 1e-9) {
    // ... else Newton on X + u(X) = x with a central-difference Jacobian (large rotations).
    px = x;
    py = y;
    constexpr double h = 1e-5;
    for (int it = 0; it < 40; ++it) {
      residual(px, py, &rx, &ry);
      if (std::abs(rx) + std::abs(ry) < 1e-11) break;
      double ax, ay, bx, by, cx, cy, dx, dy;
      residual(px + h, py, &ax, &ay);
      residual(px - h, py, &bx, &by);
      residual(px, py + h, &cx, &cy);
      residual(px, py - h, &dx, &dy);
      const double j11 = (ax - bx) / (2 * h), j21 = (ay - by) / (2 * h);
      const double j12 = (cx - dx) / (2 * h), j22 = (cy - dy) / (2 * h);
      const double det = j11 * j22 - j12 * j21;
      if (!(std::abs(det) > 1e-12)) break;
      px -= (j22 * rx - j12 * ry) / det;
      py -= (-j21 * rx + j11 * ry) / det;
    }
    residual(px, py, &rx, &ry);
  }
  *X = px;
  *Y = py;
  return std::abs(rx) + std::abs(ry) < 1e-9;
}

cv::Mat render_speckle(const SpecklePattern& pattern, const RenderOptions& o,
                       const DisplacementField& field, int num_threads) {
  if (o.width_px < 1 || o.height_px < 1 || o.supersampling < 1 ||
      (o.bit_depth != 8 && o.bit_depth != 10 && o.bit_depth != 12 && o.bit_depth != 16) ||
      o.noise_std < 0.0 || o.poisson_full_well < 0.0 || o.blur_sigma_px < 0.0) {
    throw std::invalid_argument("render_speckle: bad RenderOptions");
  }
  cv::Mat image(o.height_px, o.width_px, CV_64F);
  const int n = o.supersampling;
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
  for (int r = 0; r < o.height_px; ++r) {
    double* row = image.ptr<double>(r);
    for (int c = 0; c < o.width_px; ++c) {
      double acc = 0.0;
      for (int j = 0; j < n; ++j) {
        const double y = r - 0.5 + (j + 0.5) / n;
        for (int i = 0; i < n; ++i) {
          const double x = c - 0.5 + (i + 0.5) / n;
          double X = x, Y = y;
          if (!field || material_point(field, x, y, &X, &Y)) {
            acc += pattern.intensity(X, Y);
          } else {
            acc += o.gap_intensity;
          }
        }
      }
      row[c] = acc / (n * n);
    }
  }
  if (o.blur_sigma_px > 0.0) {
    cv::GaussianBlur(image, image, cv::Size(0, 0), o.blur_sigma_px, o.blur_sigma_px,
                     cv::BORDER_REFLECT);
  }
  const double full = std::ldexp(1.0, o.bit_depth) - 1.0;
  cv::Mat out(o.height_px, o.width_px, CV_16U);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int r = 0; r < o.height_px; ++r) {
    std::mt19937_64 rng(o.noise_seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(r));
    std::normal_distribution<double> gauss(0.0, 1.0);
    const double* in = image.ptr<double>(r);
    std::uint16_t* dst = out.ptr<std::uint16_t>(r);
    for (int c = 0; c < o.width_px; ++c) {
      double value = in[c];
      if (o.poisson_full_well > 0.0) {
        const double mean = value * o.poisson_full_well;
        if (mean > 0.0) {
          std::poisson_distribution<long long> shot(mean);
          value = static_cast<double>(shot(rng)) / o.poisson_full_well;
        } else {
          value = 0.0;
        }
      }
      if (o.noise_std > 0.0) value += o.noise_std * gauss(rng);
      dst[c] = static_cast<std::uint16_t>(std::lround(std::clamp(value, 0.0, 1.0) * full));
    }
  }
  return out;
}

}  // namespace kolsky::dic
