#pragma once
// The shared-nodes treatment of intact interfaces (simulate.h SharedNodesOptions,
// docs/solver.md "Shared nodes"). Every block keeps its own three node copies, but the copies
// at one mesh vertex that are joined by intact semi-springs form a group (a connected component:
// the semi-spring 2 e + k of edge e joins the copies of its two blocks at the edge's vertex k)
// and move as one node: one mass (the sum of the copies'), one velocity, updated from the sum
// of the copies' forces. Copies of a group therefore keep bit-identical displacements, the gap
// of every intact semi-spring stays exactly zero, and the model is the conventional shared-node
// finite-element model of the mesh. When an interface breaks, the groups at its two vertices are
// recomputed; the copies keep the group's velocity, so momentum is conserved.
#include <cstdint>
#include <utility>
#include <vector>

#include "kolsky/data/material.h"
#include "kolsky/solver/fracture.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

class NodeGroups {
 public:
  // Groups of the model with the given semi-spring flags (nullptr: all intact).
  NodeGroups(const Model& model, const std::uint8_t* intact);

  // Recomputes the groups at mesh vertex v from the flags (after a break).
  void regroup_vertex(int v, const std::uint8_t* intact);

  int num_vertices() const { return static_cast<int>(vertex_start.size()) - 1; }
  int num_groups() const { return num_groups_; }

  // CSR: the copies at vertex v are order[vertex_start[v] .. vertex_start[v + 1]), each group
  // a contiguous run that starts where group_begins is 1; mass, inverse mass and the position
  // one past the run's last (group_end) are stored at the run's first position (kg, 1/kg).
  std::vector<int> vertex_start, order;
  std::vector<std::uint8_t> group_begins;
  std::vector<int> group_end;
  std::vector<double> group_mass, group_inv_mass;

 private:
  const Model& model_;
  int num_groups_ = 0;
};

// Makes the velocities of each group's copies equal (their mass-weighted mean; momentum
// conserved): initial velocities given per node may differ between copies of a group.
void unify_group_velocities(const NodeGroups& groups, const Model& model, double* vx, double* vy);

// A conservative lower bound of the shear strength max(0, tau_s(P)) of Eq. (5) (the extended
// Mohr-Coulomb model, whose exp() is the costly part of the breaking check), so that the check
// of an edge far from shear failure skips the exact evaluation with the same verdict.
// Where tau_s(P) is monotonic in P (checked over the table: else no bound), on each interval [P_i,
// P_i+1] of a table over
// [-P_HEL / 4, 3 P_HEL / 4] (steps of P_HEL / 1024) it is no lower than the smaller end value; the
// bound is that less a relative 1e-9 (many ulps: exp() need not be exactly monotonic in floating
// point). Outside the table, and for Eq. (4) (no exp()), the bound is 0 (the exact check runs).
class ShearStrengthBound {
 public:
  explicit ShearStrengthBound(const data::Material& material);
  // The table's scalars by value, for a loop that stores doubles (which could alias a member and
  // make the compiler reload it at every call of at()).
  struct Lookup {
    double first_Pa, per_step_1_Pa;
    const double* bound_Pa;  // nullptr: no bound known
    // A value no larger than spring_shear_strength_Pa(material, P) (0: no bound known).
    double at(double pressure_Pa) const {
      if (bound_Pa == nullptr) return 0.0;
      // By the reciprocal: a P within ulps of an interval's end may take the next interval,
      // whose bound holds there too by far more than the rounding (the 1e-9 margin).
      const double x = (pressure_Pa - first_Pa) * per_step_1_Pa;
      if (!(x >= 0.0 && x < kIntervals)) return 0.0;
      return bound_Pa[static_cast<int>(x)];
    }
  };
  Lookup lookup() const { return {first_Pa_, per_step_1_Pa_, enabled_ ? bound_Pa_ : nullptr}; }
  double at(double pressure_Pa) const { return lookup().at(pressure_Pa); }

 private:
  static constexpr int kIntervals = 1024;
  bool enabled_ = false;
  double first_Pa_ = 0.0, step_Pa_ = 1.0, per_step_1_Pa_ = 1.0;
  double bound_Pa_[kIntervals] = {};
};

// The brittle breaking check of intact interfaces in the shared-nodes mode (docs/solver.md): the
// traction on edge e is T = sigma_avg n with sigma_avg the mean of the two blocks' CST stresses and
// n the normal out of block a; sigma_n = T.n, tau = T.t (t = (-n_y, n_x)) and the pressure the mean
// of the two block pressures (fracture.h block_pressure_Pa, Eq. 6), judged by breaking_mode() (Eqs.
// 3-5, fracture.h). A failing edge breaks as a whole: both semi-springs' flags and weights drop to
// 0 (CrackInterfaces::start() must follow for each event: it sets the weight of a cohesive spring
// back to 1, or the open time of a brittle one) and one CrackEvent per semi-spring is appended
// (position of the semi-spring, the edge's stresses; energy_J = 0: nothing is released at the
// split, the copies keep their displacement and velocity). Returns the broken edges, in edge order.
// Edges below ShearStrengthBound and the tensile strength skip breaking_mode() (same verdict, no
// exp()). `block_stress` holds the block stresses at u_n (Pa; xx, yy, xy at 3 b + 0..2), `bound` is
// ShearStrengthBound(material) (built once per run: 1024 evaluations of Eq. 5), `scratch` is kept
// between the calls of one run (it lists the edges still intact: cracks never heal). Each thread
// checks a contiguous range of that ascending list and lists its failing edges; the lists are
// joined in thread order, so the result does not depend on the thread count. Per block, a screen
// that clears an edge without its traction: for sigma_avg the mean of the two blocks' stresses,
// sigma_n <= sigma_1(sigma_avg) <= (sigma_1a + sigma_1b) / 2 and |tau| <= R(sigma_avg) <= (R_a +
// R_b) / 2 (R the radius of Mohr's circle; the principal stress is convex, R a norm), and, tau_s
// being monotonic in P with the mean pressure between the two blocks', tau_s(P_avg) >=
// min(bound(P_a), bound(P_b)). An edge whose two blocks pass both inequalities (with a relative
// 1e-9 margin for rounding) cannot fail: same verdict, fewer loads.
struct BlockScreen {
  double top_Pa = 0.0;       // sigma_1 of the block, plus the margin
  double radius_Pa = 0.0;    // R of the block, plus the margin
  double strength_Pa = 0.0;  // ShearStrengthBound::at(block pressure), 0 when none is known
};
struct BreakScratch {
  std::vector<int> intact_edges;  // ascending; filled at the first call
  bool filled = false;
  std::vector<BlockScreen> screen;  // per block, refreshed at every call
  std::vector<std::vector<std::pair<int, FractureMode>>> failing;  // per thread
};
std::vector<int> break_shared_edges(const Model& model, const data::Material& material,
                                    const ShearStrengthBound& bound, double time_s,
                                    const double* block_stress, FractureState* state,
                                    BreakScratch* scratch, std::vector<CrackEvent>* events,
                                    int num_threads);

}  // namespace kolsky::solver::detail
