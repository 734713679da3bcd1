#include "kolsky/solver/contact.h"

#include <cmath>

namespace kolsky::solver {

ContactForce contact_force(const ContactLaw& law, double normal_gap_m, double slip_increment_m,
                           ContactPairState* state) {
  ContactForce f;
  if (normal_gap_m >= 0.0) {
    state->stick_slip_m = 0.0;
    return f;
  }
  f.normal_N = -law.normal_stiffness_N_m * normal_gap_m;
  const double trial_slip = state->stick_slip_m + slip_increment_m;
  const double trial = -law.shear_stiffness_N_m * trial_slip;
  const double limit = law.friction_coefficient * f.normal_N;
  if (std::abs(trial) <= limit) {
    f.tangential_N = trial;
    state->stick_slip_m = trial_slip;
    return f;
  }
  f.sliding = true;
  f.tangential_N = trial > 0.0 ? limit : -limit;
  const double new_stick = -f.tangential_N / law.shear_stiffness_N_m;
  // Plastic slip of this increment times the friction force.
  f.dissipated_J = limit * std::abs(trial_slip - new_stick);
  state->stick_slip_m = new_stick;
  return f;
}

}  // namespace kolsky::solver
