#pragma once
// Breaking of CDEM semi-springs (PAPER.md Eqs. 3-6, docs/fracture.md).
//
// A semi-spring carries the tributary interface area A = t L / 2 (half its edge times the
// thickness). Its normal stress is sigma_n = K_n d_n / A (tension positive, d_n the opening
// along the normal out of block a) and its shear stress tau = K_s d_s / A (d_s the slip).
//   - tension: the spring breaks when sigma_n > f_t (maximum tensile stress criterion);
//   - shear: otherwise when |tau| > tau_s(P), the shear strength of Eq. (4) or Eq. (5) at
//     the spring's pressure P, clamped at zero from below.
// P is the mean of the pressures of the two blocks the spring joins. A block is
// constant-strain, so the pressure of each of its nodes is the block's:
//   P = -(sigma_xx + sigma_yy + sigma_zz) / 3, sigma_zz = 0 (plane stress) or
//   nu (sigma_xx + sigma_yy) (plane strain),
// which is Eq. (6), P = K mu, with mu = rho / rho0 - 1 = -eps_vol to first order in strain.
//
// Optional linear softening (a bilinear cohesive law per mode): with fracture energy G and
// strength f, the traction rises elastically to f at separation delta_0 = f / k (k = K / A the
// stiffness per area) and then falls linearly to zero at delta_f = 2 G / f; the area under the
// whole law is G. When delta_f <= delta_0 (or no G is given) breaking is brittle.
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "kolsky/data/material.h"
#include "kolsky/data/scenario.h"
#include "kolsky/data/settings.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver {

enum class SpringState : std::uint8_t { intact = 0, softening = 1, broken = 2 };
enum class FractureMode : std::uint8_t { none = 0, tension = 1, shear = 2 };

// Pressure of a constant-strain block (compression positive), see above. Inline: the
// shared-nodes breaking check evaluates it twice per intact edge every step.
inline double block_pressure_Pa(double sxx_Pa, double syy_Pa, data::PlaneModel plane,
                                double poisson_ratio) {
  const double in_plane = sxx_Pa + syy_Pa;
  const double szz = plane == data::PlaneModel::plane_strain ? poisson_ratio * in_plane : 0.0;
  return -(in_plane + szz) / 3.0;
}

// Shear strength tau_s(P) >= 0 of Eq. (4) / Eq. (5) for the material's strength model.
double spring_shear_strength_Pa(const data::Material& material, double pressure_Pa);

// The breaking criterion: tension first, then shear; none when the spring holds.
FractureMode breaking_mode(const data::Material& material, double normal_stress_Pa,
                           double shear_stress_Pa, double pressure_Pa);

// Bilinear cohesive law of one mode (see above), per unit interface area.
struct SofteningLaw {
  double strength_Pa = 0.0;
  double stiffness_Pa_m = 0.0;  // k = K / A
  double fracture_energy_J_m2 = 0.0;

  double onset_separation_m() const { return strength_Pa / stiffness_Pa_m; }
  // delta_f = 2 G / f, never below the onset separation (brittle then).
  double full_separation_m() const;
  bool brittle() const { return full_separation_m() <= onset_separation_m(); }
  // Damage d in [0, 1] for the largest separation reached: traction = (1 - d) k delta.
  double damage(double max_separation_m) const;
  // Traction (Pa) at separation delta for the largest separation reached so far.
  double traction_Pa(double separation_m, double max_separation_m) const;
  // Energy dissipated per area (J/m^2) when the largest separation reached is delta_max and
  // the spring is unloaded elastically (secant) to zero; G at full separation.
  double dissipated_J_m2(double max_separation_m) const;
};

// Interface stresses of every semi-spring (2 num_edges entries, index 2 e + k with k = 0 near
// node edge_local_a[e] of block a), whether or not it is intact.
struct SpringStresses {
  std::vector<double> normal_Pa;          // tension positive
  std::vector<double> shear_Pa;           // along the edge tangent (-n_y, n_x)
  std::vector<double> pressure_Pa;        // mean block pressure of the two blocks
  std::vector<double> block_pressure_Pa;  // work space, per block
  std::vector<double> block_stress_Pa;    // work space, 3 per block (block_stress traction)
  std::vector<FractureMode> mode;         // work space, per spring
};
void spring_stresses(const Model& model, const double* ux, const double* uy, SpringStresses* out,
                     int num_threads = 1);

