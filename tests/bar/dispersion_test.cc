// Pochhammer-Chree first mode against its analytic limits, and the dispersion correction
// against an independent dispersive model (Love's rod theory, which shares only the low
// frequency limit with Pochhammer-Chree). The mean-to-surface strain factor against its low
// frequency expansion and against the mode shape integrated numerically across the section,
// with the surface condition the library does not use (sigma_rr = 0) and series Bessel
// functions of complex argument.
#include "kolsky/bar/dispersion.h"

#include <gtest/gtest.h>

#include <unsupported/Eigen/FFT>

#include <cmath>
#include <complex>
#include <iostream>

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
  std::cout << "[ figures  ] 20 mm bar, 4 m, 25 us rise: max error uncorrected "
            << err_far / 1e-3 * 100.0 << " % of amplitude, phase-corrected "
            << err_corrected / 1e-3 * 100.0 << " %\n";
  EXPECT_GT(err_far, 0.05 * 1e-3);
  EXPECT_LT(err_corrected * kMargin, err_far) << err_corrected << " vs " << err_far;
}

TEST(Dispersion, ZeroDistanceIsIdentity) {
  const data::Bar bar = testing::steel_bars().incident;
  const DispersionTable table(bar.poisson_ratio);
  const std::vector<double> p = {0.0, 1.0, 2.0, 1.0, 0.0};
  EXPECT_EQ(correct_dispersion(p, 1e-7, 0.0, bar, table), p);
}

// --- Amplitude: mean over surface axial strain --------------------------------------------

TEST(PochhammerStrainRatio, LowFrequencyExpansion) {
  // Rayleigh-Love lateral motion u_r = -nu r eps with sigma_rz = 0 gives an axial strain
  // 1 - nu k^2 r^2 / 2 across the section: mean / surface = 1 + nu pi^2 (a/Lambda)^2 + O(^4).
  // The relative error of the O(^2) term must vanish like (a/Lambda)^2.
  constexpr double kRelativeTolerancePerAl2 = 15.0;  // |rel. err.| <= 15 (a/Lambda)^2
  for (double nu : {0.25, 0.29, 0.33}) {
    for (double al : {0.01, 0.02, 0.04}) {
      const double leading = nu * kPi * kPi * al * al;
      const double m = pochhammer_strain_ratio(nu, al);
      EXPECT_GT(m, 1.0);
      EXPECT_LE(std::abs((m - 1.0) / leading - 1.0), kRelativeTolerancePerAl2 * al * al)
          << "nu " << nu << " a/Lambda " << al << " ratio " << m;
    }
  }
  EXPECT_DOUBLE_EQ(pochhammer_strain_ratio(0.29, 0.0), 1.0);
}

std::complex<double> bessel_series(int n, std::complex<double> z) {
  // J_n(z) = sum_m (-1)^m (z/2)^(2m+n) / (m! (m+n)!), converging fast for |z| < 5.
  std::complex<double> term = 1.0, sum = 0.0;
  for (int j = 1; j <= n; ++j) term *= z / 2.0 / static_cast<double>(j);
  for (int m = 0; m < 60; ++m) {
    sum += term;
    term *= -(z * z / 4.0) / (static_cast<double>(m + 1) * static_cast<double>(m + 1 + n));
  }
  return sum;
}

// Mean over surface u_z of the first mode at a / Lambda (radius 1), from the stress-free
// sigma_rr condition and Simpson quadrature over the section.
double quadrature_strain_ratio(double nu, double al) {
  const double x = pochhammer_phase_velocity_ratio(nu, al);  // root: tested separately above
  const double c1 = std::sqrt((1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)));
  const double c2 = 1.0 / std::sqrt(2.0 * (1.0 + nu));
  const double k = 2.0 * kPi * al;
  const std::complex<double> alpha =
      std::sqrt(std::complex<double>(k * k * (x * x / (c1 * c1) - 1.0)));
  const std::complex<double> beta =
      std::sqrt(std::complex<double>(k * k * (x * x / (c2 * c2) - 1.0)));
  const std::complex<double> i(0.0, 1.0);
  // sigma_rr(a) = 0: A [(k^2 - beta^2) J0(alpha) + 2 alpha J1(alpha)] = 2 i k B (beta J0(beta) -
  // J1(beta)).
  const std::complex<double> b =
      ((k * k - beta * beta) * bessel_series(0, alpha) + 2.0 * alpha * bessel_series(1, alpha)) /
      (2.0 * i * k * (beta * bessel_series(0, beta) - bessel_series(1, beta)));
  auto uz = [&](double r) {
    return i * k * bessel_series(0, alpha * r) + beta * b * bessel_series(0, beta * r);
  };
  constexpr int kIntervals = 400;  // even
  std::complex<double> integral = 0.0;
  for (int j = 0; j <= kIntervals; ++j) {
    const double r = static_cast<double>(j) / kIntervals;
    const double w = (j == 0 || j == kIntervals) ? 1.0 : (j % 2 ? 4.0 : 2.0);
    integral += w * uz(r) * r;
  }
  integral /= 3.0 * kIntervals;
  const std::complex<double> ratio = 2.0 * integral / uz(1.0);
  EXPECT_LT(std::abs(ratio.imag()), 1e-9 * std::abs(ratio.real())) << "mode shape not real";
  return ratio.real();
}

