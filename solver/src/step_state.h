#pragma once
// The state the explicit scheme of PAPER.md Eqs. (9)-(10) advances, and the coefficients of one
// step. With mass-proportional damping C = alpha M (Eq. 7):
//   v_{n+1/2} = c_old v_{n-1/2} + c_force (M^-1 F_n + a_body),
//   c_old = (1 - alpha dt / 2) / (1 + alpha dt / 2),  c_force = dt / (1 + alpha dt / 2),
//   u_{n+1} = u_n + dt v_{n+1/2}.
#include <cassert>
#include <utility>
#include <vector>

namespace kolsky::solver::detail {

struct StepConstants {
  double c_old, c_force, dt, alpha;
  double ax, ay;  // body acceleration at t_n (m/s^2)

  static StepConstants of(double dt, double alpha) {
    return {(1.0 - 0.5 * alpha * dt) / (1.0 + 0.5 * alpha * dt),
            dt / (1.0 + 0.5 * alpha * dt),
            dt,
            alpha,
            0.0,
            0.0};
  }
};

// Per node copy (index 3 b + i): u_n and v_{n-1/2} at the start of step n; after the update
// (InterfaceModel::update) v holds v_{n+1/2} and next_x()/next_y() u_{n+1}. The springs mode
// writes u_{n+1} into a second buffer (its block kernel reads the neighbours' u_n), the
// shared-nodes mode in place (in_place: after the forces at u_n nothing reads u_n).
struct State {
  State(int num_nodes, bool in_place_update) : in_place(in_place_update) {
    ux.assign(num_nodes, 0.0);
    uy.assign(num_nodes, 0.0);
    if (!in_place) {
      ux_next.assign(num_nodes, 0.0);
      uy_next.assign(num_nodes, 0.0);
    }
    platen_fx.assign(num_nodes, 0.0);
  }
  int num_nodes() const { return static_cast<int>(ux.size()); }

  bool in_place;
  std::vector<double> ux, uy, ux_next, uy_next, vx, vy;
  int n = 0;
  double t = 0.0;   // t_n = n dt (s)
  double dt = 0.0;  // s

  // Forces at u_n on single copies beside the blocks' (N), consumed (zeroed) by the update:
  // penalty platens (x only, nonzero only on contact copies) and crack or face contact (zero
  // outside `touched`; allocated only when a contact step exists).
  std::vector<double> platen_fx;
  std::vector<double> contact_fx, contact_fy;
  std::vector<int> touched;

  // Of the update of step n: the largest velocity component of v_{n+1/2} after every
  // correction (NaN when one is not finite) and the damping work of the step (J).
  double vmax = 0.0;
  double dissipation_J = 0.0;
  // Since t = 0 (J): damping, Coulomb friction, work of the body acceleration.
  double damping_J = 0.0, friction_J = 0.0, work_body_J = 0.0;

  double* next_x() { return in_place ? ux.data() : ux_next.data(); }
  double* next_y() { return in_place ? uy.data() : uy_next.data(); }
  // u_{n+1} becomes u_n.
  void finish_step() {
    if (!in_place) {
      std::swap(ux, ux_next);
      std::swap(uy, uy_next);
    }
  }
};

}  // namespace kolsky::solver::detail
