#include "kolsky/bar/filter.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace kolsky::bar {
namespace {
struct Biquad {
  double b0, b1, b2, a1, a2;
};

// Butterworth (Q = 1/sqrt 2) low-pass by the bilinear transform with prewarping.
Biquad butterworth(double dt_s, double cutoff_Hz) {
  const double k = std::tan(3.14159265358979323846 * cutoff_Hz * dt_s);
  const double q = 1.0 / std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + k / q + k * k);
  Biquad f;
  f.b0 = k * k * norm;
  f.b1 = 2.0 * f.b0;
  f.b2 = f.b0;
  f.a1 = 2.0 * (k * k - 1.0) * norm;
  f.a2 = (1.0 - k / q + k * k) * norm;
  return f;
}

// Direct form II transposed, started in steady state for the first sample.
void run(const Biquad& f, std::vector<double>& x) {
  if (x.empty()) return;
  const double x0 = x.front();
  // Steady state for constant input x0 (DC gain 1): output x0.
  double z1 = x0 - f.b0 * x0;
  double z2 = f.b2 * x0 - f.a2 * x0;
  for (double& v : x) {
    const double in = v;
    const double out = f.b0 * in + z1;
    z1 = f.b1 * in - f.a1 * out + z2;
    z2 = f.b2 * in - f.a2 * out;
    v = out;
  }
}
}  // namespace

std::vector<double> lowpass_zero_phase(const std::vector<double>& x, double dt_s,
                                       double cutoff_Hz) {
  assert(dt_s > 0.0 && cutoff_Hz > 0.0 && cutoff_Hz < 0.5 / dt_s);
  const std::size_t n = x.size();
  if (n < 3) return x;
  const Biquad f = butterworth(dt_s, cutoff_Hz);
  const std::size_t pad =
      std::min<std::size_t>(n - 1, static_cast<std::size_t>(std::ceil(3.0 / (cutoff_Hz * dt_s))));
  std::vector<double> y;
  y.reserve(n + 2 * pad);
  for (std::size_t i = pad; i >= 1; --i) y.push_back(2.0 * x.front() - x[i]);
  y.insert(y.end(), x.begin(), x.end());
  for (std::size_t i = 1; i <= pad; ++i) y.push_back(2.0 * x.back() - x[n - 1 - i]);
  run(f, y);
  std::reverse(y.begin(), y.end());
  run(f, y);
  std::reverse(y.begin(), y.end());
  return std::vector<double>(y.begin() + static_cast<std::ptrdiff_t>(pad),
                             y.begin() + static_cast<std::ptrdiff_t>(pad + n));
}

}  // namespace kolsky::bar