TEST(PochhammerStrainRatio, MatchesTheModeShapeIntegratedAcrossTheSection) {
  constexpr double kTolerance = 1e-6;  // relative
  for (double nu : {0.22, 0.29, 0.33}) {
    for (double al : {0.05, 0.1, 0.2, 0.25, 0.3}) {
      const double q = quadrature_strain_ratio(nu, al);
      EXPECT_NEAR(pochhammer_strain_ratio(nu, al), q, kTolerance * std::abs(q))
          << "nu " << nu << " a/Lambda " << al;
    }
  }
}

TEST(PochhammerStrainRatio, TableFollowsTheFunctionAndHoldsBeyondTheLimit) {
  constexpr double kTolerance = 1e-4;
  const DispersionTable table(0.29);
  for (double al : {0.07, 0.15, 0.24}) {
    const double c = pochhammer_phase_velocity_ratio(0.29, al);
    EXPECT_NEAR(table.strain_ratio(al * c), pochhammer_strain_ratio(0.29, al), kTolerance) << al;
  }
  const double cap = kStrainRatioMaxRadiusOverWavelength;
  const double held = pochhammer_strain_ratio(0.29, cap);
  // The table's nodes step by 2/400 = 0.005 in a/Lambda, so the last node used is at the cap.
  EXPECT_NEAR(table.strain_ratio(0.5), held, kTolerance);
  EXPECT_NEAR(table.strain_ratio(table.max_normalised_frequency() * 2.0), held, kTolerance);
}

TEST(Dispersion, AmplitudeCorrectionTurnsSurfaceStrainIntoMeanStrain) {
  // A mean-strain pulse in a 75 mm bar (the study's), its surface strain made by dividing each
  // frequency by the quadrature ratio of this test; corrected in place (distance 0).
  data::Bar bar = testing::steel_bars().incident;
  bar.diameter_m = 0.075;
  const double dt = 0.5e-6, c0 = bar.wave_speed_m_s(), a = 0.5 * bar.diameter_m;
  std::vector<double> mean(4096);
  for (std::size_t k = 0; k < mean.size(); ++k)
    mean[k] = testing::trapezoid(static_cast<double>(k) * dt - 500e-6, 1e-3, 30e-6, 200e-6);
  // Quadrature ratio on a grid of f a / c0 (a/Lambda up to the library's limit), interpolated.
  std::vector<double> grid_fn, grid_m;
  for (double al = 0.0; al <= kStrainRatioMaxRadiusOverWavelength + 1e-12; al += 0.005) {
    grid_fn.push_back(al * pochhammer_phase_velocity_ratio(bar.poisson_ratio, al));
    grid_m.push_back(al == 0.0 ? 1.0 : quadrature_strain_ratio(bar.poisson_ratio, al));
  }
  auto ratio_at = [&](double fn) {
    if (fn >= grid_fn.back()) return grid_m.back();
    std::size_t j = 1;
    while (grid_fn[j] < fn) ++j;
    const double w = (fn - grid_fn[j - 1]) / (grid_fn[j] - grid_fn[j - 1]);
    return (1.0 - w) * grid_m[j - 1] + w * grid_m[j];
  };
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, mean);
  const std::size_t n = mean.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double kk = k <= n / 2 ? static_cast<double>(k) : static_cast<double>(n - k);
    spec[k] /= ratio_at(kk / (static_cast<double>(n) * dt) * a / c0);
  }
  std::vector<double> surface;
  fft.inv(surface, spec);
  const DispersionTable table(bar.poisson_ratio);
  const std::vector<double> corrected =
      correct_dispersion(surface, dt, 0.0, bar, table, DispersionCorrection::phase_and_amplitude);
  EXPECT_EQ(correct_dispersion(surface, dt, 0.0, bar, table), surface);  // phase only: unchanged
  double err_surface = 0.0, err_corrected = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    err_surface = std::max(err_surface, std::abs(surface[k] - mean[k]));
    err_corrected = std::max(err_corrected, std::abs(corrected[k] - mean[k]));
  }
  // The surface record departs from the mean by a few % of the amplitude at the rise and
  // fall; the corrected one must be at least 20x closer (left: table interpolation and the
  // wrap-around ramps).
  constexpr double kMargin = 20.0;
  std::cout << "[ figures  ] 75 mm bar, 30 us rise: max |surface - mean| = "
            << err_surface / 1e-3 * 100.0 << " % of amplitude; after the amplitude correction "
            << err_corrected / 1e-3 * 100.0 << " %\n";
  EXPECT_GT(err_surface, 0.01 * 1e-3);
  EXPECT_LT(err_corrected * kMargin, err_surface) << err_corrected << " vs " << err_surface;
}
}  // namespace
}  // namespace kolsky::bar
