#pragma once
// The split interfaces of the shared-nodes mode: softening and contact of broken edges in one
// pass (docs/solver.md "Softening in the shared-nodes mode", docs/fracture.md "Linear
// softening" and "Contact in the loop").
//
// Softening: an extrinsic (initially rigid) cohesive law in the manner of Camacho & Ortiz
// (1996) and Pandolfi & Ortiz. An intact interface is rigid: its node copies are one node
// (shared_nodes.h). When the breaking rule of break_shared_edges() fires (PAPER.md Eqs. 3-5 on
// the two blocks' averaged traction), the copies split and each of the edge's two semi-springs
// becomes a cohesive spring between them, starting at zero gap. Per mode it follows the
// bilinear SofteningLaw of fracture.h with
//   strength f = f_t (mode I, opening) or tau_s(P at the onset) (mode II, slip),
//   fracture energy G_I / G_II (material),
//   stiffness per area k_c = scale K / A, with scale = SharedNodesOptions::contact_penalty /
//   ModelOptions::penalty: the stiffness this mode gives its contact pairs, so the cohesive
//   springs are never stiffer than the pairs the stable step already allows for.
// Damage d = max(d_I(max opening), d_II(max |slip|)), weight w = 1 - d (FractureState::weight,
// non-increasing); the spring pulls the copies with w k_c A delta (normal and shear). The damage
// increment of a step from separation delta' (previous step) to delta releases
//   (w_old - w_new) k_c A (<delta'_n>_+ <delta_n>_+ + delta'_s delta_s) / 2,
// the trapezoid work of the force over the step less the change of the stored energy, which is
// what central differences dissipate (at the shared-nodes step an opening crosses the law in
// ~15 steps, and the one-point form (w_old - w_new) k_c A delta^2 / 2 over-counted G A by 16 %);
// the compressive normal part moves to the contact pair. Added to FractureState::dissipated_J;
// over a monotonic opening it sums to G A (to second order in the step).
// A spring whose onset mode has no fracture energy (or one too small for k_c: 2 G / f <= f / k_c,
// SofteningLaw::brittle) breaks brittle at once (weight 0); the other mode of a cohesive spring
// without G is brittle past its onset separation f / k_c.
//
// Contact (when enabled): every split semi-spring is also a contact pair between its two copies
// (contact.h: penalty in compression only, Coulomb friction) with the stiffness the cohesive
// spring lost, (1 - w) k_c A normal and tangential, so in compression the interface keeps k_c A.
//
// One record per broken edge holds both semi-springs (they share the four copies): per step the
// copies are read once and the cohesive and contact forces of both semi-springs computed, in
// parallel. No record adds to a node: each writes its forces on its two block edges to its own
// entries of edge_forces(), which the block-force pass (or add_forces()) gathers per node, and its
// energies to a fixed chunk of records, summed in chunk order; so the result does not depend on
// the thread count. Records are stored densely (one linear stream; an edge-indexed array was
// mostly gaps) in mesh order: a new record is appended, and once 128 have split since the last
// sort they are merged in by their block a's first node (the mesh is numbered along a
// space-filling curve), so that neighbouring records gather neighbouring copies. The order
// depends only on the splits, which do not depend on the thread count.
#include <cstdint>
#include <vector>

#include "damage_law.h"
#include "kolsky/data/material.h"
#include "kolsky/solver/contact.h"
#include "kolsky/solver/fracture.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

struct CrackInterfaceSettings {
  // k_c A = stiffness_scale * K (spring_kn / spring_ks) per semi-spring.
  double stiffness_scale = 1.0;
  bool contact = true;  // the split semi-springs act as contact pairs
  double friction_coefficient = 0.0;
  int num_threads = 1;  // of the per-record pass (the result does not depend on it)
};

class CrackInterfaces {
 public:
  // The model and material must outlive the object.
  CrackInterfaces(const Model& model, const data::Material& material,
                  const CrackInterfaceSettings& settings);

  // Semi-spring `spring` just split (CrackEvent `onset`, state->intact already 0, its copies
  // coincident): becomes a cohesive spring (weight 1, appended to state->softening, onset shear
  // strength recorded) or, when its onset mode is brittle, breaks at once (weight 0, open at the
  // onset's time); with contact on, it is a contact pair from now on.
  void start(const CrackEvent& onset, FractureState* state);

