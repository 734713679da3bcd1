#pragma once
// Dispersion of the first longitudinal (Pochhammer-Chree) mode of a solid elastic cylinder and
// the Follansbee-Frantz correction of a measured pulse for its travel distance.
//
// Frequency equation (a bar radius, k wavenumber, omega = c k, c_1 dilatational and c_2 shear
// speed, alpha^2 = k^2 (c^2/c_1^2 - 1), beta^2 = k^2 (c^2/c_2^2 - 1)):
//   (2 alpha / a)(beta^2 + k^2) J1(alpha a) J1(beta a) - (beta^2 - k^2)^2 J0(alpha a) J1(beta a)
//     - 4 k^2 alpha beta J1(alpha a) J0(beta a) = 0,
// solved here in the real form obtained with J1(x)/x and J0(x) as entire functions of x^2
// (modified Bessel functions where alpha^2 or beta^2 < 0). c -> c_0 = sqrt(E/rho) as
// a/Lambda -> 0 and c -> the Rayleigh speed as a/Lambda -> infinity.
#include <vector>

#include "kolsky/data/bars.h"

namespace kolsky::bar {

// Phase velocity ratio c / c_0 of the first mode at a / Lambda (radius over wavelength) for
// Poisson ratio nu in (0, 0.5).
double pochhammer_phase_velocity_ratio(double poisson_ratio, double radius_over_wavelength);

// c/c_0 tabulated against the normalised frequency f a / c_0 (monotonic for the first mode),
// built once per Poisson ratio; beyond the table the last value is held.
class DispersionTable {
 public:
  explicit DispersionTable(double poisson_ratio, double max_radius_over_wavelength = 2.0,
                           int points = 401);
  // c / c_0 at normalised frequency f a / c_0.
  double phase_velocity_ratio(double normalised_frequency) const;
  double poisson_ratio() const { return poisson_ratio_; }

 private:
  double poisson_ratio_;
  std::vector<double> frequency_;  // f a / c_0
  std::vector<double> ratio_;      // c / c_0
};

// Moves a pulse sampled at dt_s by `distance_m` along its direction of travel in `bar`
// (negative: back toward where it came from), applying only the dispersive part of the phase,
// exp(-i omega d (1/c(omega) - 1/c_0)): the pure delay d / c_0 is left to the caller's time
// shift. FFT on a zero-padded 2^a 3^b 5^c length; the record is extended by ramping its end
// values to zero over an eighth of its length either side to limit wrap-around.
std::vector<double> correct_dispersion(const std::vector<double>& pulse, double dt_s,
                                       double distance_m, const data::Bar& bar,
                                       const DispersionTable& table);

}  // namespace kolsky::bar
