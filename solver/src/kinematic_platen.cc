#include "kinematic_platen.h"

#include <algorithm>
#include <cassert>
#include <utility>

namespace kolsky::solver::detail {
namespace {

// Position in groups.order of the first copy of the group that holds `node`.
int group_start(const NodeGroups& groups, const Model& model, int node) {
  const int v = model.vertex[node];
  const int begin = groups.vertex_start[v], end = groups.vertex_start[v + 1];
  int start = begin;
  for (int p = begin; p < end; ++p) {
    if (groups.group_begins[p]) start = p;
    if (groups.order[p] == node) return start;
  }
  assert(false && "node not found at its vertex");
  return begin;
}

struct Candidate {
  double depth;  // s x*: the smallest is the deepest behind a face on the specimen's -s side
  int start;     // group start in groups.order
  int contact;   // index into contact_nodes of one of its copies
};

}  // namespace

PlatenStep apply_kinematic_platen(const Model& model, const NodeGroups& groups,
                                  const std::vector<int>& contact_nodes, int side, double x_free,
                                  double compliance_m_N, double dt, double c_force, double alpha,
                                  const double* contact_vx_old, double* vx, double* ux_next,
                                  double* dissipation_J) {
  assert(side == 1 || side == -1);
  std::vector<Candidate> candidates;
  candidates.reserve(contact_nodes.size());
  for (std::size_t c = 0; c < contact_nodes.size(); ++c) {
    const int node = contact_nodes[c];
    const double x = model.x0[node] + ux_next[node];
    if (side * x >= side * x_free) continue;  // in front of the free face: never active
    candidates.push_back({side * x, group_start(groups, model, node), static_cast<int>(c)});
  }
  // One entry per group (several contact copies can share one), deepest first.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.depth != b.depth ? a.depth < b.depth : a.start < b.start;
  });
  candidates.erase(
      std::unique(candidates.begin(), candidates.end(),
                  [](const Candidate& a, const Candidate& b) { return a.start == b.start; }),
      candidates.end());

  PlatenStep out;
  double sum_a = 0.0, sum_ax = 0.0;  // sums of a_j and a_j x*_j over the active groups
  double x_new = x_free;
  std::size_t active = 0;
  for (; active < candidates.size(); ++active) {
    const Candidate& cand = candidates[active];
    if (!(cand.depth < side * x_new)) break;
    const double a = groups.group_mass[cand.start] / (dt * c_force);
    sum_a += a;
    sum_ax += a * side * cand.depth;
    x_new = (x_free + compliance_m_N * sum_ax) / (1.0 + compliance_m_N * sum_a);
  }
  out.position_m = x_new;
  out.active_groups = static_cast<int>(active);
  for (std::size_t k = 0; k < active; ++k) {
    const Candidate& cand = candidates[k];
    const int n0 = groups.order[cand.start];
    const double x_pred = model.x0[n0] + ux_next[n0];
    const double dv = (x_new - x_pred) / dt;
    const double mass = groups.group_mass[cand.start];
    out.force_N += side * mass * dv / c_force;
    if (alpha > 0.0) {
      // Damping work alpha m v_mid^2 dt with v_mid = (v_{n+1/2} + v_{n-1/2}) / 2, less what
      // the unconstrained update already counted.
      const double v_old = contact_vx_old[cand.contact];
      const double before = 0.5 * (vx[n0] + v_old), after = 0.5 * (vx[n0] + dv + v_old);
      *dissipation_J += alpha * mass * dt * (after * after - before * before);
    }
    for (int p = cand.start; p < groups.group_end[cand.start]; ++p) {
      const int n = groups.order[p];
      vx[n] += dv;
      ux_next[n] = x_new - model.x0[n];
    }
  }
  return out;
}

}  // namespace kolsky::solver::detail
