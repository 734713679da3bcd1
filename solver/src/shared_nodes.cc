#include "shared_nodes.h"

#include "breaking.h"
#include "edge_traction.h"

#include <omp.h>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>
#include <variant>

namespace kolsky::solver::detail {

NodeGroups::NodeGroups(const Model& model, const std::uint8_t* intact) : model_(model) {
  const int nn = model.num_nodes();
  int nv = 0;
  for (int n = 0; n < nn; ++n) nv = std::max(nv, model.vertex[n] + 1);
  vertex_start.assign(nv + 1, 0);
  for (int n = 0; n < nn; ++n) ++vertex_start[model.vertex[n] + 1];
  for (int v = 0; v < nv; ++v) vertex_start[v + 1] += vertex_start[v];
  order.resize(nn);
  {
    std::vector<int> fill(vertex_start.begin(), vertex_start.end() - 1);
    for (int n = 0; n < nn; ++n) order[fill[model.vertex[n]]++] = n;  // ascending per vertex
  }
  group_begins.assign(nn, 0);
  group_end.assign(nn, 0);
  group_mass.assign(nn, 0.0);
  group_inv_mass.assign(nn, 0.0);
  for (int v = 0; v < nv; ++v) regroup_vertex(v, intact);
}

void NodeGroups::regroup_vertex(int v, const std::uint8_t* intact) {
  const Model& m = model_;
  const int begin = vertex_start[v], end = vertex_start[v + 1];
  const int count = end - begin;
  if (count == 0) return;
  int before = 0;
  for (int p = begin; p < end; ++p) before += group_begins[p];
  // Union-find over the copies at v (a handful), joined by the intact semi-springs at v.
  std::vector<int> nodes(order.begin() + begin, order.begin() + end);
  std::sort(nodes.begin(), nodes.end());
  std::vector<int> parent(count);
  std::iota(parent.begin(), parent.end(), 0);
  auto local = [&](int node) {
    return static_cast<int>(std::lower_bound(nodes.begin(), nodes.end(), node) - nodes.begin());
  };
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  auto join = [&](int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (int i = 0; i < count; ++i) {
    const int n = nodes[i], b = n / 3, j = n % 3;
    // Block edge j starts at node j: its start semi-spring sits at this vertex.
    const int out = 3 * b + j;
    if (m.edge_id[out] >= 0 && (intact == nullptr || intact[m.start_spring[out]])) {
      join(i, local(m.partner_start[out]));
    }
    // Block edge (j + 2) % 3 ends at node j: its other semi-spring sits here.
    const int in = 3 * b + (j + 2) % 3;
    if (m.edge_id[in] >= 0 && (intact == nullptr || intact[m.start_spring[in] ^ 1])) {
      join(i, local(m.partner_end[in]));
    }
  }
  // Order by component (labelled by its smallest node), then node: groups become contiguous.
  std::vector<std::pair<int, int>> keyed(count);
  for (int i = 0; i < count; ++i) keyed[i] = {nodes[find(i)], nodes[i]};
  std::sort(keyed.begin(), keyed.end());
  int after = 0;
  for (int i = 0; i < count; ++i) {
    const int p = begin + i;
    order[p] = keyed[i].second;
    group_begins[p] = (i == 0 || keyed[i].first != keyed[i - 1].first) ? 1 : 0;
    group_mass[p] = group_inv_mass[p] = 0.0;
    after += group_begins[p];
  }
  for (int p = begin; p < end;) {
    int q = p + 1;
    while (q < end && !group_begins[q]) ++q;
    double mass = 0.0;
    for (int k = p; k < q; ++k) mass += m.node_mass[order[k] / 3];
    group_mass[p] = mass;
    group_inv_mass[p] = 1.0 / mass;
    group_end[p] = q;
    p = q;
  }
  num_groups_ += after - before;
}

void unify_group_velocities(const NodeGroups& groups, const Model& model, double* vx, double* vy) {
  const int nv = groups.num_vertices();
  for (int v = 0; v < nv; ++v) {
    const int end = groups.vertex_start[v + 1];
    for (int p = groups.vertex_start[v], q; p < end; p = q) {
      q = groups.group_end[p];
      double px = 0.0, py = 0.0;
      for (int k = p; k < q; ++k) {
        const int n = groups.order[k];
        px += model.node_mass[n / 3] * vx[n];
        py += model.node_mass[n / 3] * vy[n];
      }
      const double gx = px * groups.group_inv_mass[p], gy = py * groups.group_inv_mass[p];
      for (int k = p; k < q; ++k) {
        vx[groups.order[k]] = gx;
        vy[groups.order[k]] = gy;
      }
    }
  }
}

namespace {

// Relative rounding margin of BlockScreen: the traction's few roundings are ~1e-16 of the
// stress magnitude |centre| + R.
constexpr double kScreenMargin = 1e-9;

}  // namespace

ShearStrengthBound::ShearStrengthBound(const data::Material& material) {
  const auto* emc = std::get_if<data::ExtendedMohrCoulombStrength>(&material.strength);
  if (emc == nullptr) return;
  const double p_hel = data::hel_pressure_Pa(emc->hel_Pa, material.poisson_ratio);
  if (!(p_hel > 0.0) || !std::isfinite(p_hel)) return;
  // Rock under SHPB loading sits well inside [-P_HEL / 4, 3 P_HEL / 4] (P_HEL = 2.35 GPa for
  // the study's granite): steps of P_HEL / 1024, 2.3 MPa there.
  first_Pa_ = -0.25 * p_hel;
  step_Pa_ = p_hel / kIntervals;
  per_step_1_Pa_ = 1.0 / step_Pa_;
  // The smaller end value bounds tau_s on an interval only where tau_s is monotonic in P (Eq. 5
  // is, for any a, b, k; its clamp at 0 keeps it so). Checked, not assumed: a table whose values
  // turn (beyond the rounding of exp(), far below the 1e-9 margin) leaves the bound off.
  double left = spring_shear_strength_Pa(material, first_Pa_);
  const double last = spring_shear_strength_Pa(material, first_Pa_ + kIntervals * step_Pa_);
  const double direction = last >= left ? 1.0 : -1.0;
  for (int i = 0; i < kIntervals; ++i) {
    const double right = spring_shear_strength_Pa(material, first_Pa_ + (i + 1) * step_Pa_);
    if (direction * (right - left) < -1e-12 * std::max(std::abs(left), std::abs(right))) return;
    bound_Pa_[i] = std::min(left, right) * (1.0 - 1e-9);
    left = right;
  }
  enabled_ = true;
}

std::vector<int> break_shared_edges(const Model& model, const data::Material& material,
                                    const ShearStrengthBound& bound, double time_s,
                                    const double* block_stress, FractureState* state,
                                    BreakScratch* scratch, std::vector<CrackEvent>* events,
                                    int num_threads) {
  if (!scratch->filled) {
    scratch->intact_edges.clear();
    for (int e = 0; e < model.num_edges; ++e) {
      if (state->intact[2 * e]) scratch->intact_edges.push_back(e);
    }
    scratch->filled = true;
  }
  const int* edges = scratch->intact_edges.data();
  const int ne = static_cast<int>(scratch->intact_edges.size());
  const int threads = std::max(1, num_threads);
  scratch->failing.resize(threads);
  for (auto& list : scratch->failing) list.clear();
  const std::uint8_t* intact = state->intact.data();
  const double tensile_Pa = material.tensile_strength_Pa;
  scratch->screen.resize(model.num_blocks);
  BlockScreen* screen = scratch->screen.data();
  const int nb = model.num_blocks;
  // Eq. 6 pressure per unit centre (s_xx = s_yy = 1), so that a block's is one product.
  const double pressure_per_centre = block_pressure_Pa(1.0, 1.0, model.plane, model.poisson_ratio);
  const ShearStrengthBound::Lookup table = bound.lookup();
#pragma omp parallel num_threads(threads) firstprivate(table)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    auto& list = scratch->failing[t];
#pragma omp for schedule(static)
    for (int b = 0; b < nb; ++b) {
      const double* s = block_stress + 3 * b;
      const double centre = 0.5 * (s[0] + s[1]), half_difference = 0.5 * (s[0] - s[1]);
      const double radius = std::sqrt(half_difference * half_difference + s[2] * s[2]);
      const double margin = kScreenMargin * (std::abs(centre) + radius);
      screen[b].top_Pa = centre + radius + margin;
      screen[b].radius_Pa = radius + margin;
      // block_pressure_Pa() without its division: within ulps, as at() allows.
      screen[b].strength_Pa = table.at(pressure_per_centre * centre);
    }  // implicit barrier: every block's screen is ready
    // Thread t takes the listed edges of the t-th of nt equal edge ranges: the block ranges
    // the other passes give it (the mesh is numbered along a space-filling curve).
    auto first_at = [&](int part) {
      const int edge = static_cast<int>(static_cast<std::int64_t>(model.num_edges) * part / nt);
      return static_cast<int>(std::lower_bound(edges, edges + ne, edge) - edges);
    };
    const int lo = first_at(t), hi = first_at(t + 1);
    for (int i = lo; i < hi; ++i) {
      const int e = edges[i];
      assert(intact[2 * e]);  // both semi-springs of an edge break together here
      const BlockScreen& sa = screen[model.edge_block_a[e]];
      const BlockScreen& sb = screen[model.edge_block_b[e]];
      if (0.5 * (sa.top_Pa + sb.top_Pa) <= tensile_Pa &&
          0.5 * (sa.radius_Pa + sb.radius_Pa) <= std::min(sa.strength_Pa, sb.strength_Pa)) {
        continue;
      }
      const EdgeTraction tr = edge_traction(model, block_stress, e);
      // breaking_mode() judges tension first; below the bound it cannot find shear failure.
      if (!(tr.normal_Pa > tensile_Pa) && std::abs(tr.shear_Pa) <= table.at(tr.pressure_Pa)) {
        continue;
      }
      const FractureMode mode = breaking_mode(material, tr.normal_Pa, tr.shear_Pa, tr.pressure_Pa);
      if (mode != FractureMode::none) list.emplace_back(e, mode);
    }
  }
  std::vector<int> broken;
  for (const auto& list : scratch->failing) {
    for (const auto& [e, mode] : list) {
      const EdgeTraction t = edge_traction(model, block_stress, e);
      for (int k = 0; k < 2; ++k) {
        const int sp = 2 * e + k;
        events->push_back(
            crack_onset(model, sp, time_s, mode, t.normal_Pa, t.shear_Pa, t.pressure_Pa, state));
        state->weight[sp] = 0.0f;
      }
      broken.push_back(e);
    }
  }
  if (!broken.empty()) {
    std::vector<int>& list = scratch->intact_edges;
    list.erase(std::remove_if(list.begin(), list.end(), [intact](int e) { return !intact[2 * e]; }),
               list.end());
  }
  return broken;
}

}  // namespace kolsky::solver::detail
