// The shared-nodes mode of InterfaceModel (interface_model.h, docs/solver.md "Shared nodes"):
// (1) every block computes its CST forces at u_n on its own copies, with the crack interfaces'
// forces per block edge; (2) platen and contact forces join their copies; (3) per group
// F = sum f_copy, one velocity update written to every copy, u in place.
#include <omp.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "crack_interfaces.h"
#include "edge_copies.h"
#include "interface_model.h"
#include "kernel.h"

namespace kolsky::solver::detail {
namespace {

// The blocks' own CST forces at u_n on their node copies (and the block stresses when
// `stress` is given), plus the crack interfaces' forces per block edge when `edge_forces` holds
// any (CrackInterfaces::edge_forces(); all nullptr: none). Block-local: no neighbour is read.
void shared_block_forces(const KernelView& kernel, const double* ux, const double* uy, int nb,
                         int threads, double* fx, double* fy, double* stress,
                         const CrackInterfaces::EdgeForces& edge_forces) {
  if (edge_forces.entry == nullptr || kernel.corotational) {
    // One block at a time (the co-rotational form has no two-lane pair).
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int b = 0; b < nb; ++b) {
      block_forces_cst(kernel, ux, uy, b, fx + 3 * b, fy + 3 * b,
                       stress != nullptr ? stress + 3 * b : nullptr);
      if (edge_forces.entry != nullptr && edge_forces.block_has_record[b]) {
        add_block_edge_forces(edge_forces, b, fx + 3 * b, fy + 3 * b);
      }
    }
    return;
  }
  // Per thread by value: the stores to the forces cannot alias its scalars. Blocks in pairs
  // (block_forces_cst_pair(): the same bits), the last one alone when nb is odd.
  const KernelView k = kernel;
  const int pairs = nb / 2;
#pragma omp parallel for num_threads(threads) schedule(static) firstprivate(k)
  for (int q = 0; q < pairs; ++q) {
    const int b = 2 * q;
    double* bfx = fx + 3 * b;
    double* bfy = fy + 3 * b;
    block_forces_cst_pair(k, ux, uy, b, bfx, bfy, stress != nullptr ? stress + 3 * b : nullptr);
    if (edge_forces.block_has_record[b]) add_block_edge_forces(edge_forces, b, bfx, bfy);
    if (edge_forces.block_has_record[b + 1]) {
      add_block_edge_forces(edge_forces, b + 1, bfx + 3, bfy + 3);
    }
  }
  if (nb % 2 == 1) {
    const int b = nb - 1;
    block_forces_cst(k, ux, uy, b, fx + 3 * b, fy + 3 * b,
                     stress != nullptr ? stress + 3 * b : nullptr);
    if (edge_forces.block_has_record[b]) {
      add_block_edge_forces(edge_forces, b, fx + 3 * b, fy + 3 * b);
    }
  }
}

// Per group F = sum of its copies' forces, M = sum of their masses, one central-difference
// velocity update, written to every copy (gather: each group is read and written by one
// thread, so the result does not depend on the thread count). Displacements and velocities in
// place.
void step_groups(const NodeGroups& groups, const double* __restrict fx, const double* __restrict fy,
                 const StepConstants& c, int threads, State* s) {
  assert(s->in_place);
  double* __restrict ux = s->ux.data();
  double* __restrict uy = s->uy.data();
  double* __restrict vx = s->vx.data();
  double* __restrict vy = s->vy.data();
  // Locals: the stores to u and v cannot alias them, so they stay in registers.
  const double c_old = c.c_old, c_force = c.c_force, dt = c.dt, alpha = c.alpha;
  const double force_ax = c.c_force * c.ax, force_ay = c.c_force * c.ay;
  double vmax = 0.0, dissipation = 0.0;
  int nonfinite = 0;
  const int nv = groups.num_vertices();
  const int* __restrict vstart = groups.vertex_start.data();
  const int* __restrict order = groups.order.data();
  const int* __restrict group_end = groups.group_end.data();
  const double* __restrict inv_mass = groups.group_inv_mass.data();
  const double* __restrict mass = groups.group_mass.data();
#pragma omp parallel num_threads(threads) reduction(max : vmax) reduction(+ : dissipation, nonfinite)
  {
    // Thread t takes the groups of the t-th of nt equal vertex ranges, as one run of positions.
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const int p_end = vstart[static_cast<std::int64_t>(nv) * (t + 1) / nt];
    for (int p = vstart[static_cast<std::int64_t>(nv) * t / nt], q; p < p_end; p = q) {
      q = group_end[p];
      // The first copy outside the loop: a group of one (most, once the disc has cracked)
      // runs no loop.
      double sx = 0.0 + fx[order[p]], sy = 0.0 + fy[order[p]];
      for (int k = p + 1; k < q; ++k) {
        sx += fx[order[k]];
        sy += fy[order[k]];
      }
      const int n0 = order[p];
      const double im = inv_mass[p];
      const double ovx = vx[n0], ovy = vy[n0];
      const double nvx = c_old * ovx + c_force * im * sx + force_ax;
      const double nvy = c_old * ovy + c_force * im * sy + force_ay;
      if (alpha > 0.0) {
        const double mx = 0.5 * (nvx + ovx), my = 0.5 * (nvy + ovy);
        dissipation += alpha * (mx * mx + my * my) * mass[p] * dt;
      }
      vx[n0] = nvx;
      vy[n0] = nvy;
      ux[n0] += dt * nvx;
      uy[n0] += dt * nvy;
      for (int k = p + 1; k < q; ++k) {
        const int n = order[k];
        vx[n] = nvx;
        vy[n] = nvy;
        ux[n] += dt * nvx;
        uy[n] += dt * nvy;
      }
      const double speed = std::max(std::abs(nvx), std::abs(nvy));
      vmax = std::max(vmax, speed);
      nonfinite += std::isfinite(speed) ? 0 : 1;
    }
  }
  s->vmax = nonfinite > 0 ? std::numeric_limits<double>::quiet_NaN() : vmax;
  s->dissipation_J = dissipation;
}

class SharedNodesModel final : public InterfaceModel {
 public:
  SharedNodesModel(const Model& model, const SimulationOptions& options)
      : InterfaceModel(model, options), kernel_(model), groups_(model, fracture_.intact.data()) {
    kernel_.corotational = options.corotational_blocks;
    node_fx_.assign(model.num_nodes(), 0.0);
    node_fy_.assign(model.num_nodes(), 0.0);
    if (options.fracture) {
      block_stress_.assign(3 * static_cast<std::size_t>(model.num_blocks), 0.0);
      strength_bound_.emplace(*options.fracture);
      // Split interfaces soften as extrinsic cohesive springs (with fracture energies) and
      // are contact pairs, at the contact penalty (crack_interfaces.h).
      CrackInterfaceSettings settings;
      settings.stiffness_scale = options.shared_nodes.contact_penalty / model.spring_penalty;
      settings.contact = options.contact.broken_pairs;
      settings.friction_coefficient = friction_coefficient(options);
      settings.num_threads = options.num_threads;
      interfaces_ = std::make_unique<CrackInterfaces>(model, *options.fracture, settings);
    }
  }

