#include "kolsky/solver/simulate.h"

#include <omp.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <utility>

#include "contact_system.h"
#include "crack_interfaces.h"
#include "kernel.h"
#include "kinematic_platen.h"
#include "shared_nodes.h"

namespace kolsky::solver {
namespace {

std::string format_s(double seconds) {
  std::ostringstream out;
  out.precision(6);
  out << seconds << " s";
  return out.str();
}

// Linear interpolation of per-step samples v_k at t = k dt.
double at_time(const std::vector<double>& v, double dt, double t) {
  if (v.empty()) return 0.0;
  const double s = std::clamp(t / dt, 0.0, static_cast<double>(v.size() - 1));
  const auto k = static_cast<std::size_t>(std::floor(s));
  if (k + 1 >= v.size()) return v.back();
  const double w = s - static_cast<double>(k);
  return (1.0 - w) * v[k] + w * v[k + 1];
}

struct ContactSums {
  double force = 0.0;      // compressive, N
  double stiffness = 0.0;  // of the nodes in contact, N/m
  double kv = 0.0;         // sum of k * vx over the nodes in contact
  double energy = 0.0;     // J
};

// u_n and u_{n+1}: distinct arrays (step_blocks), or the same (step_groups: in place).
struct StepArrays {
  const double* ux;
  const double* uy;
  double* ux_next;
  double* uy_next;
  double* __restrict vx;
  double* __restrict vy;
  const double* __restrict inv_mass;
};

struct StepConstants {
  double c_old, c_force, dt, alpha;
  double ax, ay;  // body acceleration
};

// One central-difference step of every block: forces at u_n, v_{n+1/2}, u_{n+1} (Eqs. 9-10).
template <bool kAllIntact>
void step_blocks(const detail::KernelView& kernel, const float* intact, const StepArrays& a,
                 const StepConstants& c, int nb, int threads, double* vmax_out,
                 double* dissipation_out) {
  assert(a.ux_next != a.ux && a.uy_next != a.uy);
  const double* __restrict ux = a.ux;
  const double* __restrict uy = a.uy;
  double* __restrict ux_next = a.ux_next;
  double* __restrict uy_next = a.uy_next;
  double vmax = 0.0, dissipation = 0.0;
  int nonfinite = 0;
#pragma omp parallel for num_threads(threads) schedule(static) \
    reduction(max : vmax) reduction(+ : dissipation, nonfinite)
  for (int b = 0; b < nb; ++b) {
    double fx[3], fy[3];
    detail::block_forces<kAllIntact>(kernel, intact, ux, uy, b, fx, fy);
    const double im = a.inv_mass[b];
    for (int i = 0; i < 3; ++i) {
      const int node = 3 * b + i;
      const double ovx = a.vx[node], ovy = a.vy[node];
      const double nvx = c.c_old * ovx + c.c_force * im * fx[i] + c.c_force * c.ax;
      const double nvy = c.c_old * ovy + c.c_force * im * fy[i] + c.c_force * c.ay;
      if (c.alpha > 0.0) {
        const double mx = 0.5 * (nvx + ovx), my = 0.5 * (nvy + ovy);
        dissipation += c.alpha * (mx * mx + my * my) / im * c.dt;
      }
      a.vx[node] = nvx;
      a.vy[node] = nvy;
      ux_next[node] = ux[node] + c.dt * nvx;
      uy_next[node] = uy[node] + c.dt * nvy;
      const double speed = std::max(std::abs(nvx), std::abs(nvy));
      vmax = std::max(vmax, speed);
      nonfinite += std::isfinite(speed) ? 0 : 1;  // std::max drops NaN
    }
  }
  *vmax_out = nonfinite > 0 ? std::numeric_limits<double>::quiet_NaN() : vmax;
  *dissipation_out = dissipation;
}

// Shared-nodes mode, part 1: the blocks' own CST forces at u_n on their node copies (and the
// block stresses when `stress` is given), plus the crack interfaces' forces per block edge when
// `edge_forces` holds any (CrackInterfaces::edge_forces(); all nullptr: none). Block-local: no
// neighbour is read.
void shared_block_forces(const detail::KernelView& kernel, const double* ux, const double* uy,
                         int nb, int threads, double* fx, double* fy, double* stress,
                         const detail::CrackInterfaces::EdgeForces& edge_forces) {
  if (edge_forces.entry == nullptr || kernel.corotational) {
    // One block at a time (the co-rotational form has no two-lane pair).
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int b = 0; b < nb; ++b) {
      detail::block_forces_cst(kernel, ux, uy, b, fx + 3 * b, fy + 3 * b,
                               stress != nullptr ? stress + 3 * b : nullptr);
      if (edge_forces.entry != nullptr && edge_forces.block_has_record[b]) {
        detail::add_block_edge_forces(edge_forces, b, fx + 3 * b, fy + 3 * b);
      }
    }
    return;
  }
  // Per thread by value: the stores to the forces cannot alias its scalars. Blocks in pairs
  // (block_forces_cst_pair(): the same bits), the last one alone when nb is odd (run by
  // SceneEnergy.FragmentingSpecimenIIISharedNodes*, 2643 blocks).
  const detail::KernelView k = kernel;
  const int pairs = nb / 2;
#pragma omp parallel for num_threads(threads) schedule(static) firstprivate(k)
  for (int q = 0; q < pairs; ++q) {
    const int b = 2 * q;
    double* bfx = fx + 3 * b;
    double* bfy = fy + 3 * b;
    detail::block_forces_cst_pair(k, ux, uy, b, bfx, bfy,
                                  stress != nullptr ? stress + 3 * b : nullptr);
    if (edge_forces.block_has_record[b]) detail::add_block_edge_forces(edge_forces, b, bfx, bfy);
    if (edge_forces.block_has_record[b + 1]) {
      detail::add_block_edge_forces(edge_forces, b + 1, bfx + 3, bfy + 3);
    }
  }
  if (nb % 2 == 1) {
    const int b = nb - 1;
    detail::block_forces_cst(k, ux, uy, b, fx + 3 * b, fy + 3 * b,
                             stress != nullptr ? stress + 3 * b : nullptr);
    if (edge_forces.block_has_record[b]) {
      detail::add_block_edge_forces(edge_forces, b, fx + 3 * b, fy + 3 * b);
    }
  }
}

// Shared-nodes mode, part 2: per group F = sum of its copies' forces, M = sum of their masses,
// one central-difference velocity update, written to every copy (gather: each group is read
// and written by one thread, so the result does not depend on the thread count). Displacements
// in place (a.ux_next == a.ux, a.uy_next == a.uy: after the forces at u_n nothing reads u_n; one
// stream fewer for this memory-bound pass), velocities likewise.
void step_groups(const detail::NodeGroups& groups, const double* __restrict fx,
                 const double* __restrict fy, const StepArrays& a, const StepConstants& c,
                 int threads, double* vmax_out, double* dissipation_out) {
  assert(a.ux_next == a.ux && a.uy_next == a.uy);
  double* __restrict ux = a.ux_next;
  double* __restrict uy = a.uy_next;
  double* __restrict vx = a.vx;
  double* __restrict vy = a.vy;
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
  *vmax_out = nonfinite > 0 ? std::numeric_limits<double>::quiet_NaN() : vmax;
  *dissipation_out = dissipation;
}

}  // namespace