  // The interface forces of block edge 3 b + j (local edge j of block b, from its node j to its
  // node (j + 1) % 3) on those two nodes (N); zero where the edge has no record.
  struct BlockEdgeForce {
    double start_x, start_y, end_x, end_y;
  };

  // At u_n, time t_n = time_s (v holds v_{n-1/2}: slip increments dt times the relative velocity;
  // vx = vy = nullptr: at rest): advances the damage of the cohesive springs (dissipation into
  // state->dissipated_J; fully open springs, w = 0, leave state->softening with state->open_time_s
  // = time_s), then the contact pairs at the new weights, and writes both forces to
  // block_edge_forces(). Returns the frictional work of this increment (contact.h D_step). A record
  // started since the last call may be left out: its copies still coincide, so its forces and state
  // changes are zero.
  double compute_forces(double time_s, const double* ux, const double* uy, const double* vx,
                        const double* vy, double dt, FractureState* state);
  // Where the forces of compute_forces() are, per block edge: entry[3 b + j] indexes `forces`,
  // whose entry 0 is zero (an edge without a record); block_has_record[b] is 1 where one of
  // block b's edges has a record. The force on node 3 b + j is
  // forces[entry[3 b + j]].start + forces[entry[3 b + (j + 2) % 3]].end.
  struct EdgeForces {
    const int* entry;
    const BlockEdgeForce* forces;
    const std::uint8_t* block_has_record;
  };
  // Valid after compute_forces() until the next start(); all nullptr before the first split.
  EdgeForces edge_forces() const {
    if (records_.empty()) return {nullptr, nullptr, nullptr};
    return {block_edge_entry_.data(), record_forces_.data(), block_has_record_.data()};
  }
  // compute_forces(), then the forces added to (fx, fy).
  double add_forces(double time_s, const double* ux, const double* uy, const double* vx,
                    const double* vy, double dt, FractureState* state, double* fx, double* fy);

  // Elastic energy held by the cohesive springs at u: sum w k_c A (delta_n^2 + delta_s^2) / 2.
  double stored_J(const double* ux, const double* uy, const FractureState& state) const;
  // Elastic energy held by the contact pairs after the last add_forces() (penalty plus stick).
  double contact_stored_J() const { return contact_stored_J_; }
  // Pairs in compression at the last add_forces().
  int active_pairs() const { return active_pairs_; }

  // The law of one mode of semi-spring `spring` (for tests and docs): mode I with f_t and
  // k_c = scale K_n / A, or mode II with `shear_strength_Pa` and scale K_s / A.
  SofteningLaw law(int spring, FractureMode mode, double shear_strength_Pa) const;

