// The springs mode of InterfaceModel (interface_model.h, docs/solver.md "Springs and their
// stiffness"): every block computes its CST forces and its share of the semi-springs on its
// edges from its neighbours' u_n and advances its own three copies into u_{n+1}.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "interface_model.h"
#include "kernel.h"

namespace kolsky::solver::detail {
namespace {

// One central-difference step of every block: forces at u_n, v_{n+1/2}, u_{n+1} (Eqs. 9-10).
// u_n and u_{n+1} are distinct arrays (the kernel reads the neighbours' u_n).
template <bool kAllIntact>
void step_blocks(const KernelView& kernel, const float* weight, const double* inv_mass,
                 const StepConstants& c, int nb, int threads, State* s) {
  assert(!s->in_place);
  const double* __restrict ux = s->ux.data();
  const double* __restrict uy = s->uy.data();
  double* __restrict ux_next = s->ux_next.data();
  double* __restrict uy_next = s->uy_next.data();
  double* __restrict vx = s->vx.data();
  double* __restrict vy = s->vy.data();
  double vmax = 0.0, dissipation = 0.0;
  int nonfinite = 0;
#pragma omp parallel for num_threads(threads) schedule(static) \
    reduction(max : vmax) reduction(+ : dissipation, nonfinite)
  for (int b = 0; b < nb; ++b) {
    double fx[3], fy[3];
    block_forces<kAllIntact>(kernel, weight, ux, uy, b, fx, fy);
    const double im = inv_mass[b];
    for (int i = 0; i < 3; ++i) {
      const int node = 3 * b + i;
      const double ovx = vx[node], ovy = vy[node];
      const double nvx = c.c_old * ovx + c.c_force * im * fx[i] + c.c_force * c.ax;
      const double nvy = c.c_old * ovy + c.c_force * im * fy[i] + c.c_force * c.ay;
      if (c.alpha > 0.0) {
        const double mx = 0.5 * (nvx + ovx), my = 0.5 * (nvy + ovy);
        dissipation += c.alpha * (mx * mx + my * my) / im * c.dt;
      }
      vx[node] = nvx;
      vy[node] = nvy;
      ux_next[node] = ux[node] + c.dt * nvx;
      uy_next[node] = uy[node] + c.dt * nvy;
      const double speed = std::max(std::abs(nvx), std::abs(nvy));
      vmax = std::max(vmax, speed);
      nonfinite += std::isfinite(speed) ? 0 : 1;  // std::max drops NaN
    }
  }
  s->vmax = nonfinite > 0 ? std::numeric_limits<double>::quiet_NaN() : vmax;
  s->dissipation_J = dissipation;
}

class SpringsModel final : public InterfaceModel {
 public:
  SpringsModel(const Model& model, const SimulationOptions& options)
      : InterfaceModel(model, options), kernel_(model), inv_mass_(model.num_blocks) {
    for (int b = 0; b < model.num_blocks; ++b) inv_mass_[b] = 1.0 / model.node_mass[b];
  }

  StableStep stable_step() const override {
    const bool contacts =
        options_.incident.mode != PlatenMode::none || options_.transmitted.mode != PlatenMode::none;
    return stable_time_step(model_, options_.mass_damping_1_s, contacts, options_.num_threads);
  }
  void start(State*) override {}
  void internal_forces(State*) override {}  // fused with update()

  void break_interfaces(State* s, ContactStep* contact, std::vector<CrackEvent>* cracks) override {
    assert(options_.fracture);
    const std::size_t before = cracks->size();
    update_fracture(model_, *options_.fracture, s->t, s->ux.data(), s->uy.data(), s->vx.data(),
                    s->vy.data(), s->dt, &fracture_, &scratch_, cracks, options_.num_threads,
                    options_.breaking_traction);
    if (contact == nullptr) return;
    for (std::size_t k = before; k < cracks->size(); ++k) {
      CrackEvent& ev = (*cracks)[k];
      // What the new contact pair holds at once is not dissipated.
      const double held = contact->system().add_broken_spring(
          ev.spring, fracture_.weight[ev.spring], s->ux.data(), s->uy.data());
      ev.energy_J -= held;
      fracture_.dissipated_J -= held;
      contact->system().add_surface_edge(ev.spring / 2);
    }
  }

