#include "kolsky/bar/dispersion.h"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>

namespace kolsky::bar {
namespace {
constexpr double kPi = 3.14159265358979323846;

// J0(sqrt(s)) for s >= 0, I0(sqrt(-s)) for s < 0: an entire function of s.
double c0_fn(double s) {
  return s >= 0.0 ? std::cyl_bessel_j(0.0, std::sqrt(s)) : std::cyl_bessel_i(0.0, std::sqrt(-s));
}
// J1(sqrt(s)) / sqrt(s), I1(sqrt(-s)) / sqrt(-s); 1/2 at s = 0.
double c1_fn(double s) {
  if (std::abs(s) < 1e-12) return 0.5 - s / 16.0;
  if (s > 0.0) {
    const double x = std::sqrt(s);
    return std::cyl_bessel_j(1.0, x) / x;
  }
  const double x = std::sqrt(-s);
  return std::cyl_bessel_i(1.0, x) / x;
}

// Frequency equation in the real form (radius a = 1), divided by beta a and scaled by k^-4.
// x = c / c_0, speeds relative to c_0.
double frequency_function(double x, double k, double c1_rel, double c2_rel) {
  const double k2 = k * k;
  const double a2 = k2 * (x * x / (c1_rel * c1_rel) - 1.0);  // alpha^2
  const double b2 = k2 * (x * x / (c2_rel * c2_rel) - 1.0);  // beta^2
  const double ca0 = c0_fn(a2), ca1 = c1_fn(a2);
  const double cb0 = c0_fn(b2), cb1 = c1_fn(b2);
  const double f = 2.0 * a2 * (b2 + k2) * ca1 * cb1 - (b2 - k2) * (b2 - k2) * ca0 * cb1 -
                   4.0 * k2 * a2 * ca1 * cb0;
  return f / (k2 * k2);
}

struct Speeds {
  double c1_rel;  // dilatational / c_0
  double c2_rel;  // shear / c_0
};
Speeds relative_speeds(double nu) {
  return {std::sqrt((1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))),
          1.0 / std::sqrt(2.0 * (1.0 + nu))};
}

// The root nearest to `start` (the first mode continued from the previous a/Lambda): the
// brackets [start - j h, start - (j-1) h] and [start + (j-1) h, start + j h] are tried for
// j = 1, 2, ... and the first sign change is bisected. The first mode's phase velocity dips
// slightly below the Rayleigh speed before approaching it, so the root may move up.
double bisect(double a, double b, double k, const Speeds& s) {
  double fa = frequency_function(a, k, s.c1_rel, s.c2_rel);
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (a + b);
    const double fm = frequency_function(m, k, s.c1_rel, s.c2_rel);
    if ((fm <= 0.0) == (fa <= 0.0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

double first_mode_root(double k, const Speeds& s, double start) {
  const double h = 5e-4;
  const double top = 1.0 + 1e-9;
  auto f = [&](double x) { return frequency_function(x, k, s.c1_rel, s.c2_rel); };
  const double f0 = f(std::min(start, top));
  double down = std::min(start, top), f_down = f0;
  double up = down, f_up = f0;
  for (int j = 0; j < 4000; ++j) {
    if (down - h > 0.0) {
      const double x = down - h, fx = f(x);
      if ((fx <= 0.0) != (f_down <= 0.0)) return bisect(x, down, k, s);
      down = x;
      f_down = fx;
    }
    if (up + h <= top) {
      const double x = up + h, fx = f(x);
      if ((fx <= 0.0) != (f_up <= 0.0)) return bisect(up, x, k, s);
      up = x;
      f_up = fx;
    }
    if (down - h <= 0.0 && up + h > top) break;
  }
  return start;  // not reached for 0 < nu < 0.5: the first mode lies between 0.5 c_0 and c_0
}
// Mean over surface axial strain of the first mode at wavenumber k (radius 1) and phase
// velocity ratio x, in the real form (pochhammer_strain_ratio in dispersion.h; both the mean
// and the surface value multiplied by (k^2 - beta^2) J1(beta a) / (beta a) and divided by k^2).
double strain_ratio_at(double x, double k, const Speeds& s) {
  const double k2 = k * k;
  const double a2 = k2 * (x * x / (s.c1_rel * s.c1_rel) - 1.0);  // alpha^2
  const double b2 = k2 * (x * x / (s.c2_rel * s.c2_rel) - 1.0);  // beta^2
  const double ca0 = c0_fn(a2), ca1 = c1_fn(a2);
  const double cb0 = c0_fn(b2), cb1 = c1_fn(b2);
  const double mean = 2.0 * ca1 * (k2 - b2 + 2.0 * a2) * cb1 / k2;
  const double surface = (ca0 * (k2 - b2) * cb1 + 2.0 * a2 * ca1 * cb0) / k2;
  return mean / surface;
}

// Smallest 2^a 3^b 5^c >= n: sizes the mixed-radix FFT handles fast.
std::size_t fft_size(std::size_t n) {
  std::size_t best = 1;
  while (best < n) best <<= 1;
  for (std::size_t p5 = 1; p5 < best; p5 *= 5)
    for (std::size_t p35 = p5; p35 < best; p35 *= 3) {
      std::size_t v = p35;
      while (v < n) v <<= 1;
      best = std::min(best, v);
    }
  return best;
}
}  // namespace

double pochhammer_phase_velocity_ratio(double nu, double a_over_lambda) {
  assert(nu > 0.0 && nu < 0.5 && a_over_lambda >= 0.0);
  if (a_over_lambda < 1e-3) return 1.0 - nu * nu * kPi * kPi * a_over_lambda * a_over_lambda;
  // Follow the first mode from low frequency: at high a/Lambda higher modes also have roots
  // below c_0, and the first one met stepping down from c_0 need not be the first mode.
  const Speeds s = relative_speeds(nu);
  const int steps = std::max(1, static_cast<int>(std::ceil(a_over_lambda / 5e-3)));
  double root = 1.0 + 1e-9;
  for (int i = 1; i <= steps; ++i)
    root = first_mode_root(2.0 * kPi * a_over_lambda * i / steps, s, root + 1e-9);
  return root;
}

double pochhammer_strain_ratio(double nu, double a_over_lambda) {
  assert(nu > 0.0 && nu < 0.5 && a_over_lambda >= 0.0);
  if (a_over_lambda < 1e-3) return 1.0;
  const double x = pochhammer_phase_velocity_ratio(nu, a_over_lambda);
  return strain_ratio_at(x, 2.0 * kPi * a_over_lambda, relative_speeds(nu));
}

DispersionTable::DispersionTable(double nu, double max_a_over_lambda, int points)
    : poisson_ratio_(nu) {
  assert(points >= 2);
  const Speeds s = relative_speeds(nu);
  double previous = 1.0 + 1e-9;
  frequency_.reserve(points);
  ratio_.reserve(points);
  for (int i = 0; i < points; ++i) {
    const double al = max_a_over_lambda * i / (points - 1);
    double r;
    if (al < 1e-3) {
      r = 1.0 - nu * nu * kPi * kPi * al * al;
    } else {
      r = first_mode_root(2.0 * kPi * al, s, std::min(previous + 1e-9, 1.0 + 1e-9));
    }
    previous = r;
    frequency_.push_back(al * r);  // f a / c_0 = (a / Lambda)(c / c_0)
    ratio_.push_back(r);
    if (al < 1e-3) {
      strain_ratio_.push_back(1.0);
    } else if (al <= kStrainRatioMaxRadiusOverWavelength) {
      strain_ratio_.push_back(strain_ratio_at(r, 2.0 * kPi * al, s));
    } else {
      strain_ratio_.push_back(strain_ratio_.back());  // held beyond the limit
    }
  }
}

double DispersionTable::lookup(const std::vector<double>& values, double fn) const {
  if (fn <= frequency_.front()) return values.front();
  if (fn >= frequency_.back()) return values.back();
  const auto it = std::upper_bound(frequency_.begin(), frequency_.end(), fn);
  const std::size_t j = static_cast<std::size_t>(it - frequency_.begin());
  const double w = (fn - frequency_[j - 1]) / (frequency_[j] - frequency_[j - 1]);
  return (1.0 - w) * values[j - 1] + w * values[j];
}

double DispersionTable::phase_velocity_ratio(double fn) const { return lookup(ratio_, fn); }

double DispersionTable::strain_ratio(double fn) const { return lookup(strain_ratio_, fn); }

std::vector<double> correct_dispersion(const std::vector<double>& pulse, double dt_s,
                                       double distance_m, const data::Bar& bar,
                                       const DispersionTable& table, DispersionCorrection what) {
  const std::size_t n = pulse.size();
  const bool amplitude = what == DispersionCorrection::phase_and_amplitude;
  if (n < 2 || (distance_m == 0.0 && !amplitude)) return pulse;
  // Ramp the end values to zero over an eighth of the length either side, then pad.
  const std::size_t hold = n / 8 + 1;
  const std::size_t m = fft_size(n + 2 * hold);
  std::vector<double> x(m, 0.0);
  for (std::size_t i = 0; i < m; ++i) {
    // Sample i of the extended signal: [hold copies of front][pulse][back held, then ramps]
    if (i < hold) {
      x[i] = pulse.front() * static_cast<double>(i) / static_cast<double>(hold);
    } else if (i < hold + n) {
      x[i] = pulse[i - hold];
    } else {
      const double rest = static_cast<double>(m - (hold + n));
      const double u = static_cast<double>(i - (hold + n)) / std::max(rest, 1.0);
      x[i] = pulse.back() * (1.0 - u);
    }
  }
  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, x);
  const double c0 = bar.wave_speed_m_s();
  const double a = 0.5 * bar.diameter_m;
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const double f = static_cast<double>(k) / (static_cast<double>(m) * dt_s);
    const double ratio = table.phase_velocity_ratio(f * a / c0);
    const double omega = 2.0 * kPi * f;
    const double phase = -omega * distance_m * (1.0 / (ratio * c0) - 1.0 / c0);
    const double gain = amplitude ? table.strain_ratio(f * a / c0) : 1.0;
    if (2 * k == m) {
      spec[k] *= gain * std::cos(phase);  // Nyquist bin stays real
    } else {
      spec[k] *= gain * std::complex<double>(std::cos(phase), std::sin(phase));
    }
  }
  std::vector<double> y;
  fft.inv(y, spec);
  return std::vector<double>(y.begin() + static_cast<std::ptrdiff_t>(hold),
                             y.begin() + static_cast<std::ptrdiff_t>(hold + n));
}

}  // namespace kolsky::bar
