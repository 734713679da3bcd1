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

// Amplitude factor of the first mode (Tyas and Watson 2001, their M1; Davies 1948): the ratio
// of the axial strain averaged over the cross-section to the axial strain at the surface, where
// a gauge reads it, at a / Lambda, from the Pochhammer-Chree mode shape. With potentials
// phi = A J0(alpha r), psi = B J1(beta r), the axial displacement (and strain) across the bar is
// u_z(r) ~ i k A J0(alpha r) + beta B J0(beta r), B fixed by the traction-free surface
// (sigma_rz(a) = 0): B = 2 i k alpha J1(alpha a) A / ((k^2 - beta^2) J1(beta a)). Then
//   mean / surface = 2 J1(alpha a) / (alpha a) (k^2 - beta^2 + 2 alpha^2)
//                    / ((k^2 - beta^2) J0(alpha a) + 2 alpha beta J1(alpha a) J0(beta a) / J1(beta
//                    a)),
// evaluated in the same real form as the frequency equation. 1 at low frequency, growing with
// frequency: to leading order 1 + nu pi^2 (a/Lambda)^2 (the axial strain falls off toward the
// surface as 1 - nu k^2 r^2 / 2). The surface strain of the first mode passes through zero
// near a/Lambda = 0.37 (nu = 0.29), where the ratio diverges and then changes sign; the
// correction therefore uses it only up to kStrainRatioMaxRadiusOverWavelength and holds the
// value there beyond.
double pochhammer_strain_ratio(double poisson_ratio, double radius_over_wavelength);

// Highest a / Lambda at which DispersionTable uses the strain ratio (1.45 there for nu = 0.29;
// 1.20 at a / Lambda = 0.2). Pulses carrying much content above it are not amplitude-corrected
// reliably whatever the factor: a gauge there reads little of the mean strain.
inline constexpr double kStrainRatioMaxRadiusOverWavelength = 0.25;

// c/c_0 (and the mean-to-surface strain ratio) tabulated against the normalised frequency
// f a / c_0 (monotonic for the first mode), built once per Poisson ratio; beyond the table the
// last value is held.
class DispersionTable {
 public:
  explicit DispersionTable(double poisson_ratio, double max_radius_over_wavelength = 2.0,
                           int points = 401);
  // c / c_0 at normalised frequency f a / c_0.
  double phase_velocity_ratio(double normalised_frequency) const;
  // Mean over surface axial strain at normalised frequency f a / c_0 (pochhammer_strain_ratio).
  double strain_ratio(double normalised_frequency) const;
  double poisson_ratio() const { return poisson_ratio_; }
  // Largest f a / c_0 of the table.
  double max_normalised_frequency() const { return frequency_.back(); }

 private:
  double lookup(const std::vector<double>& values, double normalised_frequency) const;
  double poisson_ratio_;
  std::vector<double> frequency_;     // f a / c_0
  std::vector<double> ratio_;         // c / c_0
  std::vector<double> strain_ratio_;  // mean / surface axial strain
};

// What correct_dispersion changes.
enum class DispersionCorrection {
  phase,                // the dispersive phase only (Follansbee and Frantz 1983)
  phase_and_amplitude,  // and the mean-to-surface strain factor (Tyas and Watson 2001, M1)
};

// Moves a pulse sampled at dt_s by `distance_m` along its direction of travel in `bar`
// (negative: back toward where it came from), applying only the dispersive part of the phase,
// exp(-i omega d (1/c(omega) - 1/c_0)): the pure delay d / c_0 is left to the caller's time
// shift. FFT on a zero-padded 2^a 3^b 5^c length; the record is extended by ramping its end
// values to zero over an eighth of its length either side to limit wrap-around.
//
// With DispersionCorrection::phase_and_amplitude each frequency is also multiplied by the
// mean-to-surface strain ratio at that frequency: the pulse, read at the bar's surface, becomes
// the cross-section's mean strain (which the face force E A eps assumes). Frequencies beyond
// the table hold its last factor; the factor is applied even for distance 0.
std::vector<double> correct_dispersion(const std::vector<double>& pulse, double dt_s,
                                       double distance_m, const data::Bar& bar,
                                       const DispersionTable& table,
                                       DispersionCorrection what = DispersionCorrection::phase);

}  // namespace kolsky::bar
