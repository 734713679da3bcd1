#pragma once
// Specimen material and its strength model (PAPER.md Eqs. 3-6). SI units.
#include <optional>
#include <string>
#include <variant>

namespace kolsky::data {

// Eq. (4): tau = tau0 + alpha * P.
struct LinearPressureStrength {
  double tau0_Pa = 0.0;
  double alpha = 0.0;
};

// Eq. (5), extended Mohr-Coulomb (Shafiq and Subhash): tau* = a + b exp(-k P*), with
// tau* = tau / tau_HEL, P* = P / P_HEL. HEL is the longitudinal stress at the Hugoniot elastic
// limit; P_HEL = HEL (1 + nu) / (3 (1 - nu)), tau_HEL = sigma_HEL / 2 with
// sigma_HEL = HEL (1 - 2 nu) / (1 - nu) (DESIGN.md physics notes).
struct ExtendedMohrCoulombStrength {
  double a = 1.15;
  double b = -1.06;
  double k = 1.78;
  double hel_Pa = 0.0;
};

using StrengthModel = std::variant<LinearPressureStrength, ExtendedMohrCoulombStrength>;

struct Material {
  std::string name;
  double density_kg_m3 = 0.0;
  double youngs_modulus_Pa = 0.0;
  double poisson_ratio = 0.0;
  double tensile_strength_Pa = 0.0;
  StrengthModel strength = LinearPressureStrength{};
  // Fracture energies for linear softening; brittle breaking when absent.
  std::optional<double> fracture_energy_I_J_m2;
  std::optional<double> fracture_energy_II_J_m2;
  double friction_coefficient = 0.0;

  double bulk_modulus_Pa() const;   // K = E / (3 (1 - 2 nu)), used by the EOS of Eq. (6)
  double shear_modulus_Pa() const;  // G = E / (2 (1 + nu))
};

double hel_pressure_Pa(double hel_Pa, double poisson_ratio);      // P_HEL
double hel_shear_stress_Pa(double hel_Pa, double poisson_ratio);  // tau_HEL = sigma_HEL / 2

// Shear strength at pressure P (compression positive) by Eq. (4) or Eq. (5).
double shear_strength_Pa(const Material& material, double pressure_Pa);

// Eq. (6): P = K mu with mu = rho / rho0 - 1.
double eos_pressure_Pa(const Material& material, double density_ratio_minus_one);

}  // namespace kolsky::data