bool SharedNodesOptions::validate(std::string* error) const {
  if (!(contact_penalty > 0.0)) {
    *error = "SharedNodesOptions::contact_penalty must be positive";
    return false;
  }
  if (!(platen_penalty > 0.0)) {
    *error = "SharedNodesOptions::platen_penalty must be positive";
    return false;
  }
  return true;
}

bool ContactOptions::validate(std::string* error) const {
  if (friction_coefficient && !(*friction_coefficient >= 0.0)) {
    *error = "ContactOptions::friction_coefficient must not be negative";
    return false;
  }
  if (!(face_penalty_fraction > 0.0 && face_penalty_fraction <= 1.0)) {
    *error = "ContactOptions::face_penalty_fraction must lie in (0, 1]";
    return false;
  }
  if (!(margin_fraction > 0.0)) {
    *error = "ContactOptions::margin_fraction must be positive";
    return false;
  }
  return true;
}

const char* termination_name(Termination termination) {
  switch (termination) {
    case Termination::finished:
      return "finished";
    case Termination::invalid_options:
      return "invalid options";
    case Termination::time_step_refused:
      return "time step refused";
    case Termination::diverged:
      return "diverged";
    case Termination::interrupted:
      return "interrupted";
  }
  return "unknown";
}

bool SimulationOptions::validate(std::string* error) const {
  auto fail = [&](const std::string& what) {
    *error = what;
    return false;
  };
  if (!(end_time_s > 0.0)) return fail("SimulationOptions::end_time_s must be positive");
  if (!(time_step_s >= 0.0)) return fail("SimulationOptions::time_step_s must not be negative");
  if (!(time_step_safety > 0.0 && time_step_safety <= 1.0)) {
    return fail("SimulationOptions::time_step_safety must lie in (0, 1]");
  }
  if (!(mass_damping_1_s >= 0.0))
    return fail("SimulationOptions::mass_damping_1_s must not be negative");
  if (num_threads < 1) return fail("SimulationOptions::num_threads must be at least 1");
  if (!(gauge_sample_interval_s > 0.0)) {
    return fail("SimulationOptions::gauge_sample_interval_s must be positive");
  }
  if (!(max_speed_m_s > 0.0)) return fail("SimulationOptions::max_speed_m_s must be positive");
  if (!(gauge_pretrigger_s >= 0.0)) {
    return fail("SimulationOptions::gauge_pretrigger_s must not be negative");
  }
  for (const PlatenDrive* p : {&incident, &transmitted}) {
    if (p->mode == PlatenMode::prescribed_velocity && !p->velocity_m_s) {
      return fail("a prescribed-velocity platen needs velocity_m_s");
    }
  }
  if (initial_vx.size() != initial_vy.size()) {
    return fail("SimulationOptions::initial_vx and initial_vy differ in size");
  }
  if (progress_interval_steps < 1)
    return fail("SimulationOptions::progress_interval_steps must be at least 1");
  if (!contact.validate(error)) return false;
  if (intact_interfaces == data::IntactInterfaces::shared_nodes) {
    if (!shared_nodes.validate(error)) return false;
  } else if (corotational_blocks) {
    return fail(
        "SimulationOptions::corotational_blocks needs intact_interfaces = shared_nodes (the "
        "springs mode's blocks are linear)");
  }
  return true;
}

