#pragma once
// Contact in the explicit loop (docs/fracture.md "Contact in the loop"):
//   1. broken-pair contact (springs mode; in the shared-nodes mode the crack interfaces of
//      crack_interfaces.h carry it): every semi-spring whose weight w < 1 (broken, or softening)
//      acts at its two coincident points as a penalty contact in compression only with Coulomb
//      friction (contact.h), with the stiffness the spring lost, (1 - w) K_n normal and
//      (1 - w) K_s tangential. In compression a broken spring is therefore exactly as stiff
//      as the intact one, and the stable step of the intact mesh still holds.
//   2. face contact: node-to-edge penalty between faces never joined (boundary edges: flaw
//      faces, outline) and edges whose springs broke, compression only, same friction. Broad
//      phase on a uniform grid of the surface nodes at their reference positions (the position
//      at the last full build, or when the node became surface). Candidates are (node, edge)
//      pairs closer than the margin m at a full build, and pairs with a new surface node or
//      edge closer than 2 m (new edge) or 3 m / 2 (new node) when it became surface (admitted
//      the step it appears). A full
//      build happens when some surface node has moved more than m / 2 from its reference. Then
//      no pair outside the list can touch before the next build (docs/fracture.md "Broad
//      phase" gives the bound).
// Deterministic: forces are computed pair by pair (broken pairs in parallel, each pair writing
// only its own entry) and accumulated serially in a fixed order, so the result does not depend
// on the thread count.
#include <cstdint>
#include <unordered_set>
#include <utility>
#include <vector>

#include "kolsky/solver/contact.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

struct ContactSettings {
  double friction_coefficient = 0.0;
  bool broken_pairs = true;
  bool faces = true;
  // Node-to-edge stiffness: fraction * P * M * t * L^2 / (4 A) for an edge of length L of a
  // block of area A (half a semi-spring of that edge when fraction = 1 / 2).
  double face_penalty_fraction = 0.5;
  double margin_fraction = 0.35;  // search margin, fraction of the mean surface edge length
  // Threads of the broken-pair pass (forces per pair in parallel, gathered serially in the
  // pairs' order: the result does not depend on it).
  int num_threads = 1;
};

class ContactSystem {
 public:
  ContactSystem(const Model& model, const ContactSettings& settings);

  // The model must outlive the system.
  // A semi-spring's weight dropped below 1 (first time): it becomes a contact pair. Returns
  // the elastic energy the contact pair holds at once at (ux, uy) (normal penalty in
  // compression plus the stick spring, its slip clamped at the Coulomb limit), which the
  // caller must not count as dissipated.
  double add_broken_spring(int spring, float weight, const double* ux, const double* uy);
  // An edge has a broken spring: its two block edges are surface from the next build.
  void add_surface_edge(int edge);

  // Contact forces at u_n. v holds v_{n-1/2} (slip increments dt * relative velocity).
  // `max_node_step_m` bounds how far any node has moved since the previous call (infinity
  // when unknown): the drift check of the broad phase runs only when the bounds summed since
  // the last check could exceed m / 2. Adds the forces to (fx, fy) (zero outside `touched`),
  // lists the nodes it touched (each once) and returns the frictional work of this increment.
  double forces(const float* weight, const double* ux, const double* uy, const double* vx,
                const double* vy, double dt, int step, double max_node_step_m, double* fx,
                double* fy, std::vector<int>* touched);

  // Elastic energy held by the contacts (penalty plus stick springs) after the last forces().
  double stored_J() const { return stored_J_; }
  int builds() const { return builds_; }
  // The face-contact candidates as (node, block edge), in the list's order (for tests).
  std::vector<std::pair<int, int>> candidate_pairs() const {
    std::vector<std::pair<int, int>> out;
    for (const Candidate& c : candidates_) out.emplace_back(c.node, c.block_edge);
    return out;
  }
  int active_pairs() const { return active_; }

