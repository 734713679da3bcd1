#include "kolsky/pipelines/synthetic_frames.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace kolsky::pipelines {

cv::Mat render_body_image(const dic::SpecklePattern& pattern, const BlockCorners& blocks,
                          const BodyImageOptions& o) {
  if (o.width_px < 1 || o.height_px < 1 || o.supersampling < 1 || o.supersampling > 8 ||
      o.bit_depth < 8 || o.bit_depth > 16 || o.noise_std < 0.0) {
    throw std::invalid_argument("render_body_image: bad options");
  }
  if (blocks.reference_px.size() != blocks.current_px.size()) {
    throw std::invalid_argument("render_body_image: reference and current corner counts differ");
  }
  const int W = o.width_px, H = o.height_px, n = o.supersampling;
  // Bin triangles by the image rows their deformed bounding box covers.
  const int band_rows = 8;
  const int bands = (H + band_rows - 1) / band_rows;
  std::vector<std::vector<int>> in_band(static_cast<std::size_t>(bands));
  for (std::size_t t = 0; t < blocks.current_px.size(); ++t) {
    const auto& c = blocks.current_px[t];
    const double y_lo = std::min({c[1], c[3], c[5]}), y_hi = std::max({c[1], c[3], c[5]});
    const int b0 = std::max(0, static_cast<int>(std::floor((y_lo + 0.5) / band_rows)));
    const int b1 = std::min(bands - 1, static_cast<int>(std::floor((y_hi + 0.5) / band_rows)));
    for (int b = b0; b <= b1; ++b)
      in_band[static_cast<std::size_t>(b)].push_back(static_cast<int>(t));
  }
  std::vector<double> sum(static_cast<std::size_t>(W) * H, 0.0);
  // One bit per sub-sample: a sub-sample on an edge shared by two blocks is counted once.
  std::vector<std::uint64_t> covered(static_cast<std::size_t>(W) * H, 0);
  const double step = 1.0 / n;
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, o.num_threads))
  for (int b = 0; b < bands; ++b) {
    const int row_lo = b * band_rows, row_hi = std::min(H, row_lo + band_rows);
    for (int t : in_band[static_cast<std::size_t>(b)]) {
      const auto& c = blocks.current_px[static_cast<std::size_t>(t)];
      const auto& r = blocks.reference_px[static_cast<std::size_t>(t)];
      const double det = (c[2] - c[0]) * (c[5] - c[1]) - (c[4] - c[0]) * (c[3] - c[1]);
      if (std::abs(det) < 1e-12) continue;
      const double x_lo = std::min({c[0], c[2], c[4]}), x_hi = std::max({c[0], c[2], c[4]});
      const double y_lo = std::min({c[1], c[3], c[5]}), y_hi = std::max({c[1], c[3], c[5]});
      // Sub-sample k of pixel p sits at p - 0.5 + (k + 0.5) / n.
      const int sx0 = std::max(0, static_cast<int>(std::ceil((x_lo + 0.5) * n - 0.5)));
      const int sx1 = std::min(W * n - 1, static_cast<int>(std::floor((x_hi + 0.5) * n - 0.5)));
      const int sy0 = std::max(row_lo * n, static_cast<int>(std::ceil((y_lo + 0.5) * n - 0.5)));
      const int sy1 =
          std::min(row_hi * n - 1, static_cast<int>(std::floor((y_hi + 0.5) * n - 0.5)));
      for (int sy = sy0; sy <= sy1; ++sy) {
        const double y = -0.5 + (sy + 0.5) * step;
        for (int sx = sx0; sx <= sx1; ++sx) {
          const double x = -0.5 + (sx + 0.5) * step;
          // Barycentric coordinates in the deformed triangle.
          const double l1 = ((x - c[0]) * (c[5] - c[1]) - (c[4] - c[0]) * (y - c[1])) / det;
          const double l2 = ((c[2] - c[0]) * (y - c[1]) - (x - c[0]) * (c[3] - c[1])) / det;
          const double l0 = 1.0 - l1 - l2;
          const double eps = -1e-12;
          if (l0 < eps || l1 < eps || l2 < eps) continue;
          const std::size_t p =
              static_cast<std::size_t>(sy / n) * W + static_cast<std::size_t>(sx / n);
          const std::uint64_t bit = std::uint64_t{1} << ((sy % n) * n + (sx % n));
          if (covered[p] & bit) continue;
          covered[p] |= bit;
          const double X = l0 * r[0] + l1 * r[2] + l2 * r[4];
          const double Y = l0 * r[1] + l1 * r[3] + l2 * r[5];
          sum[p] += pattern.intensity(X, Y);
        }
      }
    }
  }
  cv::Mat image(H, W, CV_16U);
  std::mt19937_64 rng(o.noise_seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double full = std::ldexp(1.0, o.bit_depth) - 1.0;
  const int per_pixel = n * n;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * W + x;
      const int seen = __builtin_popcountll(covered[p]);
      double value = (sum[p] + (per_pixel - seen) * o.gap_intensity) / per_pixel;
      if (o.noise_std > 0.0) value += o.noise_std * noise(rng);
      image.at<std::uint16_t>(y, x) =
          static_cast<std::uint16_t>(std::lround(std::clamp(value, 0.0, 1.0) * full));
    }
  }
  return image;
}

}  // namespace kolsky::pipelines
