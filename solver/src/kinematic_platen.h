#pragma once
// Kinematic (constraint) platen contact of the shared-nodes mode (simulate.h
// SharedNodesOptions::platen, docs/solver.md "Kinematic platens"). A platen is a rigid,
// frictionless face normal to x. After the unconstrained central-difference update, every
// group of the platen's contact copies whose predicted position x*_j lies behind the face's new
// position x' is put on it: its velocity gets dv_j = (x' - x*_j) / dt, which is the update of a
// contact force F_j = m_j dv_j / c_force (c_force = dt / (1 + alpha dt / 2), Eq. 10 with mass
// damping), compressive only. The face moves by its drive, solved together with the forces:
//   x' = x_free - s C F,  F = sum_j F_j,
// s = +1 for a face with the specimen on its +x side (incident), -1 on its -x side
// (transmitted), C = dt / Z for a bar face (v = v_free - s F / Z, the 1D coupling of
// bar_coupling.h) and 0 for a prescribed face. Since F is linear in x' over a fixed set of
// active groups, x' = (x_free + C sum a_j x*_j) / (1 + C sum a_j), a_j = m_j / (dt c_force);
// the active set is built deepest first: each added group pulls x' toward itself but not past
// it, so the set is consistent (every active group has F_j >= 0, every other lies in front).
#include <vector>

#include "kolsky/solver/model.h"
#include "shared_nodes.h"

namespace kolsky::solver::detail {

struct PlatenStep {
  double position_m = 0.0;  // x' at t_{n+1}
  double force_N = 0.0;     // F over [t_n, t_{n+1}], compressive >= 0
  int active_groups = 0;
};

// `contact_nodes`: the model's contact copies of this face; `side`: +1 or -1 as above;
// `x_free`: x' without contact force; `compliance_m_N`: C (0 for a prescribed face).
// Updates vx and ux_next of the copies of every active group (all copies of a group alike);
// adds the damping work of the velocity change to *dissipation_J when alpha > 0, from
// `contact_vx_old`: v_{n-1/2} of each contact copy, aligned with `contact_nodes`.
PlatenStep apply_kinematic_platen(const Model& model, const NodeGroups& groups,
                                  const std::vector<int>& contact_nodes, int side, double x_free,
                                  double compliance_m_N, double dt, double c_force, double alpha,
                                  const double* contact_vx_old, double* vx, double* ux_next,
                                  double* dissipation_J);

}  // namespace kolsky::solver::detail
