#include "contact_system.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

#include "contact_law.h"
#include "edge_copies.h"

namespace kolsky::solver::detail {

ContactSystem::ContactSystem(const Model& model, const ContactSettings& settings)
    : model_(model), settings_(settings), penalty_(model.spring_penalty) {
  const int nn = model.num_nodes();
  edge_is_surface_.assign(nn, 0);
  node_is_surface_.assign(nn, 0);
  touched_flag_.assign(nn, 0);
  edge_k_n_.assign(nn, 0.0);
  edge_k_t_.assign(nn, 0.0);
  const double M = model.p_wave_modulus_Pa, G = model.shear_modulus_Pa;
  for (int be = 0; be < nn; ++be) {
    const int b = be / 3, j = be % 3, j1 = (j + 1) % 3;
    const double dx = model.x0[3 * b + j1] - model.x0[3 * b + j];
    const double dy = model.y0[3 * b + j1] - model.y0[3 * b + j];
    const double area = model.volume[b] / model.thickness_m;
    const double kn = settings_.face_penalty_fraction * penalty_ * M * model.thickness_m *
                      (dx * dx + dy * dy) / (4.0 * area);
    edge_k_n_[be] = kn;
    edge_k_t_[be] = kn * G / M;
    max_edge_ = std::max(max_edge_, std::sqrt(dx * dx + dy * dy));
  }
  if (settings_.faces) {
    double sum = 0.0;
    int count = 0;
    for (int be = 0; be < nn; ++be) {
      if (model.neighbour_block[be] >= 0) continue;
      edge_is_surface_[be] = 1;
      surface_edges_.push_back(be);
      const int b = be / 3, j = be % 3, j1 = (j + 1) % 3;
      sum += std::hypot(model.x0[3 * b + j1] - model.x0[3 * b + j],
                        model.y0[3 * b + j1] - model.y0[3 * b + j]);
      ++count;
      for (const int node : {3 * b + j, 3 * b + j1}) {
        if (!node_is_surface_[node]) {
          node_is_surface_[node] = 1;
          surface_nodes_.push_back(node);
        }
      }
    }
    if (count == 0) {
      for (int e = 0; e < model.num_edges; ++e) sum += model.edge_length[e];
      count = std::max(model.num_edges, 1);
    }
    mean_edge_ = sum / count;
    margin_ = settings_.margin_fraction * mean_edge_;
  }
}

double ContactSystem::add_broken_spring(int spring, float weight, const double* ux,
                                        const double* uy) {
  if (!settings_.broken_pairs) return 0.0;
  PairGeometry pair;
  const int e = spring / 2;
  const EdgeCopies p = edge_copies(model_, e);
  const double w0 = point_w0(model_, spring % 2), w1 = 1.0 - w0;
  pair.a0 = p.a0;
  pair.a1 = p.a1;
  pair.b0 = p.b0;
  pair.b1 = p.b1;
  pair.w0 = w0;
  pair.nx = model_.edge_nx[e];
  pair.ny = model_.edge_ny[e];
  const PairStiffness stiffness{spring, model_.spring_kn[e], model_.spring_ks[e]};
  ContactPairState& st = pair.state;
  const double dx = w0 * (ux[p.b0] - ux[p.a0]) + w1 * (ux[p.b1] - ux[p.a1]);
  const double dy = w0 * (uy[p.b0] - uy[p.a0]) + w1 * (uy[p.b1] - uy[p.a1]);
  const double nx = pair.nx, ny = pair.ny;
  const double gn = dx * nx + dy * ny, gt = -dx * ny + dy * nx;
  const double lost = 1.0 - static_cast<double>(weight);
  const double kn = lost * stiffness.kn, kt = lost * stiffness.ks;
  double held = 0.0;
  if (gn < 0.0 && kt > 0.0) {
    // The pair takes over the compression at once; the stick spring keeps the slip up to the
    // Coulomb limit mu K_n |g_n| / K_t.
    const double limit = settings_.friction_coefficient * kn * (-gn) / kt;
    st.stick_slip_m = std::clamp(gt, -limit, limit);
    st.tangential_N = -kt * st.stick_slip_m;
    st.stick_energy_J = 0.5 * kt * st.stick_slip_m * st.stick_slip_m;
    held = 0.5 * kn * gn * gn + st.stick_energy_J;
  }
  pair_geometry_.push_back(pair);
  pair_stiffness_.push_back(stiffness);
  pair_result_.push_back({});
  pair_flag_.push_back(pair_idle);
  return held;
}

void ContactSystem::add_surface_edge(int edge) {
  if (!settings_.faces) return;
  const int a = model_.edge_block_a[edge], b = model_.edge_block_b[edge];
  for (const int be : {3 * a + model_.edge_local_a[edge], 3 * b + model_.edge_local_b[edge]}) {
    if (edge_is_surface_[be]) continue;
    edge_is_surface_[be] = 1;
    surface_edges_.push_back(be);
    const int blk = be / 3, j = be % 3;
    for (const int node : {3 * blk + j, 3 * blk + (j + 1) % 3}) {
      if (!node_is_surface_[node]) {
        node_is_surface_[node] = 1;
        surface_nodes_.push_back(node);
      }
    }
    new_edges_.push_back(be);
  }
}

void ContactSystem::insert_in_grid(int k, double x, double y) {
  const int ix = std::clamp(static_cast<int>(std::floor((x - grid_x0_) / cell_)), 0, grid_nx_ - 1);
  const int iy = std::clamp(static_cast<int>(std::floor((y - grid_y0_) / cell_)), 0, grid_ny_ - 1);
  const int c = iy * grid_nx_ + ix;
  node_next_[k] = cell_head_[c];
  cell_head_[c] = k;
  admitted_x_[k] = x;
  admitted_y_[k] = y;
  admitted_vertex_[k] = model_.vertex[surface_nodes_[k]];
}

template <typename F>
void ContactSystem::for_nodes_in_box(double x0, double y0, double x1, double y1, F f) const {
  // Cells are clamped at the grid's border on insertion and here alike.
  const int ix0 =
      std::clamp(static_cast<int>(std::floor((x0 - grid_x0_) / cell_)), 0, grid_nx_ - 1);
  const int iy0 =
      std::clamp(static_cast<int>(std::floor((y0 - grid_y0_) / cell_)), 0, grid_ny_ - 1);
  const int ix1 =
      std::clamp(static_cast<int>(std::floor((x1 - grid_x0_) / cell_)), 0, grid_nx_ - 1);
  const int iy1 =
      std::clamp(static_cast<int>(std::floor((y1 - grid_y0_) / cell_)), 0, grid_ny_ - 1);
  for (int iy = iy0; iy <= iy1; ++iy) {
    // A row's cells are one run of cell_nodes_.
    const int row = iy * grid_nx_;
    const int end = cell_start_[row + ix1 + 1];
    for (int q = cell_start_[row + ix0]; q < end; ++q) {
      const GridNode& g = cell_nodes_[q];
      f(g.k, g.x, g.y, g.vertex);
    }
    for (int ix = ix0; ix <= ix1; ++ix) {
      for (int k = cell_head_[row + ix]; k >= 0; k = node_next_[k]) {
        f(k, admitted_x_[k], admitted_y_[k], admitted_vertex_[k]);
      }
    }
  }
}

namespace {

// The three mesh vertices of block b: pair_within() never pairs a copy of one of them with one
// of b's edges, so a query drops those before any distance.
struct BlockVertices {
  BlockVertices(const Model& m, int b)
      : v0(m.vertex[3 * b]), v1(m.vertex[3 * b + 1]), v2(m.vertex[3 * b + 2]) {}
  bool has(int v) const { return v == v0 || v == v1 || v == v2; }
  int v0, v1, v2;
};

// Squared distance from a point to the segment from (x0, y0) to (x0 + ex, y0 + ey), for many
// points: no division and no branch per point (min / max clamp).
struct SegmentDistance {
  double x0, y0, ex, ey, inv_len2;
  SegmentDistance(double ax, double ay, double bx, double by)
      : x0(ax), y0(ay), ex(bx - ax), ey(by - ay) {
    const double len2 = ex * ex + ey * ey;
    inv_len2 = len2 > 0.0 ? 1.0 / len2 : 0.0;
  }
  double squared(double px, double py) const {
    const double qx = px - x0, qy = py - y0;
    const double t = std::min(std::max((qx * ex + qy * ey) * inv_len2, 0.0), 1.0);
    const double dx = qx - t * ex, dy = qy - t * ey;
    return dx * dx + dy * dy;
  }
};

// Relative widening of the pre-tests on grid positions: they decide with other roundings than
// pair_within() (and the clamped parameter of SegmentDistance may miss the nearest point by
// rounding, which only lengthens the distance to second order), so they must never reject what
// it would accept.
constexpr double kPretestSlack = 1e-6;

}  // namespace

bool ContactSystem::pair_within(int i, int be, double radius, const double* ux,
                                const double* uy) const {
  const Model& m = model_;
  const int b = be / 3, j = be % 3;
  const int n0 = 3 * b + j, n1 = 3 * b + (j + 1) % 3;
  // The distance first: most pairs a query visits are out of reach.
  const double x0 = m.x0[n0] + ux[n0], y0 = m.y0[n0] + uy[n0];
  const double ex = m.x0[n1] + ux[n1] - x0, ey = m.y0[n1] + uy[n1] - y0;
  const double px = m.x0[i] + ux[i] - x0, py = m.y0[i] + uy[i] - y0;
  const double xi = std::clamp((px * ex + py * ey) / (ex * ex + ey * ey), 0.0, 1.0);
  const double dx = px - xi * ex, dy = py - xi * ey;
  if (!(dx * dx + dy * dy < radius * radius)) return false;
  // The block's three mesh vertices: a copy of any of them (another block's node at that
  // vertex) is never a face contact of this block. Copies of the edge's own vertices belong
  // to the springs or the broken pairs; a copy of the opposite vertex v2 sits on the block's
  // boundary by construction (g = 0 behind the two edges through v2), so the test in forces()
  // found it "inside" and pushed it out through this edge from the depth of the block's whole
  // altitude: the blow-up of the Specimen III scene (docs/fracture.md, issue 5).
  const int vi = m.vertex[i];
  return !(i / 3 == b || vi == m.vertex[n0] || vi == m.vertex[n1] ||
           vi == m.vertex[3 * b + (j + 2) % 3]);
}

void ContactSystem::build(const double* ux, const double* uy, int step) {
  const Model& m = model_;
  last_build_ = step;
  ++builds_;
  travel_m_ = 0.0;                // every candidate is new (awake): the running sum starts again
  frame_x_m_ = frame_y_m_ = 0.0;  // the grid holds the nodes where they are
  new_edges_.clear();
  const int ns = static_cast<int>(surface_nodes_.size());
  admitted_nodes_ = surface_nodes_.size();
  build_x_.resize(ns);
  build_y_.resize(ns);
  std::vector<Candidate> old;
  old.swap(candidates_);
  candidate_keys_.clear();
  if (ns == 0) return;
  double xmin = std::numeric_limits<double>::infinity(), ymin = xmin, xmax = -xmin, ymax = -xmin;
  for (int k = 0; k < ns; ++k) {
    const int i = surface_nodes_[k];
    build_x_[k] = ux[i];
    build_y_[k] = uy[i];
    const double x = m.x0[i] + ux[i], y = m.y0[i] + uy[i];
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  // Cells of the mean surface edge (a handful of nodes each), at most about 4 per node of the
  // model (every node may become surface).
  cell_ = std::max(mean_edge_, 1e-12);
  const double span_x = xmax - xmin + cell_, span_y = ymax - ymin + cell_;
  while ((span_x / cell_) * (span_y / cell_) > 4.0 * m.num_nodes() + 16.0) cell_ *= 1.5;
  grid_x0_ = xmin - 0.5 * cell_;
  grid_y0_ = ymin - 0.5 * cell_;
  grid_nx_ = static_cast<int>(span_x / cell_) + 1;
  grid_ny_ = static_cast<int>(span_y / cell_) + 1;
  const std::size_t cells = static_cast<std::size_t>(grid_nx_) * grid_ny_;
  cell_head_.assign(cells, -1);  // no admitted node yet
  node_next_.assign(ns, -1);
  admitted_x_.assign(ns, 0.0);
  admitted_y_.assign(ns, 0.0);
  admitted_vertex_.assign(ns, -1);
  // The build's nodes by cell (a counting sort), ascending k within a cell.
  std::vector<int> cell_of(ns);
  cell_start_.assign(cells + 1, 0);
  for (int k = 0; k < ns; ++k) {
    const int i = surface_nodes_[k];
    const double x = m.x0[i] + ux[i], y = m.y0[i] + uy[i];
    const int ix =
        std::clamp(static_cast<int>(std::floor((x - grid_x0_) / cell_)), 0, grid_nx_ - 1);
    const int iy =
        std::clamp(static_cast<int>(std::floor((y - grid_y0_) / cell_)), 0, grid_ny_ - 1);
    cell_of[k] = iy * grid_nx_ + ix;
    ++cell_start_[cell_of[k] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_nodes_.resize(ns);
  {
    std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (int k = 0; k < ns; ++k) {
      const int i = surface_nodes_[k];
      cell_nodes_[fill[cell_of[k]]++] = {m.x0[i] + ux[i], m.y0[i] + uy[i], k, m.vertex[i]};
    }
  }
  const std::int64_t nn = m.num_nodes();
  // The pair search per surface edge in parallel (each thread lists its edges' pairs); the
  // sort by (node, edge) below makes the list's order independent of the thread count.
  const int num_surface_edges = static_cast<int>(surface_edges_.size());
  const int threads = num_surface_edges > kParallelQueries ? settings_.num_threads : 1;
  std::vector<std::vector<Candidate>> found(threads);
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    std::vector<Candidate>& mine = found[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (int q = 0; q < num_surface_edges; ++q) {
      const int be = surface_edges_[q];
      const int b = be / 3, j = be % 3;
      const int n0 = 3 * b + j, n1 = 3 * b + (j + 1) % 3;
      const double x0 = m.x0[n0] + ux[n0], y0 = m.y0[n0] + uy[n0];
      const double x1 = m.x0[n1] + ux[n1], y1 = m.y0[n1] + uy[n1];
      // The grid positions are the current ones at a build.
      const double pretest2 = margin_ * margin_ * (1.0 + kPretestSlack);
      const SegmentDistance segment(x0, y0, x1, y1);
      const BlockVertices own(m, b);
      for_nodes_in_box(std::min(x0, x1) - margin_, std::min(y0, y1) - margin_,
                       std::max(x0, x1) + margin_, std::max(y0, y1) + margin_,
                       [&](int k, double x, double y, int vertex) {
                         if (own.has(vertex) || !(segment.squared(x, y) < pretest2)) return;
                         const int i = surface_nodes_[k];
                         if (pair_within(i, be, margin_, ux, uy)) mine.push_back({i, be, {}});
                       });
    }
  }
  for (const auto& list : found) candidates_.insert(candidates_.end(), list.begin(), list.end());
  std::sort(candidates_.begin(), candidates_.end(), [nn](const Candidate& l, const Candidate& r) {
    return key(l.node, l.block_edge, nn) < key(r.node, r.block_edge, nn);
  });
  // Carry the stick state of pairs that stay candidates.
  std::sort(old.begin(), old.end(), [nn](const Candidate& l, const Candidate& r) {
    return key(l.node, l.block_edge, nn) < key(r.node, r.block_edge, nn);
  });
  std::size_t o = 0;
  candidate_keys_.reserve(2 * candidates_.size());
  for (Candidate& c : candidates_) {
    const std::int64_t kc = key(c.node, c.block_edge, nn);
    while (o < old.size() && key(old[o].node, old[o].block_edge, nn) < kc) ++o;
    if (o < old.size() && key(old[o].node, old[o].block_edge, nn) == kc) c.state = old[o].state;
    candidate_keys_.insert(kc);
  }
}

void ContactSystem::admit_new_surface(const double* ux, const double* uy) {
  const Model& m = model_;
  const std::int64_t nn = m.num_nodes();
  const std::size_t ns = surface_nodes_.size();
  if (admitted_nodes_ == ns && new_edges_.empty()) return;
  // New nodes join the grid at their current position, their reference from now on.
  build_x_.resize(ns);
  build_y_.resize(ns);
  node_next_.resize(ns, -1);
  admitted_x_.resize(ns);
  admitted_y_.resize(ns);
  admitted_vertex_.resize(ns);
  const std::size_t first_new = admitted_nodes_;
  // Grid positions are in the frame (header): where a node is, less the frame's translation.
  const double tx = frame_x_m_, ty = frame_y_m_;
  for (std::size_t k = first_new; k < ns; ++k) {
    const int i = surface_nodes_[k];
    build_x_[k] = ux[i] - tx;
    build_y_[k] = uy[i] - ty;
    insert_in_grid(static_cast<int>(k), m.x0[i] + build_x_[k], m.y0[i] + build_y_[k]);
  }
  admitted_nodes_ = ns;
  // In the frame every node lies within m / 2 of its reference (the drift check ran first), and
  // until the next build it moves at most m / 2 on the other side of it: an old point moves at
  // most m from now, a new one m / 2 (the frame's translation moves every point alike and
  // changes no distance). A new edge may have old ends (a crack tip, a block with another
  // surface edge): with an old node its pair can close by m + m = 2 m. A new node with any
  // edge: m / 2 + m. Pairs farther apart than that now cannot touch before the next build
  // (docs/fracture.md "Broad phase"). Grid boxes are widened by m / 2, the drift.
  const double edge_radius = 2.0 * margin_, node_radius = 1.5 * margin_, slack = 0.5 * margin_;
  // A surface edge within the radius of a new node has an end within radius + L / 2 of it.
  // Assumed: no edge is stretched beyond 1.5 times the mesh's longest edge (L <= 1.5 max_edge_).
  const double reach = node_radius + 0.75 * max_edge_ + slack;
  // The queries (new edges, then new nodes) in parallel, each thread listing the pairs in reach;
  // then, in (node, edge) order, the pairs not listed yet join: the same list for any thread
  // count.
  const int num_new_edges = static_cast<int>(new_edges_.size());
  const int queries = num_new_edges + static_cast<int>(ns - first_new);
  const int threads = queries > kParallelQueries ? settings_.num_threads : 1;
  std::vector<std::vector<Candidate>> found(threads);
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    std::vector<Candidate>& mine = found[omp_get_thread_num()];
    auto consider = [&](int i, int be, double radius) {
      if (edge_is_surface_[be] && pair_within(i, be, radius, ux, uy)) mine.push_back({i, be, {}});
    };
#pragma omp for schedule(static)
    for (int q = 0; q < queries; ++q) {
      if (q < num_new_edges) {
        const int be = new_edges_[q];
        const int b = be / 3, j = be % 3;
        const int n0 = 3 * b + j, n1 = 3 * b + (j + 1) % 3;
        const double x0 = m.x0[n0] + ux[n0] - tx, y0 = m.y0[n0] + uy[n0] - ty;
        const double x1 = m.x0[n1] + ux[n1] - tx, y1 = m.y0[n1] + uy[n1] - ty;
        const double r = edge_radius + slack;
        // A node within edge_radius of the edge now lies within r of it at its grid position.
        const double pretest2 = r * r * (1.0 + kPretestSlack);
        const SegmentDistance segment(x0, y0, x1, y1);
        const BlockVertices own(m, b);
        for_nodes_in_box(std::min(x0, x1) - r, std::min(y0, y1) - r, std::max(x0, x1) + r,
                         std::max(y0, y1) + r, [&](int k, double gx, double gy, int vertex) {
                           if (own.has(vertex) || !(segment.squared(gx, gy) < pretest2)) return;
                           consider(surface_nodes_[k], be, edge_radius);
                         });
        continue;
      }
      const int i = surface_nodes_[first_new + (q - num_new_edges)];
      const double x = m.x0[i] + ux[i] - tx, y = m.y0[i] + uy[i] - ty;
      const double pretest2 = reach * reach * (1.0 + kPretestSlack);
      for_nodes_in_box(
          x - reach, y - reach, x + reach, y + reach, [&](int p, double gx, double gy, int) {
            // The box's corners are out of reach: the end lies within reach - m / 2 of i now, so
            // within reach at its grid position.
            const double dx = gx - x, dy = gy - y;
            if (!(dx * dx + dy * dy <= pretest2)) return;
            const int end = surface_nodes_[p], b = end / 3, j = end % 3;
            consider(i, 3 * b + j, node_radius);            // the block edge that starts at `end`
            consider(i, 3 * b + (j + 2) % 3, node_radius);  // the one that ends there
          });
    }
  }
  std::vector<Candidate> added;
  for (const auto& list : found) added.insert(added.end(), list.begin(), list.end());
  std::sort(added.begin(), added.end(), [nn](const Candidate& l, const Candidate& r) {
    return key(l.node, l.block_edge, nn) < key(r.node, r.block_edge, nn);
  });
  new_edges_.clear();
  for (const Candidate& c : added) {
    // Found twice (from both ends, or by an edge and a node query), or listed already.
    if (candidate_keys_.insert(key(c.node, c.block_edge, nn)).second) candidates_.push_back(c);
  }
}

bool ContactSystem::penetrates_through(int node, int block_edge, const double* ux,
                                       const double* uy) const {
  // The node must lie inside the edge's block (on or behind all three edges), and this edge
  // must be the block's surface edge it is least deep behind (ties: the lowest local index):
  // a node at a corner of two faces is pushed out through one, never into the other.
  const Model& m = model_;
  const int b = block_edge / 3;
  const double x = m.x0[node] + ux[node], y = m.y0[node] + uy[node];
  double best = -std::numeric_limits<double>::infinity();
  int best_edge = -1;
  for (int j = 0; j < 3; ++j) {
    const int n0 = 3 * b + j, n1 = 3 * b + (j + 1) % 3;
    const double x0 = m.x0[n0] + ux[n0], y0 = m.y0[n0] + uy[n0];
    const double ex = m.x0[n1] + ux[n1] - x0, ey = m.y0[n1] + uy[n1] - y0;
    // Outward normal times the edge length: (e_y, -e_x); depth scaled by 1 / L below.
    const double len = std::sqrt(ex * ex + ey * ey);
    const double g = ((x - x0) * ey - (y - y0) * ex) / len;
    if (g > 0.0) return false;  // outside the block
    if (edge_is_surface_[n0] && g > best) {
      best = g;
      best_edge = n0;
    }
  }
  return best_edge == block_edge;
}

double ContactSystem::distance_to_block(int node, int block, const double* ux,
                                        const double* uy) const {
  const Model& m = model_;
  const double x = m.x0[node] + ux[node], y = m.y0[node] + uy[node];
  double nearest2 = std::numeric_limits<double>::infinity();
  bool positive = false, negative = false;
  for (int j = 0; j < 3; ++j) {
    const int n0 = 3 * block + j, n1 = 3 * block + (j + 1) % 3;
    const double x0 = m.x0[n0] + ux[n0], y0 = m.y0[n0] + uy[n0];
    const double ex = m.x0[n1] + ux[n1] - x0, ey = m.y0[n1] + uy[n1] - y0;
    const double px = x - x0, py = y - y0;
    const double cross = ex * py - ey * px;
    positive = positive || cross > 0.0;
    negative = negative || cross < 0.0;
    const double len2 = ex * ex + ey * ey;
    const double s = len2 > 0.0 ? std::clamp((px * ex + py * ey) / len2, 0.0, 1.0) : 0.0;
    const double dx = px - s * ex, dy = py - s * ey;
    nearest2 = std::min(nearest2, dx * dx + dy * dy);
  }
  if (!(positive && negative)) return 0.0;  // on the same side of all three: inside or on
  return std::sqrt(nearest2);
}

// Inlined: four calls per active broken pair and three per face contact, every step.
__attribute__((always_inline)) inline void ContactSystem::add_force(int node, double fx, double fy,
                                                                    double* ax, double* ay,
                                                                    std::vector<int>* touched) {
  if (!touched_flag_[node]) {
    touched_flag_[node] = 1;
    touched->push_back(node);
  }
  ax[node] += fx;
  ay[node] += fy;
}

double ContactSystem::forces(const float* weight, const double* ux, const double* uy,
                             const double* vx, const double* vy, double dt, int step,
                             double max_node_step_m, double* fx, double* fy,
                             std::vector<int>* touched) {
  const Model& m = model_;
  for (const int i : *touched) touched_flag_[i] = 0;
  touched->clear();
  double friction = 0.0, stored = 0.0;
  int active = 0;
  const double mu = settings_.friction_coefficient;

  // 1. Broken pairs: each pair's force in parallel (a pair writes only its own entry), then
  // gathered serially in the pairs' order.
  const int num_pairs = static_cast<int>(pair_geometry_.size());
  PairGeometry* __restrict geometry = pair_geometry_.data();
  const PairStiffness* __restrict stiffness = pair_stiffness_.data();
  PairResult* __restrict result = pair_result_.data();
  std::uint8_t* __restrict flag = pair_flag_.data();
#pragma omp parallel for num_threads(settings_.num_threads) schedule(static) if (num_pairs > 2048)
  for (int q = 0; q < num_pairs; ++q) {
    PairGeometry& p = geometry[q];
    flag[q] = pair_idle;
    const double w0 = p.w0, w1 = 1.0 - w0;
    const double dx = w0 * (ux[p.b0] - ux[p.a0]) + w1 * (ux[p.b1] - ux[p.a1]);
    const double dy = w0 * (uy[p.b0] - uy[p.a0]) + w1 * (uy[p.b1] - uy[p.a1]);
    const double nx = p.nx, ny = p.ny;
    const double gn = dx * nx + dy * ny;
    ContactPairState& st = p.state;
    // Open with its friction account closed: contact_force would return 0 and leave the state
    // as it is, so the velocities are not read.
    if (gn >= 0.0 && st.stick_slip_m == 0.0 && st.tangential_N == 0.0 && st.stick_energy_J == 0.0) {
      continue;
    }
    const double rvx = w0 * (vx[p.b0] - vx[p.a0]) + w1 * (vx[p.b1] - vx[p.a1]);
    const double rvy = w0 * (vy[p.b0] - vy[p.a0]) + w1 * (vy[p.b1] - vy[p.a1]);
    const double ds = dt * (-rvx * ny + rvy * nx);
    PairResult& res = result[q];
    if (gn >= 0.0) {
      // Open: contact_force closes the friction account of a pair that touched (contact.h).
      res.friction_J = contact_force_inline(ContactLaw{}, gn, ds, &st).step_dissipated_J;
      flag[q] = pair_friction_only;
      continue;
    }
    const PairStiffness& k = stiffness[q];
    const double lost = 1.0 - static_cast<double>(weight[k.spring]);
    const ContactLaw law{lost * k.kn, lost * k.ks, mu};
    if (!(law.shear_stiffness_N_m > 0.0)) continue;
    const ContactForce f = contact_force_inline(law, gn, ds, &st);
    flag[q] = pair_active;
    res.friction_J = f.step_dissipated_J;
    res.stored_J = 0.5 * law.normal_stiffness_N_m * gn * gn +
                   0.5 * law.shear_stiffness_N_m * st.stick_slip_m * st.stick_slip_m;
    // Force on b's point: normal along n, tangential along t = (-n_y, n_x).
    res.fx = f.normal_N * nx - f.tangential_N * ny;
    res.fy = f.normal_N * ny + f.tangential_N * nx;
  }
  // Gathered in the pairs' order; idle pairs add nothing (their friction is 0).
  for (int q = 0; q < num_pairs; ++q) {
    if (flag[q] == pair_idle) continue;
    const PairResult& res = result[q];
    friction += res.friction_J;  // also of pairs that just opened
    if (flag[q] != pair_active) continue;
    const PairGeometry& p = geometry[q];
    stored += res.stored_J;
    ++active;
    const double Fx = res.fx, Fy = res.fy;
    const double w0 = p.w0, w1 = 1.0 - w0;
    add_force(p.b0, w0 * Fx, w0 * Fy, fx, fy, touched);
    add_force(p.b1, w1 * Fx, w1 * Fy, fx, fy, touched);
    add_force(p.a0, -w0 * Fx, -w0 * Fy, fx, fy, touched);
    add_force(p.a1, -w1 * Fx, -w1 * Fy, fx, fy, touched);
  }

  // 2. Faces: node-to-edge.
  if (settings_.faces) {
    bool rebuild = last_build_ < 0;
    drift_bound_ += max_node_step_m;
    if (!rebuild && !(drift_bound_ <= 0.5 * margin_)) {
      // The bound could pass m / 2: measure the drift, in the frame that moves with the middle
      // of the nodes' displacements since they joined (per component), so that a translation of
      // the whole specimen (in the SHPB it moves with the bars) does not count.
      const int admitted = static_cast<int>(admitted_nodes_);
      double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x,
             hi_y = -lo_x;
      for (int k = 0; k < admitted; ++k) {
        const int i = surface_nodes_[k];
        const double dx = ux[i] - build_x_[k], dy = uy[i] - build_y_[k];
        lo_x = std::min(lo_x, dx);
        hi_x = std::max(hi_x, dx);
        lo_y = std::min(lo_y, dy);
        hi_y = std::max(hi_y, dy);
      }
      const double tx = admitted > 0 ? 0.5 * (lo_x + hi_x) : frame_x_m_;
      const double ty = admitted > 0 ? 0.5 * (lo_y + hi_y) : frame_y_m_;
      double largest2 = 0.0;
      for (int k = 0; k < admitted; ++k) {
        const int i = surface_nodes_[k];
        const double ddx = ux[i] - build_x_[k] - tx, ddy = uy[i] - build_y_[k] - ty;
        largest2 = std::max(largest2, ddx * ddx + ddy * ddy);
      }
      drift_bound_ = std::sqrt(largest2);
      rebuild = !(drift_bound_ <= 0.5 * margin_);
      frame_x_m_ = tx;
      frame_y_m_ = ty;
    }
    // A build that found no surface node made no grid: build again rather than admit.
    if (rebuild || cell_head_.empty()) {
      build(ux, uy, step);
      drift_bound_ = 0.0;
    } else {
      admit_new_surface(ux, uy);
    }
    // Sleeping pairs (Candidate::wake_travel_m): a point of the block's triangle is a convex
    // combination of its nodes, so with every node moving at most the bound B per step the
    // distance from a node to the triangle falls by at most 2 B per step.
    // Margins: 1 nm on the distance, far above the rounding of the inside test (about 1e-19 m
    // over the sine of a block's smallest angle: 1e-10 rad would still be covered) and far below
    // a step's motion (um); a relative 1e-9 on the running sum, above the rounding its additions
    // accumulate over 1e6 steps between builds.
    const double sleep_tolerance_m = 1e-9, travel_slack = 1e-9;
    if (std::isfinite(max_node_step_m)) {
      travel_m_ += max_node_step_m;
    } else {
      for (Candidate& c : candidates_) c.wake_travel_m = 0.0;
    }
    for (Candidate& c : candidates_) {
      if (travel_m_ * (1.0 + travel_slack) < c.wake_travel_m) continue;
      const int i = c.node, be = c.block_edge;
      const int b = be / 3, j = be % 3;
      const int n0 = 3 * b + j, n1 = 3 * b + (j + 1) % 3;
      const double x0 = m.x0[n0] + ux[n0], y0 = m.y0[n0] + uy[n0];
      const double ex = m.x0[n1] + ux[n1] - x0, ey = m.y0[n1] + uy[n1] - y0;
      const double len = std::sqrt(ex * ex + ey * ey);
      const double tx = ex / len, ty = ey / len;
      const double nx = ty, ny = -tx;  // outward normal of a counter-clockwise block
      const double px = m.x0[i] + ux[i] - x0, py = m.y0[i] + uy[i] - y0;
      const double xi = (px * tx + py * ty) / len;
      const double gn = px * nx + py * ny;
      if (gn >= 0.0 || xi < 0.0 || xi >= 1.0 || !penetrates_through(i, be, ux, uy)) {
        if (c.state.tangential_N != 0.0 || c.state.stick_energy_J != 0.0) {
          // It touched at the last step: close its friction account (contact.h), with the slip
          // increment at the nearest point of the edge.
          const double xc = std::clamp(xi, 0.0, 1.0);
          const double rvx = vx[i] - ((1.0 - xc) * vx[n0] + xc * vx[n1]);
          const double rvy = vy[i] - ((1.0 - xc) * vy[n0] + xc * vy[n1]);
          friction += contact_force_inline(ContactLaw{}, 1.0, dt * (rvx * tx + rvy * ty), &c.state)
                          .step_dissipated_J;
        }
        c.state.stick_slip_m = 0.0;
        if (std::isfinite(max_node_step_m)) {
          const double d = distance_to_block(i, b, ux, uy) - sleep_tolerance_m;
          if (d > 0.0) c.wake_travel_m = travel_m_ + 0.5 * d;
        }
        continue;
      }
      const double rvx = vx[i] - ((1.0 - xi) * vx[n0] + xi * vx[n1]);
      const double rvy = vy[i] - ((1.0 - xi) * vy[n0] + xi * vy[n1]);
      const double ds = dt * (rvx * tx + rvy * ty);
      const ContactLaw law{edge_k_n_[be], edge_k_t_[be], mu};
      const ContactForce f = contact_force_inline(law, gn, ds, &c.state);
      friction += f.step_dissipated_J;
      stored += 0.5 * law.normal_stiffness_N_m * gn * gn +
                0.5 * law.shear_stiffness_N_m * c.state.stick_slip_m * c.state.stick_slip_m;
      ++active;
      const double Fx = f.normal_N * nx + f.tangential_N * tx;
      const double Fy = f.normal_N * ny + f.tangential_N * ty;
      add_force(i, Fx, Fy, fx, fy, touched);
      add_force(n0, -(1.0 - xi) * Fx, -(1.0 - xi) * Fy, fx, fy, touched);
      add_force(n1, -xi * Fx, -xi * Fy, fx, fy, touched);
    }
  }
  stored_J_ = stored;
  active_ = active;
  return friction;
}

}  // namespace kolsky::solver::detail
