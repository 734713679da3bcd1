#pragma once
// The one breaking check of both interface modes (PAPER.md Eqs. 3-6, fracture.h): an interface
// with normal stress sigma_n (tension positive), shear stress tau along its tangent and
// pressure P (the mean of its two blocks', Eq. 6) breaks by breaking_mode(): in tension when
// sigma_n > f_t, else in shear when |tau| > tau_s(P) (Eq. 4 or 5, clamped at 0). The springs
// mode judges each semi-spring by its own force over its area or by its blocks' mean stress
// (update_fracture, data::BreakingTraction); the shared-nodes mode judges each edge by its
// blocks' mean stress (break_shared_edges, with a screen that needs tau_s monotonic in P:
// ShearStrengthBound checks it and runs the exact check everywhere when it is not).
#include "kolsky/solver/fracture.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

// Semi-spring `spring` cracks at time_s in `mode` (not none) under the stresses judged: its flag
// drops to 0, its mode is recorded, and the event (reference position, stresses; energy_J 0,
// for the caller to set) is returned.
CrackEvent crack_onset(const Model& model, int spring, double time_s, FractureMode mode,
                       double normal_stress_Pa, double shear_stress_Pa, double pressure_Pa,
                       FractureState* state);

}  // namespace kolsky::solver::detail
