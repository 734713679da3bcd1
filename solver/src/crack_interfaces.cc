#include "crack_interfaces.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "contact_law.h"
#include "edge_copies.h"

namespace kolsky::solver::detail {
namespace {

// Two lanes, one per semi-spring of a record (GCC vector extensions: SSE2 on x86-64, with the
// IEEE operations of the scalar code), and a lane mask (all bits set: keep).
using Lanes = double __attribute__((vector_size(16)));
using LaneMask = std::int64_t __attribute__((vector_size(16)));

// Separations of an edge's copies at its two vertices, b minus a.
struct VertexGaps {
  double d0x, d0y, d1x, d1y;
};

inline VertexGaps vertex_gaps(int a0, int a1, int b0, int b1, const double* ux, const double* uy) {
  return {ux[b0] - ux[a0], uy[b0] - uy[a0], ux[b1] - ux[a1], uy[b1] - uy[a1]};
}

// Opening (along n) and slip (along t = (-n_y, n_x)) of the semi-spring point with weight w0 on
// the copies 0 and w1 = 1 - w0 on the copies 1: for T = double one point, for Lanes both
// semi-springs of a record with the same operations per lane.
template <typename T>
inline void point_separation(const VertexGaps& g, T w0, T w1, double nx, double ny, T* opening,
                             T* slip) {
  const T dx = w0 * g.d0x + w1 * g.d1x, dy = w0 * g.d0y + w1 * g.d1y;
  *opening = dx * nx + dy * ny;
  *slip = -dx * ny + dy * nx;
}

}  // namespace

CrackInterfaces::CrackInterfaces(const Model& model, const data::Material& material,
                                 const CrackInterfaceSettings& settings)
    : model_(model), material_(material), settings_(settings), num_edges_(model.num_edges) {
  point_w0_[0] = point_w0(model, 0);
  point_w0_[1] = point_w0(model, 1);
}

SofteningLaw CrackInterfaces::law(int spring, FractureMode mode, double shear_strength_Pa) const {
  const int e = spring / 2;
  const double area = 0.5 * model_.thickness_m * model_.edge_length[e];
  if (mode == FractureMode::tension) {
    return {material_.tensile_strength_Pa, settings_.stiffness_scale * model_.spring_kn[e] / area,
            material_.fracture_energy_I_J_m2.value_or(0.0)};
  }
  return {shear_strength_Pa, settings_.stiffness_scale * model_.spring_ks[e] / area,
          material_.fracture_energy_II_J_m2.value_or(0.0)};
}

void CrackInterfaces::start(const CrackEvent& onset, FractureState* state) {
  const Model& m = model_;
  const int sp = onset.spring, e = sp / 2, k = sp % 2;
  const double tau_s = spring_shear_strength_Pa(material_, onset.pressure_Pa);
  state->onset_shear_strength_Pa[sp] = tau_s;
  if (slot_of_edge_.empty()) {
    // At the first split (a run that never cracks allocates nothing).
    slot_of_edge_.assign(num_edges_, -1);
    record_forces_.assign(1, BlockEdgeForce{});
    block_edge_entry_.assign(3 * static_cast<std::size_t>(m.num_blocks), 0);
    block_has_record_.assign(m.num_blocks, 0);
  }
  int slot = slot_of_edge_[e];
  if (slot < 0) {
    slot = slot_of_edge_[e] = static_cast<int>(records_.size());
    const EdgeCopies copies = edge_copies(m, e);
    Record r;
    r.a0 = copies.a0;
    r.a1 = copies.a1;
    r.b0 = copies.b0;
    r.b1 = copies.b1;
    r.nx = m.edge_nx[e];
    r.ny = m.edge_ny[e];
    r.kn = settings_.stiffness_scale * m.spring_kn[e];
    r.ks = settings_.stiffness_scale * m.spring_ks[e];
    records_.push_back(r);
    record_pairs_.push_back(RecordPairs{e, slot, {}});
    record_forces_.resize(1 + 2 * records_.size(), BlockEdgeForce{});
    block_edge_entry_[r.a0] = 2 * slot + 1;
    block_edge_entry_[r.b1] = 2 * slot + 2;
    block_has_record_[m.edge_block_a[e]] = 1;
    block_has_record_[m.edge_block_b[e]] = 1;
    laws_.resize(2 * records_.size());
  }
  Side& side = records_[slot].side[k];
  side = Side{};
  record_pairs_[slot].pair[k] = ContactPairState{};
  record_pairs_[slot].last_opening_m[k] = record_pairs_[slot].last_slip_m[k] = 0.0;
  side.split = 1;
  const bool tension = onset.mode == FractureMode::tension;
  const bool has_energy = tension ? material_.fracture_energy_I_J_m2.has_value()
                                  : material_.fracture_energy_II_J_m2.has_value();
  const SofteningLaw onset_law = law(sp, onset.mode, tau_s);
  if (!has_energy || !(onset_law.strength_Pa > 0.0) || onset_law.brittle()) {
    state->weight[sp] = 0.0f;  // brittle: the copies are free at once
    state->open_time_s[sp] = onset.time_s;
    side.weight = 0.0f;
    return;
  }
  state->weight[sp] = 1.0f;
  state->softening.push_back(sp);
  SpringLaws& laws = laws_[2 * static_cast<std::size_t>(record_pairs_[slot].law) + k];
  laws.opening = ModeLaw::of(law(sp, FractureMode::tension, 0.0),
                             material_.fracture_energy_I_J_m2.has_value());
  laws.slip = ModeLaw::of(law(sp, FractureMode::shear, tau_s),
                          material_.fracture_energy_II_J_m2.has_value());
  side.max_opening_m = state->max_opening_m[sp];
  side.max_slip_m = state->max_slip_m[sp];
  side.weight = 1.0f;
  side.cohesive = 1;
}

inline void CrackInterfaces::read_relative_velocities(const Record& r, const double* vx,
                                                      const double* vy, RelativeVelocities* rv) {
  if (!rv->read && vx != nullptr) {
    rv->v0x = vx[r.b0] - vx[r.a0];
    rv->v0y = vy[r.b0] - vy[r.a0];
    rv->v1x = vx[r.b1] - vx[r.a1];
    rv->v1y = vy[r.b1] - vy[r.a1];
  }
  rv->read = true;
}

// Out of line: a cohesive side whose largest opening or slip grew (about 1 % of the calls).
__attribute__((noinline)) void CrackInterfaces::advance_damage(
    Record& r, int edge, int k, const SpringLaws& laws, double opening, double slip,
    double last_opening, double last_slip, FractureState* state, Result* res) const {
  Side& s = r.side[k];
  const int sp = 2 * edge + k;
  const double open_max = std::max(s.max_opening_m, opening);
  const double slip_max = std::max(s.max_slip_m, std::abs(slip));
  const float w_old = s.weight;
  assert(w_old == state->weight[sp]);  // only this object changes a split spring's weight
  s.max_opening_m = state->max_opening_m[sp] = open_max;
  s.max_slip_m = state->max_slip_m[sp] = slip_max;
  const double d1 = laws.opening.damage(open_max);
  const double d2 = laws.slip.damage(slip_max);
  // Rounded to the stored float first, so that the dissipation matches the weight kept.
  const float w_new = std::min(w_old, static_cast<float>(1.0 - std::max(d1, d2)));
  if (w_new < w_old) {
    // Trapezoid work over the step less the stored change (header); in compression the normal
    // part goes to the contact pair.
    const double open = std::max(opening, 0.0);
    const double open_last = std::max(last_opening, 0.0);
    res->dissipated_J += (static_cast<double>(w_old) - static_cast<double>(w_new)) * 0.5 *
                         (r.kn * open_last * open + r.ks * last_slip * slip);
    state->weight[sp] = w_new;
    s.weight = w_new;
  }
  if (!(w_new > 0.0f)) {
    s.cohesive = 0;  // fully open: leaves the softening list
    res->any_full_open = true;
  }
}

// Out of line: the contact pair of a side in compression with pair stiffness, or with its
// friction account open (about 20 % of the calls). Adds its force to (fn, ft).
__attribute__((noinline)) void CrackInterfaces::contact_side(
    Record& r, ContactPairState& pair, int k, double opening, const double* vx, const double* vy,
    double dt, RelativeVelocities* rv, Result* res, double* fn, double* ft) const {
  Side& s = r.side[k];
  const double nx = r.nx, ny = r.ny;
  const double w0 = point_w0_[k], w1 = 1.0 - w0;
  read_relative_velocities(r, vx, vy, rv);
  const double rvx = w0 * rv->v0x + w1 * rv->v1x, rvy = w0 * rv->v0y + w1 * rv->v1y;
  const double ds = dt * (-rvx * ny + rvy * nx);
  ContactPairState& st = pair;
  if (opening >= 0.0) {
    // Open: contact_force closes the friction account of a pair that touched (contact.h).
    res->friction_J += contact_force_inline(ContactLaw{}, opening, ds, &st).step_dissipated_J;
  } else {
    // The weight the pair sees (float) is the one the spring uses: together they keep k_c A.
    const double lost = 1.0 - static_cast<double>(s.weight);
    const ContactLaw law{lost * r.kn, lost * r.ks, settings_.friction_coefficient};
    if (law.shear_stiffness_N_m > 0.0) {
      const ContactForce f = contact_force_inline(law, opening, ds, &st);
      res->friction_J += f.step_dissipated_J;
      res->stored_J += 0.5 * law.normal_stiffness_N_m * opening * opening +
                       0.5 * law.shear_stiffness_N_m * st.stick_slip_m * st.stick_slip_m;
      ++res->active;
      *fn += f.normal_N;
      *ft += f.tangential_N;
    }
  }
  s.account_open = !(st.stick_slip_m == 0.0 && st.tangential_N == 0.0 && st.stick_energy_J == 0.0);
}

// Inlined: once per record every step. The common path of both sides (cohesive or fully open,
// no growth, no contact) runs as two-lane vectors (lane k: semi-spring k; the same IEEE
// operations as per side, so the same bits); advance_damage() and contact_side() hold the rest,
// per side in side order (each adds to its own sums: dissipation, friction and stored energy).
__attribute__((always_inline)) inline void CrackInterfaces::evaluate(
    const PassConstants pc, Record& r, RecordPairs& x, const SpringLaws* all_laws, const double* ux,
    const double* uy, const double* vx, const double* vy, double dt, FractureState* state,
    BlockEdgeForce* forces, Result* sums) const {
  const double nx = r.nx, ny = r.ny;
  const VertexGaps g = vertex_gaps(r.a0, r.a1, r.b0, r.b1, ux, uy);
  const Lanes w0 = {pc.w0[0], pc.w0[1]}, w1 = {pc.w1[0], pc.w1[1]};
  Lanes opening, slip;
  point_separation(g, w0, w1, nx, ny, &opening, &slip);
  RelativeVelocities rv;
  Result& res = *sums;
#pragma GCC unroll 2
  for (int k = 0; k < 2; ++k) {
    Side& s = r.side[k];
    // Damage depends only on the largest separations: unchanged when neither grew (a side not
    // split is not cohesive).
    if (s.cohesive && (opening[k] > s.max_opening_m || std::abs(slip[k]) > s.max_slip_m))
        [[unlikely]] {
      // The separations of the last step: u_n - u_{n-1} = dt v_{n-1/2} for every copy, or at
      // rest (no velocities) the ones stored at the last call.
      double last_opening = x.last_opening_m[k], last_slip = x.last_slip_m[k];
      if (vx != nullptr) {
        read_relative_velocities(r, vx, vy, &rv);
        const double rvx = pc.w0[k] * rv.v0x + pc.w1[k] * rv.v1x;
        const double rvy = pc.w0[k] * rv.v0y + pc.w1[k] * rv.v1y;
        last_opening = opening[k] - dt * (rvx * nx + rvy * ny);
        last_slip = slip[k] - dt * (-rvx * ny + rvy * nx);
      }
      advance_damage(r, x.edge, k, all_laws[2 * x.law + k], opening[k], slip[k], last_opening,
                     last_slip, state, &res);
    }
    if (vx == nullptr && s.cohesive) {  // with velocities the record stays clean
      x.last_opening_m[k] = opening[k];
      x.last_slip_m[k] = slip[k];
    }
  }
  // The cohesive springs at the new weights, zero on a side that is not cohesive.
  const Lanes w = {r.side[0].weight, r.side[1].weight};
  const LaneMask cohesive = {-static_cast<std::int64_t>(r.side[0].cohesive != 0),
                             -static_cast<std::int64_t>(r.side[1].cohesive != 0)};
  Lanes fn = (Lanes)((LaneMask)(-w * r.kn * opening) & cohesive);
  Lanes ft = (Lanes)((LaneMask)(-w * r.ks * slip) & cohesive);
  // Open, or without stiffness (w = 1), with its friction account closed: contact_force would
  // return 0 and leave the state as it is (or not be called), so the velocities are not read.
  // Bitwise, one branch: the opening's sign alone is close to a coin toss.
  int acts[2];
#pragma GCC unroll 2
  for (int k = 0; k < 2; ++k) {
    const Side& s = r.side[k];
    acts[k] = static_cast<int>(s.split != 0) &
              (static_cast<int>(s.account_open != 0) |
               (static_cast<int>(!(opening[k] >= 0.0)) & static_cast<int>(s.weight < 1.0f)));
  }
  if (pc.contact && (acts[0] | acts[1])) [[unlikely]] {
#pragma GCC unroll 2
    for (int k = 0; k < 2; ++k) {
      if (!acts[k]) continue;
      double side_fn = fn[k], side_ft = ft[k];
      contact_side(r, x.pair[k], k, opening[k], vx, vy, dt, &rv, &res, &side_fn, &side_ft);
      fn[k] = side_fn;
      ft[k] = side_ft;
    }
  }
  // On b's point of each semi-spring (zero, +0, on a side not split).
  const LaneMask split = {-static_cast<std::int64_t>(r.side[0].split != 0),
                          -static_cast<std::int64_t>(r.side[1].split != 0)};
  const Lanes force_x = (Lanes)((LaneMask)(fn * nx - ft * ny) & split);
  const Lanes force_y = (Lanes)((LaneMask)(fn * ny + ft * nx) & split);
  // Each semi-spring's force spreads over the copies by its point's weights: (f0, f1) on b0 and
  // b1, the opposite on a0 and a1.
  const Lanes f0x_k = w0 * force_x, f0y_k = w0 * force_y;
  const Lanes f1x_k = w1 * force_x, f1y_k = w1 * force_y;
  const double f0x = f0x_k[0] + f0x_k[1], f0y = f0y_k[0] + f0y_k[1];
  const double f1x = f1x_k[0] + f1x_k[1], f1y = f1y_k[0] + f1y_k[1];
  forces[0] = {-f0x, -f0y, -f1x, -f1y};  // a0 starts block edge a0, a1 ends it
  forces[1] = {f1x, f1y, f0x, f0y};      // b1 starts block edge b1, b0 ends it
}

void CrackInterfaces::sort_records() {
  const std::size_t count = records_.size();
  auto before = [this](int l, int r) { return records_[l].a0 < records_[r].a0; };
  // The sorted head and the sorted tail, merged.
  std::vector<int> head(sorted_records_), tail(count - sorted_records_), order(count);
  std::iota(head.begin(), head.end(), 0);
  std::iota(tail.begin(), tail.end(), static_cast<int>(sorted_records_));
  std::sort(tail.begin(), tail.end(), before);
  std::merge(head.begin(), head.end(), tail.begin(), tail.end(), order.begin(), before);
  // Into the spare buffers of the last sort (swapped below): memory already touched, where
  // fresh allocations of this size cost a page fault per 4 KB on this VM.
  std::vector<Record>& records = spare_records_;
  std::vector<RecordPairs>& pairs = spare_record_pairs_;
  records.resize(count);
  pairs.resize(count);
  for (std::size_t slot = 0; slot < count; ++slot) {
    const int from = order[slot];
    records[slot] = records_[from];
    pairs[slot] = record_pairs_[from];
    const int s = static_cast<int>(slot);
    slot_of_edge_[pairs[slot].edge] = s;
    block_edge_entry_[records[slot].a0] = 2 * s + 1;
    block_edge_entry_[records[slot].b1] = 2 * s + 2;
  }
  records_.swap(records);
  record_pairs_.swap(pairs);
  sorted_records_ = count;
}

double CrackInterfaces::compute_forces(double time_s, const double* ux, const double* uy,
                                       const double* vx, const double* vy, double dt,
                                       FractureState* state) {
  if (records_.size() - sorted_records_ >= kUnsortedRecords) sort_records();
  const int count = static_cast<int>(records_.size());
  Record* __restrict records = records_.data();
  RecordPairs* __restrict pairs = record_pairs_.data();
  const SpringLaws* __restrict laws = laws_.data();
  BlockEdgeForce* __restrict forces = record_forces_.data() + 1;
  const int chunks = (count + kChunkRecords - 1) / kChunkRecords;
  chunk_sums_.assign(chunks, Result{});
  Result* __restrict sums = chunk_sums_.data();
  // Each record writes only its own record, springs, block edges and chunk's sums.
  const int threads = count > kParallelRecords ? settings_.num_threads : 1;
  const PassConstants pc{
      {point_w0_[0], point_w0_[1]}, {1.0 - point_w0_[0], 1.0 - point_w0_[1]}, settings_.contact};
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1) firstprivate(pc)
  for (int c = 0; c < chunks; ++c) {
    const int end = std::min(count, (c + 1) * kChunkRecords);
    Result sum;
    for (int i = c * kChunkRecords; i < end; ++i) {
      evaluate(pc, records[i], pairs[i], laws, ux, uy, vx, vy, dt, state, forces + 2 * i, &sum);
    }
    sums[c] = sum;
  }
  double friction = 0.0, stored = 0.0;
  int active = 0;
  bool full_open = false;
  for (int c = 0; c < chunks; ++c) {  // in chunk order
    state->dissipated_J += sums[c].dissipated_J;
    friction += sums[c].friction_J;
    stored += sums[c].stored_J;
    active += sums[c].active;
    full_open = full_open || sums[c].any_full_open;
  }
  if (full_open) {
    std::vector<int>& list = state->softening;
    list.erase(std::remove_if(list.begin(), list.end(),
                              [state, time_s](int sp) {
                                if (state->weight[sp] > 0.0f) return false;
                                state->open_time_s[sp] = time_s;
                                return true;
                              }),
               list.end());
  }
  contact_stored_J_ = stored;
  active_pairs_ = active;
  return friction;
}