 private:
  struct Candidate {
    int node;
    int block_edge;  // 3 block + local edge
    ContactPairState state;
    // Asleep while travel_ < wake_travel_m: the node was outside its block's triangle at some
    // distance d with the pair's account closed, and every node moves at most the step bound
    // per step, so the distance cannot reach 0 before travel_ has grown by d / 2 (the pair
    // would be skipped with the same result).
    double wake_travel_m = 0.0;
  };
  static std::int64_t key(int node, int block_edge, std::int64_t num_nodes) {
    return static_cast<std::int64_t>(node) * num_nodes + block_edge;
  }
  // Full build: the grid from every surface node's current position (its new reference) and
  // the candidates within the margin, sorted by (node, edge), stick states carried over.
  void build(const double* ux, const double* uy, int step);
  // Surface nodes and edges added since the last build or admission: their pairs within
  // 2 m (new edge) or 3 m / 2 (new node) join the list (sorted among themselves, after the
  // others).
  void admit_new_surface(const double* ux, const double* uy);
  // Adds surface node k at grid position (x, y) (in the frame) to its cell's list of admitted
  // nodes.
  void insert_in_grid(int k, double x, double y);
  // Calls f(k, x, y, vertex) for every surface node k whose grid cell meets [x0, x1] x [y0, y1],
  // with (x, y) its grid position (within the drift bound, m / 2, of where it is in the frame)
  // and vertex its Model::vertex.
  template <typename F>
  void for_nodes_in_box(double x0, double y0, double x1, double y1, F f) const;
  // Node i and block edge be qualify as a pair (not the edge's own block, not a copy of one of
  // its block's three vertices) and lie closer than `radius` at (ux, uy).
  bool pair_within(int i, int be, double radius, const double* ux, const double* uy) const;
  bool penetrates_through(int node, int block_edge, const double* ux, const double* uy) const;
  // Distance from the node to the triangle of the block's three nodes (their convex hull, in
  // either orientation): 0 on or inside it.
  double distance_to_block(int node, int block, const double* ux, const double* uy) const;
  void add_force(int node, double fx, double fy, double* ax, double* ay, std::vector<int>* touched);
  // Below this many box queries a build or an admission runs on one thread.
  static constexpr int kParallelQueries = 64;

  const Model& model_;
  ContactSettings settings_;
  double penalty_ = 0.0;
  // A broken pair in the compact list (in order of breaking), split by use: what every step
  // reads (copies, weight of the first vertex, normal, stick state: 64 bytes), what a
  // closed pair reads too (spring, K_n, K_s), and the results of the parallel pass, which the
  // serial gather reads only where `pair_flag_` says so.
  struct PairGeometry {
    int a0, a1, b0, b1;  // a0 / b0 at the edge's first vertex, a1 / b1 at the second
    double w0;           // weight of the semi-spring point on the first vertex (1 - w0: second)
    double nx, ny;       // unit normal out of block a
    ContactPairState state;
  };
  struct PairStiffness {
    int spring;
    double kn, ks;  // the model's K_n, K_s of the spring (N/m)
  };
  struct PairResult {
    double fx, fy, friction_J, stored_J;
  };
  enum PairFlag : std::uint8_t { pair_idle = 0, pair_friction_only = 1, pair_active = 2 };
  std::vector<PairGeometry> pair_geometry_;
  std::vector<PairStiffness> pair_stiffness_;
  std::vector<PairResult> pair_result_;
  std::vector<std::uint8_t> pair_flag_;
  std::vector<std::uint8_t> edge_is_surface_;  // per block edge
  std::vector<int> surface_edges_;             // block edges 3 b + j
  std::vector<int> surface_nodes_;             // their nodes, index k
  std::vector<std::uint8_t> node_is_surface_;  // per node
  std::vector<double> build_x_, build_y_;      // per k: displacement at the reference (frame)
  std::vector<Candidate> candidates_;          // build's sorted by key, then admissions
  std::unordered_set<std::int64_t> candidate_keys_;
  std::vector<double> edge_k_n_, edge_k_t_;  // per block edge: face penalty stiffness
  std::vector<std::uint8_t> touched_flag_;   // per node
  // Grid over the reference positions. The nodes of the last build by cell (cell_start_ per
  // cell into cell_nodes_, each with its position: a query rejects most of them without
  // loading a node), and the nodes admitted since in a list per cell (cell_head_ per cell,
  // node_next_ per k, -1 ends; their positions in admitted_x_ / admitted_y_).
  struct GridNode {
    double x, y;
    int k;
    int vertex;  // Model::vertex of the node (in the padding: still 24 bytes)
  };
  double grid_x0_ = 0.0, grid_y0_ = 0.0, cell_ = 1.0;
  int grid_nx_ = 0, grid_ny_ = 0;
  std::vector<int> cell_start_;
  std::vector<GridNode> cell_nodes_;
  std::vector<int> cell_head_, node_next_;
  std::vector<double> admitted_x_, admitted_y_;
  std::vector<int> admitted_vertex_;
  std::vector<int> new_edges_;      // surface edges not yet admitted
  std::size_t admitted_nodes_ = 0;  // surface_nodes_[k] for k >= this: not in the grid yet
  double margin_ = 0.0;
  // The grid's frame: its translation since the last build (set at each drift measurement).
  // build_x_ / build_y_ and the grid positions are where a node joined less the frame's
  // translation then, and a node's drift is u - frame - build (docs/fracture.md "Broad phase").
  double frame_x_m_ = 0.0, frame_y_m_ = 0.0;
  // Bound on the largest drift of a surface node from its reference, in the frame.
  double drift_bound_ = 0.0;
  double travel_m_ = 0.0;  // sum of the finite per-step bounds given since the last build
  double mean_edge_ = 0.0;
  double max_edge_ = 0.0;  // longest block edge of the reference mesh
  int last_build_ = -1;
  int builds_ = 0;
  int active_ = 0;
  double stored_J_ = 0.0;
};

}  // namespace kolsky::solver::detail
