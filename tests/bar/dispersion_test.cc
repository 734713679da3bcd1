// Pochhammer-Chree first mode against its analytic limits, and the dispersion correction
// against an independent dispersive model (Love's rod theory, which shares only the low
// frequency limit with Pochhammer-Chree).
#include "kolsky/bar/dispersion.h"

#include <gtest/gtest.h>

#include <unsupported/Eigen/FFT>

#include <cmath>
#include <complex>

#include "synthetic_shot.h"

namespace kolsky::bar {
namespace {
using testing::kPi;

// Rayleigh surface wave speed over the shear speed, from the Rayleigh equation by bisection.
double rayleigh_over_shear(double nu) {
  const double xi2 = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
  auto f = [&](double e) {
    const double e2 = e * e;
    return e2 * e2 * e2 - 8.0 * e2 * e2 + (24.0 - 16.0 * xi2) * e2 - 16.0 * (1.0 - xi2);
  };
  double lo = 0.5, hi = 0.9999;
  for (int i = 0; i < 100; ++i) {
    const double m = 0.5 * (lo + hi);
    if ((f(m) < 0.0) == (f(lo) < 0.0))
      lo = m;
    else
      hi = m;
  }
  return 0.5 * (lo + hi);
}

TEST(Pochhammer, LowFrequencyRayleighLimit) {
  // c/c0 = 1 - nu^2 pi^2 (a/Lambda)^2 + O((a/Lambda)^4) (Rayleigh's lateral-inertia correction).
  constexpr double kTolerance = 5e-5;
  for (double nu : {0.25, 0.29, 0.33}) {
    for (double al : {0.01, 0.03, 0.05}) {
      EXPECT_NEAR(pochhammer_phase_velocity_ratio(nu, al), 1.0 - nu * nu * kPi * kPi * al * al,
                  kTolerance)
          << "nu " << nu << " a/Lambda " << al;
    }
  }
}

TEST(Pochhammer, AgreesWithLoveTheoryAtLowFrequency) {
  // Love: c/c0 = 1 / sqrt(1 + nu^2 k^2 a^2 / 2), accurate to O((ka)^4) like Rayleigh's.
  constexpr double kTolerance = 1e-3;
  const double nu = 0.3, al = 0.1, ka = 2.0 * kPi * al;
  EXPECT_NEAR(pochhammer_phase_velocity_ratio(nu, al),
              1.0 / std::sqrt(1.0 + nu * nu * ka * ka / 2.0), kTolerance);
}

TEST(Pochhammer, HighFrequencyTendsToRayleighSpeed) {
  // The first mode approaches the Rayleigh speed c_R at large a/Lambda (from slightly below,
  // with an O(Lambda/a) deviation): within 1 % at a/Lambda = 2.5 and closer at 4.
  constexpr double kTolerance = 1e-2;
  for (double nu : {0.25, 0.33}) {
    const double c2_over_c0 = 1.0 / std::sqrt(2.0 * (1.0 + nu));
    const double cr = rayleigh_over_shear(nu) * c2_over_c0;
    const double at_2_5 = pochhammer_phase_velocity_ratio(nu, 2.5);
    const double at_4 = pochhammer_phase_velocity_ratio(nu, 4.0);
    EXPECT_NEAR(at_2_5, cr, kTolerance * cr) << nu;
    EXPECT_LT(std::abs(at_4 - cr), std::abs(at_2_5 - cr)) << nu;
  }
}

TEST(Pochhammer, TableMonotonicAndConsistent) {
  const DispersionTable table(0.29);
  double previous = 1.0;
  for (double fn = 0.0; fn < 0.4; fn += 0.01) {
    const double r = table.phase_velocity_ratio(fn);
    EXPECT_LE(r, previous + 1e-12);
    previous = r;
  }
  // Table lookup at f a / c0 = (a/Lambda)(c/c0) reproduces the direct root.
  constexpr double kTolerance = 1e-4;
  const double al = 0.37, direct = pochhammer_phase_velocity_ratio(0.29, al);
  EXPECT_NEAR(table.phase_velocity_ratio(al * direct), direct, kTolerance);
}

// Love-rod propagation of `pulse` over distance d, dispersive part only (no delay d / c0).
std::vector<double> love_propagate(const std::vector<double>& pulse, double dt, double d,
                                   const data::Bar& bar) {
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, pulse);
  const std::size_t n = pulse.size();
  const double c0 = bar.wave_speed_m_s(), nu = bar.poisson_ratio;
  const double rg2 = bar.diameter_m * bar.diameter_m / 8.0;  // (a^2 / 2)
  const double cutoff = c0 / (nu * std::sqrt(rg2));
  for (std::size_t k = 0; k < n; ++k) {
    const double kk = k <= n / 2 ? static_cast<double>(k) : static_cast<double>(k) - n;
    const double omega = 2.0 * kPi * kk / (n * dt);
    const double w = std::abs(omega);
    if (w >= 0.9 * cutoff) {
      spec[k] = 0.0;
      continue;
    }
    const double wavenumber = w / std::sqrt(c0 * c0 - nu * nu * rg2 * w * w);
    const double phase = -(wavenumber - w / c0) * d * (omega >= 0 ? 1.0 : -1.0);
    spec[k] *= std::complex<double>(std::cos(phase), std::sin(phase));
  }
  std::vector<double> out;
  fft.inv(out, spec);
  return out;
}

TEST(Dispersion, CorrectionUndoesPropagationThroughDispersiveBar) {
  data::Bar bar = testing::steel_bars().incident;
  const double dt = 0.1e-6, distance = 4.0;
  std::vector<double> pulse(8192);
  for (std::size_t k = 0; k < pulse.size(); ++k)
    pulse[k] = testing::trapezoid(static_cast<double>(k) * dt - 200e-6, 1e-3, 25e-6, 100e-6);
  const std::vector<double> far = love_propagate(pulse, dt, distance, bar);
  const DispersionTable table(bar.poisson_ratio);
  const std::vector<double> corrected = correct_dispersion(far, dt, -distance, bar, table);
  double err_far = 0.0, err_corrected = 0.0;
  for (std::size_t k = 0; k < pulse.size(); ++k) {
    err_far = std::max(err_far, std::abs(far[k] - pulse[k]));
    err_corrected = std::max(err_corrected, std::abs(corrected[k] - pulse[k]));
  }
  // The propagated pulse rings (dispersion oscillations, several % of the amplitude); the
  // corrected one must be at least 4x closer to the original in the max norm. The margin is
  // bounded by Love's theory itself, which departs from Pochhammer-Chree above a/Lambda ~ 0.15
  // (c/c0 0.982 against 0.978), where this pulse still has some content.
  constexpr double kMargin = 4.0;
  EXPECT_GT(err_far, 0.05 * 1e-3);
  EXPECT_LT(err_corrected * kMargin, err_far) << err_corrected << " vs " << err_far;
}

TEST(Dispersion, ZeroDistanceIsIdentity) {
  const data::Bar bar = testing::steel_bars().incident;
  const DispersionTable table(bar.poisson_ratio);
  const std::vector<double> p = {0.0, 1.0, 2.0, 1.0, 0.0};
  EXPECT_EQ(correct_dispersion(p, 1e-7, 0.0, bar, table), p);
}

}  // namespace
}  // namespace kolsky::bar