  StableStep stable_step() const override { return shared_nodes_stable_step(model_, options_); }
  void start(State* s) override {
    unify_group_velocities(groups_, model_, s->vx.data(), s->vy.data());
  }

  // The crack interfaces' forces at u_n, then the block forces (and stresses) at u_n with
  // them: they do not depend on the grouping, and the breaking check needs the stresses. An
  // interface split afterwards starts with coincident copies: no force this step.
  void internal_forces(State* s) override {
    if (interfaces_) {
      s->friction_J += interfaces_->compute_forces(s->t, s->ux.data(), s->uy.data(), s->vx.data(),
                                                   s->vy.data(), s->dt, &fracture_);
    }
    shared_block_forces(kernel_, s->ux.data(), s->uy.data(), model_.num_blocks,
                        options_.num_threads, node_fx_.data(), node_fy_.data(),
                        options_.fracture ? block_stress_.data() : nullptr,
                        interfaces_ ? interfaces_->edge_forces()
                                    : CrackInterfaces::EdgeForces{nullptr, nullptr, nullptr});
  }

  void break_interfaces(State* s, ContactStep* contact, std::vector<CrackEvent>* cracks) override {
    assert(options_.fracture && interfaces_);
    const std::size_t before = cracks->size();
    const std::vector<int> broken =
        break_shared_edges(model_, *options_.fracture, *strength_bound_, s->t, block_stress_.data(),
                           &fracture_, &break_scratch_, cracks, options_.num_threads);
    for (const int e : broken) {
      const EdgeCopies copies = edge_copies(model_, e);
      groups_.regroup_vertex(model_.vertex[copies.a0], fracture_.intact.data());
      groups_.regroup_vertex(model_.vertex[copies.a1], fracture_.intact.data());
    }
    for (std::size_t k = before; k < cracks->size(); ++k) {
      // The copies coincide at the split: the new interface holds no energy.
      interfaces_->start((*cracks)[k], &fracture_);
      if (contact != nullptr) contact->system().add_surface_edge((*cracks)[k].spring / 2);
    }
  }

