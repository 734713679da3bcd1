#include "run_output.h"

#include <algorithm>
#include <cmath>

#include "kolsky/bar/bar_coupling.h"

namespace kolsky::solver::detail {
namespace {

// Linear interpolation of per-step samples v_k at t = k dt.
double at_time(const std::vector<double>& v, double dt, double t) {
  if (v.empty()) return 0.0;
  const double s = std::clamp(t / dt, 0.0, static_cast<double>(v.size() - 1));
  const auto k = static_cast<std::size_t>(std::floor(s));
  if (k + 1 >= v.size()) return v.back();
  const double w = s - static_cast<double>(k);
  return (1.0 - w) * v[k] + w * v[k + 1];
}

}  // namespace

FrameSchedule::FrameSchedule(const std::vector<double>& times_s, double end_time_s, double dt,
                             int nsteps) {
  for (double t : times_s) {
    if (t < 0.0 || t > end_time_s * (1.0 + 1e-12)) continue;
    steps_.emplace_back(std::min(nsteps, static_cast<int>(std::lround(t / dt))), t);
  }
  std::sort(steps_.begin(), steps_.end());
}

std::vector<double> FrameSchedule::advance(int n) {
  std::vector<double> more;
  while (next_ + 1 < steps_.size() && steps_[next_ + 1].first == n) {
    ++next_;
    more.push_back(steps_[next_].second);
  }
  ++next_;
  return more;
}

Frame begin_frame(const Model& model, const SimulationOptions& options, const State& s,
                  const InterfaceModel& interfaces, const Platens& platens,
                  const ContactStep* contact, double requested_time_s) {
  const int nb = model.num_blocks;
  Frame frame;
  frame.requested_time_s = requested_time_s;
  frame.time_s = s.t;
  frame.step = s.n;
  frame.ux = s.ux;
  frame.uy = s.uy;
  frame.sxx.resize(nb);
  frame.syy.resize(nb);
  frame.sxy.resize(nb);
  block_stresses(model, s.ux.data(), s.uy.data(), frame.sxx.data(), frame.syy.data(),
                 frame.sxy.data(), options.corotational_blocks);
  frame.energy.block_strain_J =
      block_strain_energy(model, s.ux.data(), s.uy.data(), options.corotational_blocks);
  frame.energy.spring_J = interfaces.spring_energy_J(s);
  frame.energy.contact_J =
      platens.stored_J() + (contact ? contact->stored_J() : 0.0) + interfaces.contact_energy_J();
  frame.energy.friction_J = s.friction_J;
  frame.energy.work_body_J = s.work_body_J;
  frame.energy.damping_J = s.damping_J;
  frame.energy.fracture_J = interfaces.fracture().dissipated_J;
  frame.spring_intact = interfaces.fracture().intact;
  frame.incident_platen_m = platens.incident_position_m();
  frame.transmitted_platen_m = platens.transmitted_position_m();
  return frame;
}

void finish_frame(const State& s, const InterfaceModel& interfaces, const Platens& platens,
                  const std::vector<double>& vx_old, const std::vector<double>& vy_old,
                  Frame* frame) {
  const int nn = s.num_nodes();
  frame->incident_force_N = platens.incident_force_N();
  frame->transmitted_force_N = platens.transmitted_force_N();
  frame->energy.work_bars_J = platens.work_J();
  frame->energy.kinetic_J = interfaces.kinetic_energy_J(s, vx_old, vy_old);
  frame->vx.resize(nn);
  frame->vy.resize(nn);
  for (int i = 0; i < nn; ++i) {
    frame->vx[i] = 0.5 * (s.vx[i] + vx_old[i]);
    frame->vy[i] = 0.5 * (s.vy[i] + vy_old[i]);
  }
}

void FaceHistory::record(double t, const Platens& platens) {
  const double eps_i = drives_.incident_strain(t);
  x1_.push_back(platens.incident_position_m());
  x2_.push_back(platens.transmitted_position_m());
  f1_.push_back(0.0);
  f2_.push_back(0.0);
  ei_.push_back(eps_i);
  er_.push_back(0.0);
  et_.push_back(0.0);
  revise(platens);
}

void FaceHistory::revise(const Platens& platens) {
  const double f1 = platens.incident_force_N(), f2 = platens.transmitted_force_N();
  f1_.back() = f1;
  f2_.back() = f2;
  er_.back() = drives_.bar_in ? bar::reflected_strain(drives_.bars.incident, ei_.back(), f1) : 0.0;
  et_.back() = drives_.bar_out ? bar::transmitted_strain(drives_.bars.transmitted, f2) : 0.0;
}

void FaceHistory::write(const SimulationOptions& options, double dt, SimulationResult* r) const {
  const data::BarSetup& bars = drives_.bars;
  const bool bar_in = drives_.bar_in, bar_out = drives_.bar_out;
  const double lag_i =
      bar_in ? bars.incident.gauge_distance_m / bars.incident.wave_speed_m_s() : 0.0;
  const double lag_t =
      bar_out ? bars.transmitted.gauge_distance_m / bars.transmitted.wave_speed_m_s() : 0.0;
  const double pre = bar_in || bar_out ? options.gauge_pretrigger_s : 0.0;
  const int pad = static_cast<int>(std::ceil((lag_i + pre) / dt)) + 1;
  const int recorded = static_cast<int>(ei_.size());
  bar::FaceWaves& waves = r->face_waves;
  waves.dt_s = dt;
  waves.start_s = -pad * dt;
  waves.incident.resize(pad + recorded + pad);
  for (std::size_t k = 0; k < waves.incident.size(); ++k) {
    waves.incident[k] = drives_.incident_strain(waves.start_s + static_cast<double>(k) * dt);
  }
  waves.reflected.assign(pad, 0.0);
  waves.transmitted.assign(pad, 0.0);
  waves.reflected.insert(waves.reflected.end(), er_.begin(), er_.end());
  waves.transmitted.insert(waves.transmitted.end(), et_.begin(), et_.end());

  const double t_end = (recorded - 1) * dt;
  const double hs = options.gauge_sample_interval_s;
  if (bar_in || bar_out) {
    std::vector<double> times;
    const double t_last = t_end + std::min(lag_i, lag_t);
    const double t_first = -lag_i - pre;
    const auto count = static_cast<long>(std::floor((t_last - t_first) / hs + 1e-9)) + 1;
    for (long k = 0; k < count; ++k) times.push_back(t_first + static_cast<double>(k) * hs);
    r->gauges = bar::gauge_signals(bars, waves, times);
  }
  const auto samples = static_cast<long>(std::floor(t_end / hs + 1e-9)) + 1;
  PlatenHistory& p = r->platens;
  for (long k = 0; k < samples; ++k) {
    const double tk = static_cast<double>(k) * hs;
    p.time_s.push_back(tk);
    p.incident_position_m.push_back(at_time(x1_, dt, tk));
    p.transmitted_position_m.push_back(at_time(x2_, dt, tk));
    p.incident_force_N.push_back(at_time(f1_, dt, tk));
    p.transmitted_force_N.push_back(at_time(f2_, dt, tk));
  }
}

}  // namespace kolsky::solver::detail
