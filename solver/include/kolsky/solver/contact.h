#pragma once
// Contact of a broken semi-spring pair (PAPER.md: after a spring breaks, the same semi-spring
// points act as contact; docs/fracture.md "Contact"). Penalty in compression only, Coulomb
// friction with an elastic stick spring (return mapping):
//   normal:  F_n = -K_n g_n when the normal gap g_n < 0 (overlap), else 0 (and no friction);
//   shear:   trial F_t = -K_t (s_e + ds); if |F_t| > mu |F_n| then F_t = -sign(trial) mu |F_n|
//            (sliding) and s_e = -F_t / K_t; the frictional work mu |F_n| |slip| is dissipated.
// Signs: forces on the partner side (block b), gap and slip of b relative to a along the normal
// out of a and the tangent; block a receives the opposite forces.
//
// Energy account of the explicit loop (docs/fracture.md "Friction work in the energy account").
// Central differences with the product-form kinetic energy 1/2 m v_{n-1/2} . v_{n+1/2} see a
// force F_n over (u_{n+1} - u_{n-1}) / 2, that is the trapezoid (F_{n-1} + F_n) / 2 over the
// step u_n - u_{n-1}. What friction takes out of that balance over the increment ds of a call
// is therefore
//   D_step = -(F_t,last + F_t) ds / 2 - (K_t s_e^2 / 2 - S_last),
// the trapezoid work of the tangential force of the last call and of this one, less the change
// of the stick spring's energy S = K_t s_e^2 / 2 (both taken from the state). It differs from
// the return map's plastic work mu |F_n| |plastic slip| (dissipated_J) when the normal force
// changes while the pair slides, and by the whole last half step when a sliding pair opens:
// the end-of-step count missed 26 % of the friction work of the fragmenting Specimen III scene
// (-3.9 % of the bars' work at 2 mm). A call with an open gap closes the account of a pair
// that touched at the last call (F_t = 0, S = 0).
namespace kolsky::solver {

struct ContactLaw {
  double normal_stiffness_N_m = 0.0;
  double shear_stiffness_N_m = 0.0;
  double friction_coefficient = 0.0;
};

struct ContactPairState {
  double stick_slip_m = 0.0;  // elastic part s_e of the tangential displacement
  // Of the last call, for D_step (above): its tangential force and stick energy, 0 when open.
  double tangential_N = 0.0;
  double stick_energy_J = 0.0;
};

struct ContactForce {
  double normal_N = 0.0;           // on b along the normal (positive pushes b away from a)
  double tangential_N = 0.0;       // on b along the tangent
  double dissipated_J = 0.0;       // return map: mu |F_n| times the plastic slip of this increment
  double step_dissipated_J = 0.0;  // D_step (above): what the explicit loop dissipates
  bool sliding = false;
};

// Updates `state` for the normal gap and the tangential displacement increment ds of this
// step and returns the contact force. Call it at every step while the pair may touch, also
// when the gap is open (ds still the increment of the step), so that D_step closes the account.
ContactForce contact_force(const ContactLaw& law, double normal_gap_m, double slip_increment_m,
                           ContactPairState* state);

}  // namespace kolsky::solver
