#pragma once
// Forward models with closed-form answers for the calibrator's twin tests; independent of the
// calibrator and of the CDEM solver.
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>

#include "kolsky/calibrate/calibrator.h"

namespace kolsky::calibrate::testing {

// Linear elastic specimen too short to hold a wave (massless spring of stiffness
// k = E A_s / L) between two identical elastic bars, struck by a half-sine incident pulse
// eps_i = A sin(pi t / T) on [0, T]. Bar coupling (DESIGN.md physics notes): F_1 = F_2 = F,
// eps_t = F / (E_b A_b), eps_r = eps_t - eps_i, and d delta / dt = v_1 - v_2 gives
//   d eps_t / dt = (eps_i - eps_t) / tau,   tau = E_b A_b L / (2 E A_s C_b),
// solved exactly:
//   eps_t = A / (1 + w^2 tau^2) (sin wt - w tau cos wt + w tau e^{-t/tau})  (t <= T),
//   eps_t = eps_t(T) e^{-(t - T)/tau}  (t > T).
// Face displacements u_1 = C_b int (2 eps_i - eps_t), u_2 = C_b int eps_t; the field is the
// uniform strain between them: ux = u_1 + (u_2 - u_1)(x - x_1)/L, uy = nu (u_1 - u_2) y / L.
// The specimen modulus is E = youngs_modulus * kn_factor: only the product is measurable.
struct SpringSpecimen {
  double bar_modulus_Pa = 210e9;
  double bar_density = 7800.0;
  double bar_area_m2 = 4.418e-3;
  double specimen_area_m2 = 1.5e-3;
  double length_m = 0.02;
  double poisson = 0.22;
  double amplitude = 1e-3;
  double duration_s = 100e-6;

  double bar_speed() const { return std::sqrt(bar_modulus_Pa / bar_density); }
  double tau(double modulus_Pa) const {
    return bar_modulus_Pa * bar_area_m2 * length_m /
           (2.0 * modulus_Pa * specimen_area_m2 * bar_speed());
  }
};

class SpringShot : public SimulatedShot {
 public:
  SpringShot(const SpringSpecimen& s, double modulus_Pa) : s_(s), tau_(s.tau(modulus_Pa)) {}
  double eps_i(double t) const {
    return t <= 0.0 || t >= s_.duration_s ? 0.0 : s_.amplitude * std::sin(w() * t);
  }
  double int_eps_i(double t) const {
    const double tc = std::clamp(t, 0.0, s_.duration_s);
    return s_.amplitude / w() * (1.0 - std::cos(w() * tc));
  }
  double eps_t(double t) const {
    if (t <= 0.0) return 0.0;
    if (t <= s_.duration_s) return inner(t);
    return inner(s_.duration_s) * std::exp(-(t - s_.duration_s) / tau_);
  }
  double int_eps_t(double t) const {
    if (t <= 0.0) return 0.0;
    const double wt = w() * tau_;
    const double c = s_.amplitude / (1.0 + wt * wt);
    auto inner_int = [&](double u) {
      return c * ((1.0 - std::cos(w() * u)) / w() - tau_ * std::sin(w() * u) +
                  wt * tau_ * (1.0 - std::exp(-u / tau_)));
    };
    if (t <= s_.duration_s) return inner_int(t);
    return inner_int(s_.duration_s) +
           inner(s_.duration_s) * tau_ * (1.0 - std::exp(-(t - s_.duration_s) / tau_));
  }
  double gauge(GaugeChannel c, double t) const override {
    switch (c) {
      case GaugeChannel::incident:
        return eps_i(t);
      case GaugeChannel::reflected:
        return eps_t(t) - eps_i(t);
      case GaugeChannel::transmitted:
        return eps_t(t);
      case GaugeChannel::stress:
        return s_.bar_modulus_Pa * s_.bar_area_m2 * eps_t(t) / s_.specimen_area_m2;
    }
    return 0.0;
  }
  void displacement(double x, double y, double t, double* ux, double* uy) const override {
    const double cb = s_.bar_speed();
    const double u1 = cb * (2.0 * int_eps_i(t) - int_eps_t(t));
    const double u2 = cb * int_eps_t(t);
    const double l = s_.length_m;
    *ux = u1 + (u2 - u1) * (x + 0.5 * l) / l;
    *uy = s_.poisson * (u1 - u2) * y / l;
  }

 private:
  double w() const { return std::numbers::pi / s_.duration_s; }
  double inner(double t) const {
    const double wt = w() * tau_;
    return s_.amplitude / (1.0 + wt * wt) *
           (std::sin(w() * t) - wt * std::cos(w() * t) + wt * std::exp(-t / tau_));
  }
  SpringSpecimen s_;
  double tau_;
};

// Simulation parameters kn_factor (default 1) and youngs_modulus (default 44.9 GPa).
// Optionally fails: runs whose kn_factor exceeds fail_above report a diverged run; the run
// numbered nan_run (1-based, counting every call) returns NaN values.
class SpringModel : public ForwardModel {
 public:
  explicit SpringModel(SpringSpecimen s = {}) : s_(s) {}
  double fail_above = std::numeric_limits<double>::infinity();
  int nan_run = 0;
  mutable std::atomic<int> runs{0};

  ForwardResult run(const ParameterValues& p) const override {
    const int run_number = ++runs;
    const double kn = p.count("kn_factor") ? p.at("kn_factor") : 1.0;
    const double e = p.count("youngs_modulus") ? p.at("youngs_modulus") : 44.9e9;
    if (kn > fail_above)
      return {ForwardStatus::failed, "diverged: test model above its limit", nullptr};
    if (run_number == nan_run) {
      return {ForwardStatus::ok, "", std::make_shared<SpringShot>(s_, std::nan(""))};
    }
    return {ForwardStatus::ok, "", std::make_shared<SpringShot>(s_, e * kn)};
  }

 private:
  SpringSpecimen s_;
};

// A displacement field with strong gradients, for placement tests:
//   ux = U sin(2 pi x / L) r(t),  uy = U cos(2 pi y / L) r(t),  r(t) = t / T_r clipped to [0,1]
// with U = amplitude_m * kn_factor.
class WavyShot : public SimulatedShot {
 public:
  WavyShot(double amplitude_m, double wavelength_m, double ramp_s)
      : u_(amplitude_m), l_(wavelength_m), t_(ramp_s) {}
  double gauge(GaugeChannel, double) const override { return 0.0; }
  void displacement(double x, double y, double t, double* ux, double* uy) const override {
    const double r = std::clamp(t / t_, 0.0, 1.0);
    *ux = u_ * std::sin(2.0 * std::numbers::pi * x / l_) * r;
    *uy = u_ * std::cos(2.0 * std::numbers::pi * y / l_) * r;
  }

 private:
  double u_, l_, t_;
};

class WavyModel : public ForwardModel {
 public:
  ForwardResult run(const ParameterValues& p) const override {
    const double kn = p.count("kn_factor") ? p.at("kn_factor") : 1.0;
    return {ForwardStatus::ok, "", std::make_shared<WavyShot>(5e-4 * kn, 12e-3, 40e-6)};
  }
};

}  // namespace kolsky::calibrate::testing