// Reference position of semi-spring `spring` (m).
void spring_position(const Model& model, int spring, double* x_m, double* y_m);

struct CrackEvent {
  int spring = 0;
  double time_s = 0.0;
  double x_m = 0.0, y_m = 0.0;  // reference position of the semi-spring
  FractureMode mode = FractureMode::none;
  double normal_stress_Pa = 0.0, shear_stress_Pa = 0.0, pressure_Pa = 0.0;  // at the break
  // Dissipated at the crack's onset: the elastic energy the spring held (brittle; less what a
  // contact pair keeps, docs/fracture.md), or the first damage increment (softening).
  double energy_J = 0.0;
};

// Fracture state of every semi-spring. A spring cracks (CrackEvent, intact = 0) when it first
// meets the criterion; brittle, its weight drops to 0 at once; with the material's fracture
// energies it softens: weight = 1 - d, d = max(d_I(max opening), d_II(max |slip|)) of the two
// bilinear laws (SofteningLaw; a mode without G is brittle: d = 1 past its onset), the shear
// strength taken at the pressure of the onset. The energy a damage increment releases is
// dissipated: (w_old - w_new) (K_n <d'_n>_+ <d_n>_+ + K_s d'_s d_s) / 2 with d' the separation
// at the previous step (the trapezoid form of the loop's energy account; at the onset from the
// velocities, update_fracture()); over a full monotonic opening it sums to G A as the steps
// across the law shrink.
struct FractureState {
  std::vector<std::uint8_t> intact;  // 1 until the spring cracks, then 0
  std::vector<float> weight;         // 1 - damage: the factor the force kernel applies
  std::vector<FractureMode> mode;    // none while intact
  std::vector<int> softening;        // cracked springs with 0 < weight (in order of onset)
  std::vector<double> max_opening_m, max_slip_m, onset_shear_strength_Pa;  // per spring
  // Separations of a softening spring at its last update (the springs mode's trapezoid
  // dissipation, update_fracture()).
  std::vector<double> last_opening_m, last_slip_m;
  // When the weight reached 0 (fully open: no cohesion left; s), +infinity while it is above.
  std::vector<double> open_time_s;
  double dissipated_J = 0.0;  // by breaking and softening, since t = 0

  explicit FractureState(const Model& model)
      : intact(model.num_springs(), 1),
        weight(model.num_springs(), 1.0f),
        mode(model.num_springs(), FractureMode::none),
        max_opening_m(model.num_springs(), 0.0),
        max_slip_m(model.num_springs(), 0.0),
        onset_shear_strength_Pa(model.num_springs(), 0.0),
        last_opening_m(model.num_springs(), 0.0),
        last_slip_m(model.num_springs(), 0.0),
        open_time_s(model.num_springs(), std::numeric_limits<double>::infinity()) {}
  int num_broken() const;
};

// Advances the damage of the springs already softening at displacement u, time t; then checks
// every intact spring against the criterion, cracks those that fail (brittle, or softening when
// the material gives fracture energies) and appends one CrackEvent each to `events`. A spring
// whose weight reaches 0 gets open_time_s = t. `v` holds v_{n-1/2} (u_n - u_{n-1} = dt v: the
// separation d' of a spring softening from this step's onset is d - dt (relative velocity);
// vx = vy = nullptr: at rest, d' = d).
// `traction`: the semi-spring's own force over its area, or the traction of its two blocks'
// mean stress (data::BreakingTraction); a CrackEvent records the one compared.
// Returns the number cracked in this call. `scratch` is work space reused between calls (its
// per-spring stress arrays are not filled).
int update_fracture(const Model& model, const data::Material& material, double time_s,
                    const double* ux, const double* uy, const double* vx, const double* vy,
                    double dt, FractureState* state, SpringStresses* scratch,
                    std::vector<CrackEvent>* events, int num_threads = 1,
                    data::BreakingTraction traction = data::BreakingTraction::spring_force);

}  // namespace kolsky::solver
