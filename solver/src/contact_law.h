#pragma once
// The contact law of contact.h (penalty in compression, Coulomb friction by return mapping,
// the explicit loop's D_step), inline for the per-step passes that call it for thousands of
// pairs (crack_interfaces.cc); contact_force() is this function.
#include <cmath>

#include "kolsky/solver/contact.h"

namespace kolsky::solver::detail {

inline ContactForce contact_force_inline(const ContactLaw& law, double normal_gap_m,
                                         double slip_increment_m, ContactPairState* state) {
  ContactForce f;
  const double last_force = state->tangential_N, last_energy = state->stick_energy_J;
  if (normal_gap_m >= 0.0) {
    // Open: the last call's tangential force still acted over half of this increment, and the
    // stick spring lets go of its energy (contact.h, D_step with F_t = 0, S = 0).
    f.step_dissipated_J = -0.5 * last_force * slip_increment_m + last_energy;
    *state = ContactPairState{};
    return f;
  }
  f.normal_N = -law.normal_stiffness_N_m * normal_gap_m;
  const double trial_slip = state->stick_slip_m + slip_increment_m;
  const double trial = -law.shear_stiffness_N_m * trial_slip;
  const double limit = law.friction_coefficient * f.normal_N;
  if (std::abs(trial) <= limit) {
    f.tangential_N = trial;
    state->stick_slip_m = trial_slip;
  } else {
    f.sliding = true;
    f.tangential_N = trial > 0.0 ? limit : -limit;
    const double new_stick = -f.tangential_N / law.shear_stiffness_N_m;
    // Plastic slip of this increment times the friction force.
    f.dissipated_J = limit * std::abs(trial_slip - new_stick);
    state->stick_slip_m = new_stick;
  }
  const double energy = 0.5 * law.shear_stiffness_N_m * state->stick_slip_m * state->stick_slip_m;
  f.step_dissipated_J =
      -0.5 * (last_force + f.tangential_N) * slip_increment_m - (energy - last_energy);
  state->tangential_N = f.tangential_N;
  state->stick_energy_J = energy;
  return f;
}

}  // namespace kolsky::solver::detail
