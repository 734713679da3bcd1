#pragma once
// Shared helpers of the DIC tests: the speckle used throughout and error statistics.
#include <cmath>
#include <vector>

#include "kolsky/dic/correlate.h"
#include "kolsky/dic/speckle.h"

namespace kolsky::dic::testing {

// A speckle of ~3 px spots covering the image with margin, like a good sprayed pattern.
inline SpeckleOptions test_speckle(int size_px, std::uint64_t seed = 7) {
  SpeckleOptions s;
  s.x_min_px = s.y_min_px = -64.0;
  s.x_max_px = s.y_max_px = size_px + 64.0;
  s.spot_sigma_px = 0.9;
  s.spots_per_px2 = 0.15;
  s.background = 0.1;
  s.contrast = 0.8;
  s.seed = seed;
  return s;
}

struct Stats {
  double mean = 0.0, std = 0.0, max_abs = 0.0;
  int n = 0;
};

inline Stats stats(const std::vector<double>& e) {
  Stats s;
  s.n = static_cast<int>(e.size());
  if (e.empty()) return s;
  for (double v : e) {
    s.mean += v;
    s.max_abs = std::max(s.max_abs, std::abs(v));
  }
  s.mean /= e.size();
  for (double v : e) s.std += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(s.std / e.size());
  return s;
}

}  // namespace kolsky::dic::testing
