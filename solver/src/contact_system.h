#pragma once
// Contact in the explicit loop (docs/fracture.md "Contact in the loop"):
//   1. broken-pair contact: every semi-spring whose weight w < 1 (broken, or softening) acts
//      at its two coincident points as a penalty contact in compression only with Coulomb
//      friction (contact.h), with the stiffness the spring lost, (1 - w) K_n normal and
//      (1 - w) K_s tangential. In compression a broken spring is therefore exactly as stiff
//      as the intact one, and the stable step of the intact mesh still holds.
//   2. face contact: node-to-edge penalty between faces never joined (boundary edges: flaw
//      faces, outline) and edges whose springs broke, compression only, same friction. Broad
//      phase on a uniform grid over the surface nodes and edges, rebuilt when a surface node
//      has moved more than half the search margin since the last build, or when new edges
//      became surface (at most every `rebuild_interval` steps); candidates are (node, edge)
//      pairs closer than the margin at the build, so no contact is missed between builds.
// Deterministic: forces are computed pair by pair (broken pairs in parallel, each pair writing
// only its own entry) and accumulated serially in a fixed order, so the result does not depend
// on the thread count.
#include <cstdint>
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
  double margin_fraction = 0.5;  // search margin, fraction of the mean surface edge length
  int rebuild_interval = 16;     // steps between builds forced by new surface edges
  // Factor on the broken-pair stiffness (1 - w) K: 1 in the springs mode; the shared-nodes
  // mode (simulate.h, IntactInterfaces) uses its own contact penalty over the model's.
  double pair_stiffness_scale = 1.0;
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

  // Contact forces at u_n. v holds v_{n-1/2} (slip increments dt * relative velocity). Adds
  // the forces to (fx, fy) (zero outside `touched`), lists the nodes it touched (each once)
  // and returns the frictional work of this increment.
  double forces(const float* weight, const double* ux, const double* uy, const double* vx,
                const double* vy, double dt, int step, double* fx, double* fy,
                std::vector<int>* touched);

  // Elastic energy held by the contacts (penalty plus stick springs) after the last forces().
  double stored_J() const { return stored_J_; }
  int builds() const { return builds_; }
  int active_pairs() const { return active_; }

 private:
  struct Candidate {
    std::int64_t key;  // node * (3 num_blocks) + block edge
    ContactPairState state;
  };
  void build(const double* ux, const double* uy, int step);
  bool penetrates_through(int node, int block_edge, const double* ux, const double* uy) const;
  void add_force(int node, double fx, double fy, double* ax, double* ay, std::vector<int>* touched);

  const Model& model_;
  ContactSettings settings_;
  double penalty_ = 0.0;
  // A broken pair in the compact list (in order of breaking): its copies and geometry, the
  // intact spring's K_n, K_s, its stick state, and the results of the parallel pass.
  struct Pair {
    int spring;
    int a0, a1, b0, b1;  // a0 / b0 at the edge's first vertex, a1 / b1 at the second
    double w0, w1;       // weights of the semi-spring point on the two vertices
    double nx, ny;       // unit normal out of block a
    double kn, ks;       // the model's K_n, K_s of the spring (N/m)
    ContactPairState state;
    double fx = 0.0, fy = 0.0, friction_J = 0.0, stored_J = 0.0;
    bool active = false;
  };
  std::vector<Pair> pairs_;
  std::vector<std::uint8_t> edge_is_surface_;  // per block edge
  std::vector<int> surface_edges_;             // block edges 3 b + j
  std::vector<int> surface_nodes_;             // their nodes
  std::vector<std::uint8_t> node_is_surface_;  // per node
  std::vector<double> build_x_, build_y_;      // surface node displacement at the build
  std::vector<Candidate> candidates_;          // sorted by key
  std::vector<double> edge_k_n_, edge_k_t_;    // per block edge: face penalty stiffness
  std::vector<std::uint8_t> touched_flag_;     // per node
  double margin_ = 0.0;
  double mean_edge_ = 0.0;
  bool pending_surface_ = false;
  int last_build_ = -1;
  int builds_ = 0;
  int active_ = 0;
  double stored_J_ = 0.0;
};

}  // namespace kolsky::solver::detail
