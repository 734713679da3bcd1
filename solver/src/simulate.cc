// simulate(): the explicit scheme of PAPER.md Eqs. (9)-(10) over named steps. The state
// (step_state.h) holds u_n, v_{n-1/2}, the forces on single copies and t_n; each step
//   1. F_n at u_n: the mesh's own forces (interface_model.h), breaking (fracture.h), contact
//      (contact_step.h) and the platens (platen.h);
//   2. a frame, when one is due, at u_n (run_output.h);
//   3. v_{n+1/2} = c_old v_{n-1/2} + c_force M^-1 F_n, u_{n+1} = u_n + dt v_{n+1/2} (the
//      interface model's update), then the kinematic platens' constraint;
//   4. the divergence check, the frame's velocities and energies, the faces' next positions.
#include "kolsky/solver/simulate.h"

#include <cmath>
#include <optional>
#include <sstream>

#include "contact_step.h"
#include "interface_model.h"
#include "platen.h"
#include "run_output.h"
#include "step_state.h"

namespace kolsky::solver {
namespace {

std::string format_s(double seconds) {
  std::ostringstream out;
  out.precision(6);
  out << seconds << " s";
  return out.str();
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

namespace {

// The checks of the inputs beyond SimulationOptions::validate(), then the step of the run;
// nothing (r's termination and message set) when it cannot run.
std::optional<double> checked_time_step(const Model& model, const data::BarSetup& bars,
                                        const SimulationOptions& options,
                                        const detail::InterfaceModel& mode, SimulationResult* r) {
  if (!options.initial_vx.empty() &&
      static_cast<int>(options.initial_vx.size()) != model.num_nodes()) {
    r->termination = Termination::invalid_options;
    r->message = "initial velocities must have one entry per node";
    return std::nullopt;
  }
  const bool bar_in = options.incident.mode == PlatenMode::bar;
  const bool bar_out = options.transmitted.mode == PlatenMode::bar;
  if ((bar_in && !(bars.incident.wave_speed_m_s() > 0.0 && bars.incident.area_m2() > 0.0)) ||
      (bar_out && !(bars.transmitted.wave_speed_m_s() > 0.0 && bars.transmitted.area_m2() > 0.0))) {
    r->termination = Termination::invalid_options;
    r->message = "bar platens need bars with positive modulus, density and diameter";
    return std::nullopt;
  }
  r->stable = options.stable_step ? *options.stable_step : mode.stable_step();
  const double dt = options.time_step_safety * r->stable.limit_s;
  if (options.time_step_s > 0.0) {
    if (options.time_step_s > r->stable.limit_s && !options.allow_unstable_time_step) {
      r->termination = Termination::time_step_refused;
      r->message = "requested time step " + format_s(options.time_step_s) +
                   " exceeds the stable limit " + format_s(r->stable.limit_s) +
                   " (default step: " + format_s(dt) + ")";
      return std::nullopt;
    }
    return options.time_step_s;
  }
  return dt;
}

// Work of the body acceleration over the step: dt a . p, p the momentum at v_{n+1/2}.
double body_work_J(const Model& model, const detail::State& s, double ax, double ay) {
  double px = 0.0, py = 0.0;
  for (int i = 0; i < s.num_nodes(); ++i) {
    px += model.node_mass[i / 3] * s.vx[i];
    py += model.node_mass[i / 3] * s.vy[i];
  }
  return s.dt * (ax * px + ay * py);
}

}  // namespace

SimulationResult simulate(const Model& model, const data::BarSetup& bars,
                          const data::IncidentPulse& pulse, const SimulationOptions& options) {
  SimulationResult r;
  std::string error;
  if (!options.validate(&error)) {
    r.termination = Termination::invalid_options;
    r.message = error;
    return r;
  }
  const std::unique_ptr<detail::InterfaceModel> mesh = detail::make_interface_model(model, options);
  const std::optional<double> step = checked_time_step(model, bars, options, *mesh, &r);
  if (!step) return r;
  const double dt = *step;
  r.time_step_s = dt;
  const int nsteps = static_cast<int>(std::ceil(options.end_time_s / dt - 1e-9));

  detail::State s(model.num_nodes(), mesh->groups() != nullptr);
  s.dt = dt;
  s.vx = options.initial_vx;
  s.vy = options.initial_vy;
  s.vx.resize(model.num_nodes(), 0.0);
  s.vy.resize(model.num_nodes(), 0.0);
  mesh->start(&s);
  const std::unique_ptr<detail::ContactStep> contact = detail::ContactStep::make(model, options);
  const detail::FaceDrives drives(bars, pulse, options);
  const std::unique_ptr<detail::Platens> platens =
      detail::make_platens(model, drives, options, mesh->groups());
  detail::FrameSchedule schedule(options.output_times_s, options.end_time_s, dt, nsteps);
  detail::FaceHistory faces(drives, nsteps);
  detail::StepConstants c = detail::StepConstants::of(dt, options.mass_damping_1_s);
  std::vector<double> vx_old, vy_old;  // v_{n-1/2} at a frame
  r.termination = Termination::finished;

  for (s.n = 0;; ++s.n) {
    s.t = s.n * dt;
    // 1. F_n at u_n.
    mesh->internal_forces(&s);
    if (options.fracture) mesh->break_interfaces(&s, contact.get(), &r.cracks);
    if (contact) contact->forces(mesh->fracture().weight.data(), &s);
    platens->contact_forces(&s);
    faces.record(s.t, *platens);
    // 2. The frame at u_n.
    std::optional<Frame> frame;
    if (schedule.due(s.n)) {
      frame = detail::begin_frame(model, options, s, *mesh, *platens, contact.get(),
                                  schedule.requested_time_s());
      vx_old = s.vx;
      vy_old = s.vy;
    } else if (s.n >= nsteps) {
      r.steps = nsteps;
      r.end_time_s = s.t;
      break;
    }
    // 3. Eqs. (9)-(10), then the kinematic platens' constraint.
    c.ax = options.body_acceleration_x_m_s2 ? options.body_acceleration_x_m_s2(s.t) : 0.0;
    c.ay = options.body_acceleration_y_m_s2 ? options.body_acceleration_y_m_s2(s.t) : 0.0;
    platens->before_update(s);
    mesh->update(&s, c);
    if (platens->constrain(&s, c)) faces.revise(*platens);
    if (options.body_acceleration_x_m_s2 || options.body_acceleration_y_m_s2) {
      s.work_body_J += body_work_J(model, s, c.ax, c.ay);
    }
    // 4. Divergence, the frame's velocities, the end, the faces at t_{n+1}.
    if (!(s.vmax <= options.max_speed_m_s)) {
      r.termination = Termination::diverged;
      std::ostringstream msg;
      msg << "the solution diverged at step " << s.n + 1 << " (t = " << format_s(s.t + dt)
          << "): a nodal speed of " << s.vmax << " m/s exceeds " << options.max_speed_m_s
          << " m/s; time step " << format_s(dt) << ", stable limit " << format_s(r.stable.limit_s);
      r.message = msg.str();
      r.steps = s.n;
      r.end_time_s = s.t;
      break;
    }
    if (contact) contact->note_step(s);
    if (frame) {
      detail::finish_frame(s, *mesh, *platens, vx_old, vy_old, &*frame);
      r.frames.push_back(std::move(*frame));
      // Several requested times may fall on this step.
      for (const double requested : schedule.advance(s.n)) {
        Frame copy = r.frames.back();
        copy.requested_time_s = requested;
        r.frames.push_back(std::move(copy));
      }
    }
    if (s.n >= nsteps) {
      r.steps = nsteps;
      r.end_time_s = s.t;
      break;
    }
    if (options.interrupt && options.interrupt->load(std::memory_order_relaxed)) {
      r.termination = Termination::interrupted;
      r.message = "interrupted at step " + std::to_string(s.n) + " (t = " + format_s(s.t) + ")";
      r.steps = s.n;
      r.end_time_s = s.t;
      break;
    }
    s.damping_J += s.dissipation_J;
    platens->advance(s);
    s.finish_step();
    if (options.progress && (s.n + 1) % options.progress_interval_steps == 0) {
      options.progress(s.t + dt, options.end_time_s);
    }
  }

  r.spring_intact = mesh->fracture().intact;
  r.spring_weight = mesh->fracture().weight;
  r.spring_open_time_s = mesh->fracture().open_time_s;
  if (contact) r.contact_builds = contact->builds();
  faces.write(options, dt, &r);
  return r;
}

}  // namespace kolsky::solver
