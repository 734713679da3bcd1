#include "platen.h"

#include <cassert>
#include <cmath>
#include <limits>

#include "kinematic_platen.h"
#include "kolsky/bar/bar_coupling.h"

namespace kolsky::solver::detail {

FaceDrives::FaceDrives(const data::BarSetup& bars_in, const data::IncidentPulse& pulse_in,
                       const SimulationOptions& options)
    : bars(bars_in),
      pulse(pulse_in),
      incident(options.incident),
      transmitted(options.transmitted),
      bar_in(options.incident.mode == PlatenMode::bar),
      bar_out(options.transmitted.mode == PlatenMode::bar),
      touch_in(options.incident.mode != PlatenMode::none),
      touch_out(options.transmitted.mode != PlatenMode::none),
      z_in(bar_in ? bars_in.incident.impedance_kg_s() : 0.0),
      z_out(bar_out ? bars_in.transmitted.impedance_kg_s() : 0.0) {}

namespace {

// Penalty contact in compression only: penetration g = x_1 - x (or x - x_2), force k g, with
// the face velocities of the bar coupling implicit in the contact stiffness:
// F_{n+1} ~ F_n + K dt (v_platen - v_nodes) gives v_platen = (v_explicit + beta v_nodes) /
// (1 + beta), beta = K dt / Z, K the stiffness of the copies in contact and v_nodes their
// k-weighted mean velocity. Work: the trapezoid (F_{n-1} + F_n) (x_n - x_{n-1}) / 2.
class PenaltyPlatens final : public Platens {
 public:
  PenaltyPlatens(const Model& model, const FaceDrives& drives, double penalty_scale)
      : Platens(model, drives), scale_(penalty_scale) {}

  void contact_forces(State* s) override {
    Face in, out;
    if (drives_.touch_in) {
      for (std::size_t c = 0; c < model_.incident_contact_nodes.size(); ++c) {
        const int i = model_.incident_contact_nodes[c];
        const double g = x1_ - (model_.x0[i] + s->ux[i]);
        if (g <= 0.0) continue;
        const double k = scale_ * model_.incident_contact_k[c];
        s->platen_fx[i] = k * g;
        in.add(k, g, s->vx[i]);
      }
    }
    if (drives_.touch_out) {
      for (std::size_t c = 0; c < model_.transmitted_contact_nodes.size(); ++c) {
        const int i = model_.transmitted_contact_nodes[c];
        const double g = (model_.x0[i] + s->ux[i]) - x2_;
        if (g <= 0.0) continue;
        const double k = scale_ * model_.transmitted_contact_k[c];
        s->platen_fx[i] = -k * g;
        out.add(k, g, s->vx[i]);
      }
    }
    work_J_ += 0.5 * (f1_ + in.force) * dx1_ - 0.5 * (f2_ + out.force) * dx2_;
    in_ = in;
    out_ = out;
    f1_ = in.force;
    f2_ = out.force;
    stored_J_ = in.energy + out.energy;
  }
  void before_update(const State&) override {}
  bool constrain(State*, const StepConstants&) override { return false; }
  void advance(const State& s) override {
    const double t = s.t, dt = s.dt;
    double v1 = 0.0, v2 = 0.0;
    if (drives_.bar_in) {
      const double v_exp = bar::incident_face_velocity_m_s(
          drives_.bars.incident, drives_.incident_strain(t + 0.5 * dt), in_.force);
      const double beta = in_.stiffness * dt / drives_.z_in;
      const double v_nodes = in_.stiffness > 0.0 ? in_.kv / in_.stiffness : 0.0;
      v1 = (v_exp + beta * v_nodes) / (1.0 + beta);
    } else if (drives_.incident.mode == PlatenMode::prescribed_velocity) {
      v1 = drives_.incident.velocity_m_s(t + 0.5 * dt);
    }
    if (drives_.bar_out) {
      const double v_exp = bar::transmitted_face_velocity_m_s(drives_.bars.transmitted, out_.force);
      const double beta = out_.stiffness * dt / drives_.z_out;
      const double v_nodes = out_.stiffness > 0.0 ? out_.kv / out_.stiffness : 0.0;
      v2 = (v_exp + beta * v_nodes) / (1.0 + beta);
    } else if (drives_.transmitted.mode == PlatenMode::prescribed_velocity) {
      v2 = drives_.transmitted.velocity_m_s(t + 0.5 * dt);
    }
    dx1_ = v1 * dt;
    dx2_ = v2 * dt;
    x1_ += dx1_;
    x2_ += dx2_;
  }

 private:
  struct Face {
    double force = 0.0;      // compressive, N
    double stiffness = 0.0;  // of the copies in contact, N/m
    double kv = 0.0;         // sum of k vx over them
    double energy = 0.0;     // J
    void add(double k, double g, double vx) {
      force += k * g;
      stiffness += k;
      kv += k * vx;
      energy += 0.5 * k * g * g;
    }
  };
  double scale_;
  Face in_, out_;
  double dx1_ = 0.0, dx2_ = 0.0;  // face displacements over the last step
};

// Kinematic faces (kinematic_platen.h). The gauges take the force at t_n as the mean of the
// steps' before and after; the work is the trapezoid (F_{n-1} + F_n) (x_n - x_{n-1}) / 2 of
// those step forces, the form the product-form kinetic energy of the shared-nodes mode balances
// exactly (its change from t_{n-1} to t_n is (f_{n-1} + f_n) . (u_n - u_{n-1}) / 2).
class KinematicPlatens final : public Platens {
 public:
  KinematicPlatens(const Model& model, const FaceDrives& drives, const NodeGroups& groups)
      : Platens(model, drives), groups_(groups) {}

