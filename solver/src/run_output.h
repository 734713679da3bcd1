#pragma once
// What simulate() records while it steps: the frames at the requested times, the face samples
// of every step, and from them the face waves, gauge records and platen histories of the
// result (docs/solver.md "Bars and platens", "Output").
#include <cstddef>
#include <utility>
#include <vector>

#include "interface_model.h"
#include "kolsky/solver/simulate.h"
#include "platen.h"
#include "step_state.h"

namespace kolsky::solver::detail {

// Each requested time in [0, end] taken at its nearest step, in step order.
class FrameSchedule {
 public:
  FrameSchedule(const std::vector<double>& times_s, double end_time_s, double dt, int nsteps);
  bool due(int n) const { return next_ < steps_.size() && steps_[next_].first == n; }
  double requested_time_s() const { return steps_[next_].second; }
  // Past the frame of step n; returns the further requested times that fall on it.
  std::vector<double> advance(int n);

 private:
  std::vector<std::pair<int, double>> steps_;
  std::size_t next_ = 0;
};

// The frame of step n at u_n, before the update; finish_frame() completes it after.
Frame begin_frame(const Model& model, const SimulationOptions& options, const State& s,
                  const InterfaceModel& interfaces, const Platens& platens,
                  const ContactStep* contact, double requested_time_s);
// With v_{n+1/2} in s and v_{n-1/2} in (vx_old, vy_old): kinetic energy, mean velocities, and
// the face forces and work at t_n (final once Platens::constrain() has run).
void finish_frame(const State& s, const InterfaceModel& interfaces, const Platens& platens,
                  const std::vector<double>& vx_old, const std::vector<double>& vy_old,
                  Frame* frame);

// One sample per step: face positions, forces and strains at t_n.
class FaceHistory {
 public:
  explicit FaceHistory(const FaceDrives& drives, int nsteps) : drives_(drives) {
    x1_.reserve(nsteps + 1);
  }
  void record(double t, const Platens& platens);
  // The face forces of the last sample from `platens` again (after Platens::constrain()).
  void revise(const Platens& platens);
  // Face waves (from t = -pad dt, the incident wave from the pulse itself), gauge records and
  // platen histories into r.
  void write(const SimulationOptions& options, double dt, SimulationResult* r) const;

 private:
  const FaceDrives& drives_;
  std::vector<double> x1_, x2_, f1_, f2_, ei_, er_, et_;
};

}  // namespace kolsky::solver::detail