 private:
  // One mode of a cohesive spring's law, precomputed at the onset (damage_law.h).
  struct SpringLaws {
    ModeLaw opening, slip;
  };
  // One semi-spring of a record: its point takes the weight point_w0_[k] from copies 0 and the
  // rest from copies 1. What every step reads (and, on the common path with velocities, does
  // not write); the rest is in RecordPairs.
  struct Side {
    double max_opening_m = 0.0, max_slip_m = 0.0;  // largest so far (mirrors FractureState)
    float weight = 1.0f;        // FractureState::weight (only this object changes it once split)
    std::uint8_t split = 0;     // started (a record may hold one split and one intact side)
    std::uint8_t cohesive = 0;  // in the softening list (0 < weight)
    std::uint8_t account_open = 0;  // pair holds a friction account (a state value not 0)
  };
  // 96 bytes: the per-step stream. Block edge 3 a + ja runs from a0 to a1 (so it is a0), block
  // edge 3 b + jb from b1 to b0 (so it is b1).
  struct alignas(32) Record {
    int a0, a1, b0, b1;  // copies: a0 / b0 at the edge's first vertex, a1 / b1 at the second
    double nx, ny;       // unit normal out of block a
    double kn, ks;       // k_c A: stiffness_scale * K_n, K_s (N/m)
    Side side[2];        // semi-springs 2 edge + 0 and + 1
  };
  // What a record's slow paths (damage growth, contact) also need.
  struct RecordPairs {
    int edge;
    int law;  // its semi-springs' laws are laws_[2 law] and [2 law + 1] (they stay put)
    ContactPairState pair[2];
    // Per side, the separations of the last call, kept only at rest (no velocities given).
    double last_opening_m[2] = {0.0, 0.0}, last_slip_m[2] = {0.0, 0.0};
  };
  // Energies and counts of a chunk of records (or of one record while it is evaluated).
  struct Result {
    double dissipated_J = 0.0, friction_J = 0.0, stored_J = 0.0;
    int active = 0;
    bool any_full_open = false;
  };
  // The copies' relative velocities, b minus a at vertex 0 and 1, read once per record.
  struct RelativeVelocities {
    bool read = false;
    double v0x = 0.0, v0y = 0.0, v1x = 0.0, v1y = 0.0;
  };
  // What every record of a pass reads, by value (in registers, not reloaded after each store).
  struct PassConstants {
    double w0[2], w1[2];  // point_w0_ and 1 - point_w0_
    bool contact;
  };
  // Adds the record's energies to *sums and writes its forces to forces[0] (on block edge a0)
  // and forces[1] (on block edge b1).
  void evaluate(PassConstants pc, Record& r, RecordPairs& x, const SpringLaws* all_laws,
                const double* ux, const double* uy, const double* vx, const double* vy, double dt,
                FractureState* state, BlockEdgeForce* forces, Result* sums) const;
  void advance_damage(Record& r, int edge, int k, const SpringLaws& laws, double opening,
                      double slip, double last_opening, double last_slip, FractureState* state,
                      Result* res) const;
  // The copies' relative velocities into *rv, unless read already (zero without velocities).
  static void read_relative_velocities(const Record& r, const double* vx, const double* vy,
                                       RelativeVelocities* rv);
  void contact_side(Record& r, ContactPairState& pair, int k, double opening, const double* vx,
                    const double* vy, double dt, RelativeVelocities* rv, Result* res, double* fn,
                    double* ft) const;
  // Below this many records the pass runs on one thread (a parallel region costs more).
  static constexpr int kParallelRecords = 2048;
  // Puts the records in the order of their block a's nodes (the mesh's space-filling-curve
  // order), so that neighbouring records gather neighbouring copies.
  void sort_records();
  // compute_forces() sorts the records when this many have split since the last sort.
  static constexpr std::size_t kUnsortedRecords = 128;
  // Records per chunk of the energy sums (fixed: the sums do not depend on the thread count).
  static constexpr int kChunkRecords = 256;

  const Model& model_;
  const data::Material& material_;
  CrackInterfaceSettings settings_;
  double point_w0_[2];  // weight of copies 0 at semi-spring 0 and 1
  int num_edges_;
  std::vector<int> slot_of_edge_;      // per edge from the first split: its record, or -1
  std::size_t sorted_records_ = 0;     // records_[0 .. this) are in mesh order
  std::vector<Record> spare_records_;  // sort_records()'s buffers
  std::vector<RecordPairs> spare_record_pairs_;
  std::vector<Record> records_;  // in mesh order up to sorted_records_, then in split order
  std::vector<RecordPairs> record_pairs_;  // likewise
  std::vector<Result> chunk_sums_;
  // Record r's forces on its block edges a0 and b1 at 1 + 2 r and 2 + 2 r; 0 stays zero. In the
  // records' order: one sequential stream, small enough to stay in cache for the block pass.
  std::vector<BlockEdgeForce> record_forces_;
  std::vector<int> block_edge_entry_;           // per block edge, from the first split
  std::vector<std::uint8_t> block_has_record_;  // per block, likewise
  std::vector<SpringLaws> laws_;                // 2 per record, in split order (RecordPairs::law)
  double contact_stored_J_ = 0.0;
  int active_pairs_ = 0;
};

// Adds the interface forces of block b's three edges to its three nodes (fx, fy: the block's,
// fx[j] for node 3 b + j): node j starts block edge j and ends block edge (j + 2) % 3. The one
// place that maps block edges to nodes (simulate's block-force pass and add_forces() both use
// it).
inline void add_block_edge_forces(const CrackInterfaces::EdgeForces& f, int b, double* fx,
                                  double* fy) {
  const CrackInterfaces::BlockEdgeForce& e0 = f.forces[f.entry[3 * b]];
  const CrackInterfaces::BlockEdgeForce& e1 = f.forces[f.entry[3 * b + 1]];
  const CrackInterfaces::BlockEdgeForce& e2 = f.forces[f.entry[3 * b + 2]];
  fx[0] += e0.start_x + e2.end_x;
  fy[0] += e0.start_y + e2.end_y;
  fx[1] += e1.start_x + e0.end_x;
  fy[1] += e1.start_y + e0.end_y;
  fx[2] += e2.start_x + e1.end_x;
  fy[2] += e2.start_y + e1.end_y;
}

}  // namespace kolsky::solver::detail