  // The blocks' step, then the platen and contact forces at u_n on their copies' v_{n+1/2} and
  // u_{n+1} (the blocks' damping work corrected for them).
  void update(State* s, const StepConstants& c) override {
    const bool damped = c.alpha > 0.0;
    const std::vector<int>* const platen_lists[2] = {&model_.incident_contact_nodes,
                                                     &model_.transmitted_contact_nodes};
    if (damped) {
      platen_old_vx_.clear();
      for (const auto* nodes : platen_lists) {
        for (const int i : *nodes) platen_old_vx_.push_back(s->vx[i]);
      }
      touched_old_vx_.resize(s->touched.size());
      touched_old_vy_.resize(s->touched.size());
      for (std::size_t k = 0; k < s->touched.size(); ++k) {
        touched_old_vx_[k] = s->vx[s->touched[k]];
        touched_old_vy_[k] = s->vy[s->touched[k]];
      }
    }
    if (!options_.fracture) {
      step_blocks<true>(kernel_, fracture_.weight.data(), inv_mass_.data(), c, model_.num_blocks,
                        options_.num_threads, s);
    } else {
      step_blocks<false>(kernel_, fracture_.weight.data(), inv_mass_.data(), c, model_.num_blocks,
                         options_.num_threads, s);
    }
    double* ux_next = s->next_x();
    double* uy_next = s->next_y();
    std::size_t c_index = 0;
    for (const auto* nodes : platen_lists) {
      for (const int i : *nodes) {
        const std::size_t old_index = c_index++;
        double& f = s->platen_fx[i];
        if (f == 0.0) continue;
        const double dv = c.c_force * inv_mass_[i / 3] * f;
        s->vx[i] += dv;
        ux_next[i] += c.dt * dv;
        if (!std::isfinite(s->vx[i])) s->vmax = std::numeric_limits<double>::quiet_NaN();
        if (std::abs(s->vx[i]) > s->vmax) s->vmax = std::abs(s->vx[i]);
        if (damped) {
          // The kernel's dissipation used the mid-step velocity without the contact force.
          const double mid = 0.5 * (s->vx[i] - dv + platen_old_vx_[old_index]);
          s->dissipation_J += c.alpha * model_.node_mass[i / 3] * c.dt *
                              ((mid + 0.5 * dv) * (mid + 0.5 * dv) - mid * mid);
        }
        f = 0.0;
      }
    }
    for (std::size_t k = 0; k < s->touched.size(); ++k) {
      const int i = s->touched[k];
      const double im = inv_mass_[i / 3];
      const double dvx = c.c_force * im * s->contact_fx[i], dvy = c.c_force * im * s->contact_fy[i];
      if (damped) {
        const double mx = 0.5 * (s->vx[i] + touched_old_vx_[k]);
        const double my = 0.5 * (s->vy[i] + touched_old_vy_[k]);
        s->dissipation_J += c.alpha * model_.node_mass[i / 3] * c.dt *
                            ((mx + 0.5 * dvx) * (mx + 0.5 * dvx) - mx * mx +
                             (my + 0.5 * dvy) * (my + 0.5 * dvy) - my * my);
      }
      s->vx[i] += dvx;
      s->vy[i] += dvy;
      ux_next[i] += c.dt * dvx;
      uy_next[i] += c.dt * dvy;
      const double speed = std::max(std::abs(s->vx[i]), std::abs(s->vy[i]));
      if (!std::isfinite(speed)) s->vmax = std::numeric_limits<double>::quiet_NaN();
      if (speed > s->vmax) s->vmax = speed;
      s->contact_fx[i] = 0.0;
      s->contact_fy[i] = 0.0;
    }
  }

  double spring_energy_J(const State& s) const override {
    return spring_energy(model_, fracture_.weight.data(), s.ux.data(), s.uy.data());
  }
  double contact_energy_J() const override { return 0.0; }
  // The mean-velocity form 1/2 m ((v_{n-1/2} + v_{n+1/2}) / 2)^2.
  double kinetic_energy_J(const State& s, const std::vector<double>& vx_old,
                          const std::vector<double>& vy_old) const override {
    double kinetic = 0.0;
    for (int i = 0; i < s.num_nodes(); ++i) {
      const double mx = 0.5 * (s.vx[i] + vx_old[i]), my = 0.5 * (s.vy[i] + vy_old[i]);
      kinetic += 0.5 * model_.node_mass[i / 3] * (mx * mx + my * my);
    }
    return kinetic;
  }

 private:
  KernelView kernel_;
  std::vector<double> inv_mass_;  // per block: 1 / (node mass)
  SpringStresses scratch_;
  std::vector<double> platen_old_vx_, touched_old_vx_, touched_old_vy_;  // v_{n-1/2}, damped
};

}  // namespace

std::unique_ptr<InterfaceModel> make_springs_model(const Model& model,
                                                   const SimulationOptions& options) {
  return std::make_unique<SpringsModel>(model, options);
}

}  // namespace kolsky::solver::detail