  void contact_forces(State*) override {
    // Until constrain(): a step that ends before its update records no face force.
    f1_ = 0.0;
    f2_ = 0.0;
  }
  void before_update(const State& s) override {
    if (!(alpha_ > 0.0)) return;
    incident_old_vx_.resize(model_.incident_contact_nodes.size());
    transmitted_old_vx_.resize(model_.transmitted_contact_nodes.size());
    for (std::size_t c = 0; c < model_.incident_contact_nodes.size(); ++c) {
      incident_old_vx_[c] = s.vx[model_.incident_contact_nodes[c]];
    }
    for (std::size_t c = 0; c < model_.transmitted_contact_nodes.size(); ++c) {
      transmitted_old_vx_[c] = s.vx[model_.transmitted_contact_nodes[c]];
    }
  }
  bool constrain(State* s, const StepConstants& c) override {
    const double t = s->t, dt = c.dt;
    double x1_next = x1_, x2_next = x2_;
    double f1 = 0.0, f2 = 0.0;
    if (drives_.touch_in) {
      double x_free = x1_, compliance = 0.0;
      if (drives_.bar_in) {
        x_free += dt * bar::incident_face_velocity_m_s(drives_.bars.incident,
                                                       drives_.incident_strain(t + 0.5 * dt), 0.0);
        compliance = dt / drives_.z_in;
      } else if (drives_.incident.mode == PlatenMode::prescribed_velocity) {
        x_free += dt * drives_.incident.velocity_m_s(t + 0.5 * dt);
      }
      const PlatenStep p = apply_kinematic_platen(
          model_, groups_, model_.incident_contact_nodes, +1, x_free, compliance, dt, c.c_force,
          c.alpha, incident_old_vx_.data(), s->vx.data(), s->next_x(), &s->dissipation_J);
      x1_next = p.position_m;
      f1 = p.force_N;
    }
    if (drives_.touch_out) {
      double x_free = x2_, compliance = 0.0;
      if (drives_.bar_out) {
        compliance = dt / drives_.z_out;
      } else if (drives_.transmitted.mode == PlatenMode::prescribed_velocity) {
        x_free += dt * drives_.transmitted.velocity_m_s(t + 0.5 * dt);
      }
      const PlatenStep p = apply_kinematic_platen(
          model_, groups_, model_.transmitted_contact_nodes, -1, x_free, compliance, dt, c.c_force,
          c.alpha, transmitted_old_vx_.data(), s->vx.data(), s->next_x(), &s->dissipation_J);
      x2_next = p.position_m;
      f2 = p.force_N;
    }
    for (const auto* nodes : {&model_.incident_contact_nodes, &model_.transmitted_contact_nodes}) {
      for (const int i : *nodes) {
        if (!std::isfinite(s->vx[i])) s->vmax = std::numeric_limits<double>::quiet_NaN();
        if (std::abs(s->vx[i]) > s->vmax) s->vmax = std::abs(s->vx[i]);
      }
    }
    work_J_ += 0.5 * (f1_step_ + f1) * dx1_ - 0.5 * (f2_step_ + f2) * dx2_;
    dx1_ = x1_next - x1_;
    dx2_ = x2_next - x2_;
    f1_ = 0.5 * (f1_step_ + f1);
    f2_ = 0.5 * (f2_step_ + f2);
    f1_step_ = f1;
    f2_step_ = f2;
    x1_next_ = x1_next;
    x2_next_ = x2_next;
    return true;
  }
  void advance(const State&) override {
    x1_ = x1_next_;
    x2_ = x2_next_;
  }
  void set_damping(double alpha) { alpha_ = alpha; }

 private:
  const NodeGroups& groups_;
  double alpha_ = 0.0;
  std::vector<double> incident_old_vx_, transmitted_old_vx_;  // v_{n-1/2}, with damping
  double f1_step_ = 0.0, f2_step_ = 0.0;                      // forces over the last step
  double dx1_ = 0.0, dx2_ = 0.0;  // face displacements over the last step
  double x1_next_ = 0.0, x2_next_ = 0.0;
};

}  // namespace

std::unique_ptr<Platens> make_platens(const Model& model, const FaceDrives& drives,
                                      const SimulationOptions& options, const NodeGroups* groups) {
  const bool shared = options.intact_interfaces == data::IntactInterfaces::shared_nodes;
  if (shared && options.shared_nodes.platen == SharedNodesOptions::Platen::kinematic) {
    assert(groups != nullptr);
    auto platens = std::make_unique<KinematicPlatens>(model, drives, *groups);
    platens->set_damping(options.mass_damping_1_s);
    return platens;
  }
  const double scale = shared ? options.shared_nodes.platen_penalty / model.spring_penalty : 1.0;
  return std::make_unique<PenaltyPlatens>(model, drives, scale);
}

}  // namespace kolsky::solver::detail
