#pragma once
// Contact of a broken semi-spring pair (PAPER.md: after a spring breaks, the same semi-spring
// points act as contact; docs/fracture.md "Contact"). Penalty in compression only, Coulomb
// friction with an elastic stick spring (return mapping):
//   normal:  F_n = -K_n g_n when the normal gap g_n < 0 (overlap), else 0 (and no friction);
//   shear:   trial F_t = -K_t (s_e + ds); if |F_t| > mu |F_n| then F_t = -sign(trial) mu |F_n|
//            (sliding) and s_e = -F_t / K_t; the frictional work mu |F_n| |slip| is dissipated.
// Signs: forces on the partner side (block b), gap and slip of b relative to a along the normal
// out of a and the tangent; block a receives the opposite forces.
namespace kolsky::solver {

struct ContactLaw {
  double normal_stiffness_N_m = 0.0;
  double shear_stiffness_N_m = 0.0;
  double friction_coefficient = 0.0;
};

struct ContactPairState {
  double stick_slip_m = 0.0;  // elastic part s_e of the tangential displacement
};

struct ContactForce {
  double normal_N = 0.0;      // on b along the normal (positive pushes b away from a)
  double tangential_N = 0.0;  // on b along the tangent
  double dissipated_J = 0.0;  // frictional work in this increment
  bool sliding = false;
};

// Updates `state` for the normal gap and the tangential displacement increment ds of this
// step and returns the contact force.
ContactForce contact_force(const ContactLaw& law, double normal_gap_m, double slip_increment_m,
                           ContactPairState* state);

}  // namespace kolsky::solver
