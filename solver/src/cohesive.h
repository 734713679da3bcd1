#pragma once
// Softening in the shared-nodes mode: an extrinsic (initially rigid) cohesive law in the manner
// of Camacho & Ortiz (1996) and Pandolfi & Ortiz (docs/solver.md "Softening in the shared-nodes
// mode", docs/fracture.md "Linear softening").
//
// An intact interface is rigid: its node copies are one node (shared_nodes.h). When the breaking
// rule of break_shared_edges() fires (PAPER.md Eqs. 3-5 on the two blocks' averaged traction),
// the copies split and each of the edge's two semi-springs becomes a cohesive spring between
// them, starting at zero gap. Per mode it follows the bilinear SofteningLaw of fracture.h with
//   strength f = f_t (mode I, opening) or tau_s(P at the onset) (mode II, slip),
//   fracture energy G_I / G_II (material),
//   stiffness per area k_c = scale K / A, with scale = SharedNodesOptions::contact_penalty /
//   ModelOptions::penalty: the stiffness this mode gives its broken-pair contacts, so the
//   cohesive springs are never stiffer than the pairs the stable step already allows for.
// Damage d = max(d_I(max opening), d_II(max |slip|)), weight w = 1 - d (FractureState::weight,
// non-increasing); the spring pulls the copies with w k_c A delta (normal and shear), and its
// broken-pair contact carries (1 - w) k_c A in compression (contact_system.h), so in compression
// the interface keeps the pair stiffness k_c A. The damage increment of a step from separation
// delta' (previous step) to delta releases
//   (w_old - w_new) k_c A (<delta'_n>_+ <delta_n>_+ + delta'_s delta_s) / 2,
// the trapezoid work of the force over the step less the change of the stored energy, which is
// what central differences dissipate (at the shared-nodes step an opening crosses the law in
// ~15 steps, and the one-point form (w_old - w_new) k_c A delta^2 / 2 over-counted G A by 16 %);
// the compressive normal part moves to the contact pair. Added to FractureState::dissipated_J;
// over a monotonic opening it sums to G A (to second order in the step).
// A spring whose onset mode has no fracture energy (or one too small for k_c: 2 G / f <= f / k_c,
// SofteningLaw::brittle) breaks brittle at once (weight 0), as the brittle shared mode does; the
// other mode of a cohesive spring without G is brittle past its onset separation f / k_c.
#include <cstdint>
#include <vector>

#include "kolsky/data/material.h"
#include "kolsky/solver/fracture.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

class CohesiveSprings {
 public:
  // `stiffness_scale`: k_c A = stiffness_scale * K (spring_kn / spring_ks) per semi-spring.
  // The model and material must outlive the object.
  CohesiveSprings(const Model& model, const data::Material& material, double stiffness_scale);

  // True when the material gives a fracture energy (otherwise every break is brittle).
  bool softens() const { return softens_; }

  // Semi-spring `spring` just split (CrackEvent `onset`, state->intact already 0): becomes a
  // cohesive spring (weight 1, appended to state->softening, onset shear strength recorded) or,
  // when its onset mode is brittle, breaks at once (weight 0).
  void start(const CrackEvent& onset, FractureState* state);

  // At u_n: advances the damage of every spring in state->softening (dissipation into
  // state->dissipated_J; fully open springs, w = 0, leave the list) and adds the cohesive forces
  // at the new weights to (fx, fy). The per-spring work (separation, damage, force) runs on
  // `num_threads`; the forces and the dissipation are then gathered serially in the list's
  // order, so the result is bit-identical for any thread count. state->softening is owned by
  // this object between start() and add_forces() (it mirrors the compact list below).
  void add_forces(const double* ux, const double* uy, FractureState* state, double* fx, double* fy,
                  int num_threads = 1);

  // Elastic energy held by the cohesive springs at u: sum w k_c A (delta_n^2 + delta_s^2) / 2.
  double stored_J(const double* ux, const double* uy, const FractureState& state) const;

  // The law of one mode of semi-spring `spring` (for tests and docs): mode I with f_t and
  // k_c = scale K_n / A, or mode II with `shear_strength_Pa` and scale K_s / A.
  SofteningLaw law(int spring, FractureMode mode, double shear_strength_Pa) const;

 private:
  // One mode of a cohesive spring's law, precomputed at the onset (the values SofteningLaw
  // gives, computed the same way, so the damage is bit-identical to law().damage()).
  struct ModeLaw {
    enum Kind : std::uint8_t { no_strength, brittle, softening } kind = brittle;
    double strength_Pa = 0.0, stiffness_Pa_m = 0.0, onset_m = 0.0, full_m = 0.0;
    double damage(double max_separation_m) const;
  };
  // A cohesive spring in the compact list (same order as state->softening), split by use:
  // what every step reads and writes (copies, geometry, scaled stiffnesses, separations, the
  // weight it mirrors from FractureState, the results of the parallel pass), and the two mode
  // laws, read only when a largest separation grows.
  struct Spring {
    int spring;
    int a0, a1, b0, b1;  // copies: a0 / b0 at the edge's first vertex, a1 / b1 at the second
    double w0;           // weight of the semi-spring point on the first vertex (1 - w0: second)
    double nx, ny;       // unit normal out of block a
    double kn, ks;       // k_c A: stiffness_scale * K_n, K_s (N/m)
    double last_opening_m = 0.0, last_slip_m = 0.0;  // separations at the previous step
    double max_opening_m = 0.0, max_slip_m = 0.0;    // largest so far (mirrors FractureState)
    // Results of the parallel pass, gathered serially.
    double fx = 0.0, fy = 0.0, dissipated_J = 0.0;
    float weight = 1.0f;  // FractureState::weight of `spring` (only this object changes it)
  };
  struct SpringLaws {
    ModeLaw opening, slip;
  };
  struct Separation {
    int a0, a1, b0, b1;
    double w0, w1;
    double nx, ny;
    double opening_m, slip_m;
  };
  Separation separation(int spring, const double* ux, const double* uy) const;
  ModeLaw mode_law(const SofteningLaw& law, bool has_energy) const;

  const Model& model_;
  const data::Material& material_;
  double scale_;
  bool softens_;
  std::vector<Spring> springs_;   // the compact list, parallel to FractureState::softening
  std::vector<SpringLaws> laws_;  // parallel to springs_
};

}  // namespace kolsky::solver::detail