SimulationResult simulate(const Model& model, const data::BarSetup& bars,
                          const data::IncidentPulse& pulse, const SimulationOptions& options) {
  SimulationResult r;
  std::string error;
  if (!options.validate(&error)) {
    r.termination = Termination::invalid_options;
    r.message = error;
    return r;
  }
  const int nn = model.num_nodes();
  const int nb = model.num_blocks;
  if (!options.initial_vx.empty() && static_cast<int>(options.initial_vx.size()) != nn) {
    r.termination = Termination::invalid_options;
    r.message = "initial velocities must have one entry per node";
    return r;
  }
  const bool bar_in = options.incident.mode == PlatenMode::bar;
  const bool bar_out = options.transmitted.mode == PlatenMode::bar;
  if ((bar_in && !(bars.incident.wave_speed_m_s() > 0.0 && bars.incident.area_m2() > 0.0)) ||
      (bar_out && !(bars.transmitted.wave_speed_m_s() > 0.0 && bars.transmitted.area_m2() > 0.0))) {
    r.termination = Termination::invalid_options;
    r.message = "bar platens need bars with positive modulus, density and diameter";
    return r;
  }

  const bool shared = options.intact_interfaces == data::IntactInterfaces::shared_nodes;
  r.stable = options.stable_step ? *options.stable_step : stable_time_step(model, options);
  double dt = options.time_step_safety * r.stable.limit_s;
  if (options.time_step_s > 0.0) {
    if (options.time_step_s > r.stable.limit_s && !options.allow_unstable_time_step) {
      r.termination = Termination::time_step_refused;
      r.message = "requested time step " + format_s(options.time_step_s) +
                  " exceeds the stable limit " + format_s(r.stable.limit_s) +
                  " (default step: " + format_s(dt) + ")";
      return r;
    }
    dt = options.time_step_s;
  }
  r.time_step_s = dt;
  const int nsteps = static_cast<int>(std::ceil(options.end_time_s / dt - 1e-9));

  // Frame schedule: nearest step to each requested time.
  std::vector<std::pair<int, double>> schedule;
  for (double t : options.output_times_s) {
    if (t < 0.0 || t > options.end_time_s * (1.0 + 1e-12)) continue;
    schedule.emplace_back(std::min(nsteps, static_cast<int>(std::lround(t / dt))), t);
  }
  std::sort(schedule.begin(), schedule.end());
  std::size_t next_frame = 0;

  std::vector<double> ux(nn, 0.0), uy(nn, 0.0), ux_next, uy_next;  // u_next: springs mode
  if (!shared) {
    ux_next.assign(nn, 0.0);
    uy_next.assign(nn, 0.0);
  }
  std::vector<double> vx = options.initial_vx, vy = options.initial_vy;
  vx.resize(nn, 0.0);
  vy.resize(nn, 0.0);
  std::vector<double> fcx(nn, 0.0);                // platen contact force (x) per node
  std::unordered_map<int, double> contact_old_vx;  // v_{n-1/2} of contact nodes (damping)
  std::vector<double> vx_old, vy_old;
  FractureState fracture(model);
  SpringStresses fracture_scratch;
  const float* weight = fracture.weight.data();
  const bool all_intact = !options.fracture.has_value();
  // Contacts of broken springs and of faces (contact_system.h); in the shared-nodes mode the
  // broken pairs are part of the crack interfaces (crack_interfaces.h).
  const double friction_coefficient = options.contact.friction_coefficient.value_or(
      options.fracture ? options.fracture->friction_coefficient : 0.0);
  std::unique_ptr<detail::ContactSystem> contacts;
  if (options.fracture || options.contact.without_fracture) {
    detail::ContactSettings cs;
    cs.friction_coefficient = friction_coefficient;
    cs.broken_pairs = options.contact.broken_pairs && !shared;
    cs.faces = options.contact.faces;
    cs.face_penalty_fraction = options.contact.face_penalty_fraction;
    cs.margin_fraction = options.contact.margin_fraction;
    cs.num_threads = options.num_threads;
    if (shared) {
      // Face contacts of the shared-nodes mode at its own penalty (SharedNodesOptions).
      cs.face_penalty_fraction *= options.shared_nodes.contact_penalty / model.spring_penalty;
    }
    if (cs.broken_pairs || cs.faces) contacts = std::make_unique<detail::ContactSystem>(model, cs);
  }
  std::vector<double> ccx, ccy;  // contact forces per node (zero outside `touched`)
  std::vector<int> touched;
  std::vector<double> touched_old_vx, touched_old_vy;
  if (contacts) {
    ccx.assign(nn, 0.0);
    ccy.assign(nn, 0.0);
  }
  double friction = 0.0, work_body = 0.0;
  const bool body = static_cast<bool>(options.body_acceleration_x_m_s2) ||
                    static_cast<bool>(options.body_acceleration_y_m_s2);
  std::vector<double> inv_mass(nb);
  for (int b = 0; b < nb; ++b) inv_mass[b] = 1.0 / model.node_mass[b];
  // Shared-nodes mode: groups of node copies, node forces, block stresses (for breaking).
  std::unique_ptr<detail::NodeGroups> groups;
  std::vector<double> node_fx, node_fy, block_stress;
  detail::BreakScratch break_scratch;
  std::optional<detail::ShearStrengthBound> strength_bound;
  if (options.fracture && shared) strength_bound.emplace(*options.fracture);
  if (shared) {
    groups = std::make_unique<detail::NodeGroups>(model, fracture.intact.data());
    detail::unify_group_velocities(*groups, model, vx.data(), vy.data());
    node_fx.assign(nn, 0.0);
    node_fy.assign(nn, 0.0);
    if (options.fracture) block_stress.assign(3 * static_cast<std::size_t>(nb), 0.0);
  }
  // Shared-nodes mode with fracture: split interfaces soften as extrinsic cohesive springs
  // (with fracture energies) and are contact pairs, at the contact penalty (crack_interfaces.h).
  std::unique_ptr<detail::CrackInterfaces> interfaces;
  if (shared && options.fracture) {
    detail::CrackInterfaceSettings settings;
    settings.stiffness_scale = options.shared_nodes.contact_penalty / model.spring_penalty;
    settings.contact = options.contact.broken_pairs;
    settings.friction_coefficient = friction_coefficient;
    settings.num_threads = options.num_threads;
    interfaces = std::make_unique<detail::CrackInterfaces>(model, *options.fracture, settings);
  }
  // Platen penalty: the model's in the springs mode, SharedNodesOptions' in the shared one;
  // or kinematic platens (shared mode, kinematic_platen.h).
  const bool kinematic =
      shared && options.shared_nodes.platen == SharedNodesOptions::Platen::kinematic;
  const double platen_scale =
      shared ? options.shared_nodes.platen_penalty / model.spring_penalty : 1.0;
  std::vector<double> incident_old_vx, transmitted_old_vx;  // kinematic, with damping
  // Kinematic: forces and face displacements over the last step.
  double f1_kin_prev = 0.0, f2_kin_prev = 0.0, kin_dx1_prev = 0.0, kin_dx2_prev = 0.0;

  const double alpha = options.mass_damping_1_s;
  const double c_old = (1.0 - 0.5 * alpha * dt) / (1.0 + 0.5 * alpha * dt);
  const double c_force = dt / (1.0 + 0.5 * alpha * dt);
  detail::KernelView kernel(model);
  kernel.corotational = options.corotational_blocks;

  double x1 = model.min_x(), x2 = model.max_x();
  const bool touch_in = options.incident.mode != PlatenMode::none;
  const bool touch_out = options.transmitted.mode != PlatenMode::none;
  const double z_in = bar_in ? bars.incident.impedance_kg_s() : 0.0;
  const double z_out = bar_out ? bars.transmitted.impedance_kg_s() : 0.0;
  auto incident_strain = [&](double t) {
    return bar_in ? pulse.stress_Pa(t) / bars.incident.youngs_modulus_Pa : 0.0;
  };

  std::vector<double> step_x1, step_x2, step_f1, step_f2, step_ei, step_er, step_et;
  step_x1.reserve(nsteps + 1);
  double work = 0.0, damping = 0.0;
  double f1_prev = 0.0, f2_prev = 0.0, dx1_prev = 0.0, dx2_prev = 0.0;
  r.termination = Termination::finished;
  // Bound on any node's displacement over the last step, for the contact broad phase:
  // |u_{n+1} - u_n| = dt |v_{n+1/2}| <= sqrt(2) dt vmax (vmax the largest velocity component of
  // the step, after every correction), with 1 % for round-off (the kinematic platens' rounding
  // of x0 + u, about 1e-17 m a step, is not covered when vmax is tiny; it is nothing against the
  // m / 2 it is compared with).
  double node_step_bound = std::numeric_limits<double>::infinity();

  for (int n = 0;; ++n) {
    const double t = n * dt;
    if (shared) {
      // The crack interfaces' forces at u_n, then the block forces (and stresses) at u_n with
      // them: they do not depend on the grouping, and the breaking check below needs the
      // stresses. An interface split below starts with coincident copies: no force this step.
      if (interfaces) {
        friction += interfaces->compute_forces(t, ux.data(), uy.data(), vx.data(), vy.data(), dt,
                                               &fracture);
      }
      shared_block_forces(kernel, ux.data(), uy.data(), nb, options.num_threads, node_fx.data(),
                          node_fy.data(), options.fracture ? block_stress.data() : nullptr,
                          interfaces
                              ? interfaces->edge_forces()
                              : detail::CrackInterfaces::EdgeForces{nullptr, nullptr, nullptr});
    }
    if (options.fracture && shared) {
      const std::size_t before = r.cracks.size();
      const std::vector<int> broken = detail::break_shared_edges(
          model, *options.fracture, *strength_bound, t, block_stress.data(), &fracture,
          &break_scratch, &r.cracks, options.num_threads);
      for (const int e : broken) {
        const int a0 = 3 * model.edge_block_a[e] + model.edge_local_a[e];
        const int a1 = 3 * model.edge_block_a[e] + (model.edge_local_a[e] + 1) % 3;
        groups->regroup_vertex(model.vertex[a0], fracture.intact.data());
        groups->regroup_vertex(model.vertex[a1], fracture.intact.data());
      }
      for (std::size_t k = before; k < r.cracks.size(); ++k) {
        // The copies coincide at the split: the new interface holds no energy.
        interfaces->start(r.cracks[k], &fracture);
        if (contacts) contacts->add_surface_edge(r.cracks[k].spring / 2);
      }
    } else if (options.fracture) {
      const std::size_t before = r.cracks.size();
      update_fracture(model, *options.fracture, t, ux.data(), uy.data(), vx.data(), vy.data(), dt,
                      &fracture, &fracture_scratch, &r.cracks, options.num_threads,
                      options.breaking_traction);
      if (contacts) {
        for (std::size_t k = before; k < r.cracks.size(); ++k) {
          CrackEvent& ev = r.cracks[k];
          // What the new contact pair holds at once is not dissipated.
          const double held =
              contacts->add_broken_spring(ev.spring, weight[ev.spring], ux.data(), uy.data());
          ev.energy_J -= held;
          fracture.dissipated_J -= held;
          contacts->add_surface_edge(ev.spring / 2);
        }
      }
    }
    if (contacts) {
      friction += contacts->forces(weight, ux.data(), uy.data(), vx.data(), vy.data(), dt, n,
                                   node_step_bound, ccx.data(), ccy.data(), &touched);
    }
    // Platen contacts at u_n (penalty, compression only).
    ContactSums c1, c2;
    if (touch_in && !kinematic) {
      for (std::size_t c = 0; c < model.incident_contact_nodes.size(); ++c) {
        const int i = model.incident_contact_nodes[c];
        const double g = x1 - (model.x0[i] + ux[i]);
        if (g <= 0.0) continue;
        const double k = platen_scale * model.incident_contact_k[c];
        fcx[i] = k * g;
        c1.force += k * g;
        c1.stiffness += k;
        c1.kv += k * vx[i];
        c1.energy += 0.5 * k * g * g;
      }
    }
    if (touch_out && !kinematic) {
      for (std::size_t c = 0; c < model.transmitted_contact_nodes.size(); ++c) {
        const int i = model.transmitted_contact_nodes[c];
        const double g = (model.x0[i] + ux[i]) - x2;
        if (g <= 0.0) continue;
        const double k = platen_scale * model.transmitted_contact_k[c];
        fcx[i] = -k * g;
        c2.force += k * g;
        c2.stiffness += k;
        c2.kv += k * vx[i];
        c2.energy += 0.5 * k * g * g;
      }
    }
    if (!kinematic) {
      work += 0.5 * (f1_prev + c1.force) * dx1_prev - 0.5 * (f2_prev + c2.force) * dx2_prev;
    }
    f1_prev = c1.force;
    f2_prev = c2.force;
    const double eps_i = incident_strain(t);
    step_x1.push_back(x1);
    step_x2.push_back(x2);
    step_f1.push_back(c1.force);
    step_f2.push_back(c2.force);
    step_ei.push_back(eps_i);
    step_er.push_back(bar_in ? bar::reflected_strain(bars.incident, eps_i, c1.force) : 0.0);
    step_et.push_back(bar_out ? bar::transmitted_strain(bars.transmitted, c2.force) : 0.0);

    const bool frame_now = next_frame < schedule.size() && schedule[next_frame].first == n;
    Frame frame;
    if (frame_now) {
      frame.requested_time_s = schedule[next_frame].second;
      frame.time_s = t;
      frame.step = n;
      frame.ux = ux;
      frame.uy = uy;
      frame.sxx.resize(nb);
      frame.syy.resize(nb);
      frame.sxy.resize(nb);
      block_stresses(model, ux.data(), uy.data(), frame.sxx.data(), frame.syy.data(),
                     frame.sxy.data(), options.corotational_blocks);
      frame.energy.block_strain_J =
          block_strain_energy(model, ux.data(), uy.data(), options.corotational_blocks);
      // Shared nodes: intact springs have exactly zero gaps; only cohesive springs hold energy.
      frame.energy.spring_J = !shared      ? spring_energy(model, weight, ux.data(), uy.data())
                              : interfaces ? interfaces->stored_J(ux.data(), uy.data(), fracture)
                                           : 0.0;
      frame.energy.contact_J = c1.energy + c2.energy + (contacts ? contacts->stored_J() : 0.0) +
                               (interfaces ? interfaces->contact_stored_J() : 0.0);
      frame.energy.friction_J = friction;
      frame.energy.work_body_J = work_body;
      frame.energy.work_bars_J = work;
      frame.energy.damping_J = damping;
      frame.energy.fracture_J = fracture.dissipated_J;
      frame.spring_intact = fracture.intact;
      frame.incident_platen_m = x1;
      frame.transmitted_platen_m = x2;
      frame.incident_force_N = c1.force;
      frame.transmitted_force_N = c2.force;
      vx_old = vx;
      vy_old = vy;
    } else if (n >= nsteps) {
      r.steps = nsteps;
      r.end_time_s = t;
      break;
    }

    if (alpha > 0.0 && kinematic) {
      incident_old_vx.resize(model.incident_contact_nodes.size());
      transmitted_old_vx.resize(model.transmitted_contact_nodes.size());
      for (std::size_t c = 0; c < model.incident_contact_nodes.size(); ++c) {
        incident_old_vx[c] = vx[model.incident_contact_nodes[c]];
      }
      for (std::size_t c = 0; c < model.transmitted_contact_nodes.size(); ++c) {
        transmitted_old_vx[c] = vx[model.transmitted_contact_nodes[c]];
      }
    } else if (alpha > 0.0) {
      for (const auto* nodes : {&model.incident_contact_nodes, &model.transmitted_contact_nodes}) {
        for (const int i : *nodes) contact_old_vx[i] = vx[i];
      }
    }
    // Central differences over all blocks (Eqs. 9-10); each block writes only its nodes.
    double vmax = 0.0, dissipation = 0.0;
    // The shared-nodes mode updates u in place (step_groups); the springs mode into u_next.
    double* const un_x = shared ? ux.data() : ux_next.data();
    double* const un_y = shared ? uy.data() : uy_next.data();
    StepArrays arrays{ux.data(), uy.data(), un_x, un_y, vx.data(), vy.data(), inv_mass.data()};
    const double ax = options.body_acceleration_x_m_s2 ? options.body_acceleration_x_m_s2(t) : 0.0;
    const double ay = options.body_acceleration_y_m_s2 ? options.body_acceleration_y_m_s2(t) : 0.0;
    const StepConstants constants{c_old, c_force, dt, alpha, ax, ay};
    if (alpha > 0.0 && !touched.empty()) {
      touched_old_vx.resize(touched.size());
      touched_old_vy.resize(touched.size());
      for (std::size_t k = 0; k < touched.size(); ++k) {
        touched_old_vx[k] = vx[touched[k]];
        touched_old_vy[k] = vy[touched[k]];
      }
    }
    if (shared) {
      // Platen and contact forces at u_n join the block forces of their copies; then one
      // update per group.
      for (const auto* nodes : {&model.incident_contact_nodes, &model.transmitted_contact_nodes}) {
        for (const int i : *nodes) {
          node_fx[i] += fcx[i];
          fcx[i] = 0.0;
        }
      }
      for (const int i : touched) {
        node_fx[i] += ccx[i];
        node_fy[i] += ccy[i];
        ccx[i] = 0.0;
        ccy[i] = 0.0;
      }
      step_groups(*groups, node_fx.data(), node_fy.data(), arrays, constants, options.num_threads,
                  &vmax, &dissipation);
    } else if (all_intact) {
      step_blocks<true>(kernel, weight, arrays, constants, nb, options.num_threads, &vmax,
                        &dissipation);
    } else {
      step_blocks<false>(kernel, weight, arrays, constants, nb, options.num_threads, &vmax,
                         &dissipation);
    }
    // Platen contact forces at u_n act on their nodes' v_{n+1/2} and u_{n+1}.
    for (const auto* nodes : {&model.incident_contact_nodes, &model.transmitted_contact_nodes}) {
      for (const int i : *nodes) {
        if (fcx[i] == 0.0) continue;
        const double dv = c_force * inv_mass[i / 3] * fcx[i];
        vx[i] += dv;
        un_x[i] += dt * dv;
        if (!std::isfinite(vx[i])) vmax = std::numeric_limits<double>::quiet_NaN();
        if (std::abs(vx[i]) > vmax) vmax = std::abs(vx[i]);
        if (alpha > 0.0) {
          // The kernel's dissipation used the mid-step velocity without the contact force.
          const double mid = 0.5 * (vx[i] - dv + contact_old_vx[i]);
          dissipation += alpha * model.node_mass[i / 3] * dt *
                         ((mid + 0.5 * dv) * (mid + 0.5 * dv) - mid * mid);
        }
        fcx[i] = 0.0;
      }
    }
    // Crack and face contact forces at u_n, likewise.
    for (std::size_t k = 0; k < touched.size(); ++k) {
      const int i = touched[k];
      const double im = inv_mass[i / 3];
      const double dvx = c_force * im * ccx[i], dvy = c_force * im * ccy[i];
      if (alpha > 0.0) {
        const double mx = 0.5 * (vx[i] + touched_old_vx[k]);
        const double my = 0.5 * (vy[i] + touched_old_vy[k]);
        dissipation += alpha * model.node_mass[i / 3] * dt *
                       ((mx + 0.5 * dvx) * (mx + 0.5 * dvx) - mx * mx +
                        (my + 0.5 * dvy) * (my + 0.5 * dvy) - my * my);
      }
      vx[i] += dvx;
      vy[i] += dvy;
      un_x[i] += dt * dvx;
      un_y[i] += dt * dvy;
      const double speed = std::max(std::abs(vx[i]), std::abs(vy[i]));
      if (!std::isfinite(speed)) vmax = std::numeric_limits<double>::quiet_NaN();
      if (speed > vmax) vmax = speed;
      ccx[i] = 0.0;
      ccy[i] = 0.0;
    }
    // Kinematic platens: the copies that would end behind a face are put on it, the face moved
    // by its drive with the force this takes (kinematic_platen.h).
    double x1_next = x1, x2_next = x2;
    if (kinematic) {
      double f1 = 0.0, f2 = 0.0;
      if (touch_in) {
        double x_free = x1, compliance = 0.0;
        if (bar_in) {
          x_free += dt * bar::incident_face_velocity_m_s(bars.incident,
                                                         incident_strain(t + 0.5 * dt), 0.0);
          compliance = dt / z_in;
        } else if (options.incident.mode == PlatenMode::prescribed_velocity) {
          x_free += dt * options.incident.velocity_m_s(t + 0.5 * dt);
        }
        const detail::PlatenStep p = detail::apply_kinematic_platen(
            model, *groups, model.incident_contact_nodes, +1, x_free, compliance, dt, c_force,
            alpha, incident_old_vx.data(), vx.data(), un_x, &dissipation);
        x1_next = p.position_m;
        f1 = p.force_N;
      }
      if (touch_out) {
        double x_free = x2, compliance = 0.0;
        if (bar_out) {
          compliance = dt / z_out;
        } else if (options.transmitted.mode == PlatenMode::prescribed_velocity) {
          x_free += dt * options.transmitted.velocity_m_s(t + 0.5 * dt);
        }
        const detail::PlatenStep p = detail::apply_kinematic_platen(
            model, *groups, model.transmitted_contact_nodes, -1, x_free, compliance, dt, c_force,
            alpha, transmitted_old_vx.data(), vx.data(), un_x, &dissipation);
        x2_next = p.position_m;
        f2 = p.force_N;
      }
      for (const auto* nodes : {&model.incident_contact_nodes, &model.transmitted_contact_nodes}) {
        for (const int i : *nodes) {
          if (!std::isfinite(vx[i])) vmax = std::numeric_limits<double>::quiet_NaN();
          if (std::abs(vx[i]) > vmax) vmax = std::abs(vx[i]);
        }
      }
      // Work in the form the product-form kinetic energy of this mode balances exactly (its
      // change from t_{n-1} to t_n is (f_{n-1} + f_n) . (u_n - u_{n-1}) / 2): the trapezoid
      // of the forces of steps n - 1 and n over the face's last displacement.
      work += 0.5 * (f1_kin_prev + f1) * kin_dx1_prev - 0.5 * (f2_kin_prev + f2) * kin_dx2_prev;
      kin_dx1_prev = x1_next - x1;
      kin_dx2_prev = x2_next - x2;
      // The forces at t_n: the mean of the steps' before and after.
      const double f1_n = 0.5 * (f1_kin_prev + f1), f2_n = 0.5 * (f2_kin_prev + f2);
      f1_kin_prev = f1;
      f2_kin_prev = f2;
      step_f1.back() = f1_n;
      step_f2.back() = f2_n;
      step_er.back() = bar_in ? bar::reflected_strain(bars.incident, eps_i, f1_n) : 0.0;
      step_et.back() = bar_out ? bar::transmitted_strain(bars.transmitted, f2_n) : 0.0;
      if (frame_now) {
        frame.incident_force_N = f1_n;
        frame.transmitted_force_N = f2_n;
        frame.energy.work_bars_J = work;
      }
    }
    if (body) {
      double px = 0.0, py = 0.0;  // momentum at v_{n+1/2}
      for (int i = 0; i < nn; ++i) {
        px += model.node_mass[i / 3] * vx[i];
        py += model.node_mass[i / 3] * vy[i];
      }
      work_body += dt * (ax * px + ay * py);
    }

    if (!(vmax <= options.max_speed_m_s)) {
      r.termination = Termination::diverged;
      std::ostringstream msg;
      msg << "the solution diverged at step " << n + 1 << " (t = " << format_s(t + dt)
          << "): a nodal speed of " << vmax << " m/s exceeds " << options.max_speed_m_s
          << " m/s; time step " << format_s(dt) << ", stable limit " << format_s(r.stable.limit_s);
      r.message = msg.str();
      r.steps = n;
      r.end_time_s = t;
      break;
    }
    node_step_bound = 1.01 * std::sqrt(2.0) * vmax * dt;
    if (frame_now) {
      double kinetic = 0.0;
      if (shared) {
        // The product form 1/2 m v_{n-1/2} . v_{n+1/2}: with the strain energy at u_n it is the
        // energy central differences conserve exactly (linear, undamped). The mean-velocity
        // form below differs from it by about (omega dt)^2 / 4 of a mode's energy, which at the
        // shared-nodes step (0.4 h / c) is percent-sized for the mesh's low modes.
        for (int i = 0; i < nn; ++i) {
          kinetic += 0.5 * model.node_mass[i / 3] * (vx[i] * vx_old[i] + vy[i] * vy_old[i]);
        }
      } else {
        for (int i = 0; i < nn; ++i) {
          const double mx = 0.5 * (vx[i] + vx_old[i]), my = 0.5 * (vy[i] + vy_old[i]);
          kinetic += 0.5 * model.node_mass[i / 3] * (mx * mx + my * my);
        }
      }
      frame.energy.kinetic_J = kinetic;
      frame.vx.resize(nn);
      frame.vy.resize(nn);
      for (int i = 0; i < nn; ++i) {
        frame.vx[i] = 0.5 * (vx[i] + vx_old[i]);
        frame.vy[i] = 0.5 * (vy[i] + vy_old[i]);
      }
      r.frames.push_back(std::move(frame));
      // Several requested times may fall on this step.
      while (next_frame + 1 < schedule.size() && schedule[next_frame + 1].first == n) {
        ++next_frame;
        Frame copy = r.frames.back();
        copy.requested_time_s = schedule[next_frame].second;
        r.frames.push_back(std::move(copy));
      }
      ++next_frame;
    }
    if (n >= nsteps) {
      r.steps = nsteps;
      r.end_time_s = t;
      break;
    }
    if (options.interrupt && options.interrupt->load(std::memory_order_relaxed)) {
      r.termination = Termination::interrupted;
      r.message = "interrupted at step " + std::to_string(n) + " (t = " + format_s(t) + ")";
      r.steps = n;
      r.end_time_s = t;
      break;
    }
    damping += dissipation;

    // Platen velocities over [t_n, t_n+1]: the bar coupling, implicit in the contact stiffness
    // (F_n+1 = F_n + K dt (v_platen - v_nodes)).
    double v1 = 0.0, v2 = 0.0;
    if (bar_in) {
      const double v_exp =
          bar::incident_face_velocity_m_s(bars.incident, incident_strain(t + 0.5 * dt), c1.force);
      const double beta = c1.stiffness * dt / z_in;
      const double v_nodes = c1.stiffness > 0.0 ? c1.kv / c1.stiffness : 0.0;
      v1 = (v_exp + beta * v_nodes) / (1.0 + beta);
    } else if (options.incident.mode == PlatenMode::prescribed_velocity) {
      v1 = options.incident.velocity_m_s(t + 0.5 * dt);
    }
    if (bar_out) {
      const double v_exp = bar::transmitted_face_velocity_m_s(bars.transmitted, c2.force);
      const double beta = c2.stiffness * dt / z_out;
      const double v_nodes = c2.stiffness > 0.0 ? c2.kv / c2.stiffness : 0.0;
      v2 = (v_exp + beta * v_nodes) / (1.0 + beta);
    } else if (options.transmitted.mode == PlatenMode::prescribed_velocity) {
      v2 = options.transmitted.velocity_m_s(t + 0.5 * dt);
    }
    dx1_prev = v1 * dt;
    dx2_prev = v2 * dt;
    x1 += dx1_prev;
    x2 += dx2_prev;
    if (kinematic) {
      x1 = x1_next;
      x2 = x2_next;
    }
    if (!shared) {
      std::swap(ux, ux_next);
      std::swap(uy, uy_next);
    }
    if (options.progress && (n + 1) % options.progress_interval_steps == 0) {
      options.progress(t + dt, options.end_time_s);
    }
  }

  r.spring_intact = fracture.intact;
  r.spring_weight = fracture.weight;
  r.spring_open_time_s = fracture.open_time_s;
  if (contacts) r.contact_builds = contacts->builds();

  // Face waves: one sample per step from t = -pad dt, the incident wave from the pulse itself
  // (it is known before t = 0 and after the end), the others zero before t = 0.
  const double lag_i =
      bar_in ? bars.incident.gauge_distance_m / bars.incident.wave_speed_m_s() : 0.0;
  const double lag_t =
      bar_out ? bars.transmitted.gauge_distance_m / bars.transmitted.wave_speed_m_s() : 0.0;
  const double pre = bar_in || bar_out ? options.gauge_pretrigger_s : 0.0;
  const int pad = static_cast<int>(std::ceil((lag_i + pre) / dt)) + 1;
  const int recorded = static_cast<int>(step_ei.size());
  r.face_waves.dt_s = dt;
  r.face_waves.start_s = -pad * dt;
  r.face_waves.incident.resize(pad + recorded + pad);
  for (std::size_t k = 0; k < r.face_waves.incident.size(); ++k) {
    r.face_waves.incident[k] = incident_strain(r.face_waves.start_s + static_cast<double>(k) * dt);
  }
  r.face_waves.reflected.assign(pad, 0.0);
  r.face_waves.transmitted.assign(pad, 0.0);
  r.face_waves.reflected.insert(r.face_waves.reflected.end(), step_er.begin(), step_er.end());
  r.face_waves.transmitted.insert(r.face_waves.transmitted.end(), step_et.begin(), step_et.end());

  const double t_end = (recorded - 1) * dt;
  const double hs = options.gauge_sample_interval_s;
  if (bar_in || bar_out) {
    std::vector<double> times;
    const double t_last = t_end + std::min(lag_i, lag_t);
    const double t_first = -lag_i - pre;
    const auto count = static_cast<long>(std::floor((t_last - t_first) / hs + 1e-9)) + 1;
    for (long k = 0; k < count; ++k) times.push_back(t_first + static_cast<double>(k) * hs);
    r.gauges = bar::gauge_signals(bars, r.face_waves, times);
  }
  const auto samples = static_cast<long>(std::floor(t_end / hs + 1e-9)) + 1;
  for (long k = 0; k < samples; ++k) {
    const double tk = static_cast<double>(k) * hs;
    r.platens.time_s.push_back(tk);
    r.platens.incident_position_m.push_back(at_time(step_x1, dt, tk));
    r.platens.transmitted_position_m.push_back(at_time(step_x2, dt, tk));
    r.platens.incident_force_N.push_back(at_time(step_f1, dt, tk));
    r.platens.transmitted_force_N.push_back(at_time(step_f2, dt, tk));
  }
  return r;
}

}  // namespace kolsky::solver