  void update(State* s, const StepConstants& c) override {
    for (const auto* nodes : {&model_.incident_contact_nodes, &model_.transmitted_contact_nodes}) {
      for (const int i : *nodes) {
        node_fx_[i] += s->platen_fx[i];
        s->platen_fx[i] = 0.0;
      }
    }
    for (const int i : s->touched) {
      node_fx_[i] += s->contact_fx[i];
      node_fy_[i] += s->contact_fy[i];
      s->contact_fx[i] = 0.0;
      s->contact_fy[i] = 0.0;
    }
    step_groups(groups_, node_fx_.data(), node_fy_.data(), c, options_.num_threads, s);
  }

  // Intact interfaces have exactly zero gaps: only cohesive springs hold energy.
  double spring_energy_J(const State& s) const override {
    return interfaces_ ? interfaces_->stored_J(s.ux.data(), s.uy.data(), fracture_) : 0.0;
  }
  double contact_energy_J() const override {
    return interfaces_ ? interfaces_->contact_stored_J() : 0.0;
  }
  // The product form 1/2 m v_{n-1/2} . v_{n+1/2}: with the strain energy at u_n it is the
  // energy central differences conserve exactly (linear, undamped). The mean-velocity form
  // differs from it by about (omega dt)^2 / 4 of a mode's energy, which at the shared-nodes
  // step (0.4 h / c) is percent-sized for the mesh's low modes.
  double kinetic_energy_J(const State& s, const std::vector<double>& vx_old,
                          const std::vector<double>& vy_old) const override {
    double kinetic = 0.0;
    for (int i = 0; i < s.num_nodes(); ++i) {
      kinetic += 0.5 * model_.node_mass[i / 3] * (s.vx[i] * vx_old[i] + s.vy[i] * vy_old[i]);
    }
    return kinetic;
  }
  const NodeGroups* groups() const override { return &groups_; }

 private:
  KernelView kernel_;
  NodeGroups groups_;
  std::vector<double> node_fx_, node_fy_;  // block (and interface) forces per copy at u_n
  std::vector<double> block_stress_;       // xx, yy, xy per block at u_n, with fracture
  std::optional<ShearStrengthBound> strength_bound_;
  BreakScratch break_scratch_;
  std::unique_ptr<CrackInterfaces> interfaces_;
};

}  // namespace

std::unique_ptr<InterfaceModel> make_shared_nodes_model(const Model& model,
                                                        const SimulationOptions& options) {
  return std::make_unique<SharedNodesModel>(model, options);
}

}  // namespace kolsky::solver::detail
