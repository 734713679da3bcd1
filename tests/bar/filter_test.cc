// Zero-phase Butterworth low-pass: gain |H|^2 of a second-order Butterworth run twice.
#include "kolsky/bar/filter.h"

#include <gtest/gtest.h>

#include <cmath>

namespace kolsky::bar {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Amplitude of a filtered sine, measured in the middle of the record (away from the ends).
double gain_at(double f_Hz, double cutoff_Hz, double dt) {
  std::vector<double> x(20000);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = std::sin(2 * kPi * f_Hz * k * dt);
  const auto y = lowpass_zero_phase(x, dt, cutoff_Hz);
  double num = 0, den = 0;
  for (std::size_t k = 5000; k < 15000; ++k) {
    num += y[k] * x[k];
    den += x[k] * x[k];
  }
  return num / den;  // in-phase gain: zero phase means the whole response is in phase
}

TEST(Filter, ButterworthGainAndZeroPhase) {
  const double dt = 1e-7, fc = 200e3;
  // |H(f)|^2 = 1 / (1 + (f'/fc')^4) with prewarped frequencies.
  auto expected = [&](double f) {
    const double r = std::tan(kPi * f * dt) / std::tan(kPi * fc * dt);
    return 1.0 / (1.0 + r * r * r * r);
  };
  constexpr double kTolerance = 2e-3;
  for (double f : {10e3, 100e3, 200e3, 400e3})
    EXPECT_NEAR(gain_at(f, fc, dt), expected(f), kTolerance) << f;
  EXPECT_NEAR(gain_at(fc, fc, dt), 0.5, kTolerance);
}

TEST(Filter, ConstantPassesUnchanged) {
  const std::vector<double> x(500, 3.25);
  for (double v : lowpass_zero_phase(x, 1e-6, 1e4)) EXPECT_NEAR(v, 3.25, 1e-9);
}

}  // namespace
}  // namespace kolsky::bar