double CrackInterfaces::add_forces(double time_s, const double* ux, const double* uy,
                                   const double* vx, const double* vy, double dt,
                                   FractureState* state, double* fx, double* fy) {
  const double friction = compute_forces(time_s, ux, uy, vx, vy, dt, state);
  const EdgeForces f = edge_forces();
  const int num_blocks = static_cast<int>(block_has_record_.size());
  for (int b = 0; b < num_blocks; ++b) {
    if (f.block_has_record[b]) add_block_edge_forces(f, b, fx + 3 * b, fy + 3 * b);
  }
  return friction;
}

double CrackInterfaces::stored_J(const double* ux, const double* uy,
                                 const FractureState& state) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < records_.size(); ++i) {
    const Record& r = records_[i];
    const VertexGaps gaps = vertex_gaps(r.a0, r.a1, r.b0, r.b1, ux, uy);
    for (int k = 0; k < 2; ++k) {
      if (!r.side[k].split) continue;
      const double w = state.weight[2 * record_pairs_[i].edge + k];
      if (!(w > 0.0)) continue;
      double opening, slip;
      point_separation(gaps, point_w0_[k], 1.0 - point_w0_[k], r.nx, r.ny, &opening, &slip);
      sum += w * 0.5 * (r.kn * opening * opening + r.ks * slip * slip);
    }
  }
  return sum;
}

}  // namespace kolsky::solver::detail
