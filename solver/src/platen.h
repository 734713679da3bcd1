#pragma once
// The platens of the loop (docs/solver.md "Bars and platens", "Kinematic platens"): the rigid
// flat faces x = x_1(t) (incident) and x = x_2(t) (transmitted), driven by the bars (exact 1D
// coupling, bar_coupling.h), by a prescribed velocity, or absent (PlatenDrive). Two strategies:
//   - penalty: contact copies behind a face feel k g (compression only) at u_n, written to
//     State::platen_fx; the faces move by the bar coupling, implicit in the contact stiffness;
//   - kinematic (shared-nodes mode): after the update, the groups that would end behind a face
//     are put on it (kinematic_platen.h); the face moves with the force this takes.
// Both keep the faces' positions at t_n, the face forces at t_n (compressive positive), the
// work done on the specimen since t = 0 and the penalty energy held.
#include <memory>
#include <vector>

#include "kolsky/data/bars.h"
#include "kolsky/data/loading.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"
#include "shared_nodes.h"
#include "step_state.h"

namespace kolsky::solver::detail {

// What drives the two faces.
struct FaceDrives {
  FaceDrives(const data::BarSetup& bars, const data::IncidentPulse& pulse,
             const SimulationOptions& options);
  // eps_i = sigma_pulse(t) / E_b at the incident face (0 without an incident bar).
  double incident_strain(double t) const {
    return bar_in ? pulse.stress_Pa(t) / bars.incident.youngs_modulus_Pa : 0.0;
  }
  const data::BarSetup& bars;
  const data::IncidentPulse& pulse;
  const PlatenDrive& incident;
  const PlatenDrive& transmitted;
  bool bar_in, bar_out;      // driven by a bar
  bool touch_in, touch_out;  // present (PlatenMode::none: a free end)
  double z_in, z_out;        // bar impedances (kg/s), 0 without a bar
};

class Platens {
 public:
  virtual ~Platens() = default;
  // At u_n (v_{n-1/2} in s): penalty contact forces into s->platen_fx and the work of the
  // last step; kinematic: nothing yet (the step's face forces are 0 until constrain()).
  virtual void contact_forces(State* s) = 0;
  // Before the update: what constrain() needs of v_{n-1/2}.
  virtual void before_update(const State& s) = 0;
  // After the unconstrained update (v_{n+1/2}, u_{n+1} in s): kinematic faces put their copies
  // on the face (s->vmax, s->dissipation_J corrected) and set the face forces at t_n and the
  // work; returns whether the face forces at t_n changed (penalty: false, nothing done).
  virtual bool constrain(State* s, const StepConstants& c) = 0;
  // The faces' positions at t_{n+1}.
  virtual void advance(const State& s) = 0;

  double incident_position_m() const { return x1_; }
  double transmitted_position_m() const { return x2_; }
  double incident_force_N() const { return f1_; }  // at t_n
  double transmitted_force_N() const { return f2_; }
  double work_J() const { return work_J_; }      // on the specimen, since t = 0
  double stored_J() const { return stored_J_; }  // penalty energy at u_n

 protected:
  Platens(const Model& model, const FaceDrives& drives)
      : model_(model), drives_(drives), x1_(model.min_x()), x2_(model.max_x()) {}
  const Model& model_;
  const FaceDrives& drives_;
  double x1_, x2_;
  double f1_ = 0.0, f2_ = 0.0;
  double work_J_ = 0.0, stored_J_ = 0.0;
};

// The options' platens: penalty (the model's contact stiffness in the springs mode, scaled by
// SharedNodesOptions::platen_penalty / P in the shared-nodes mode) or kinematic (shared-nodes
// mode, over `groups`, which must outlive the object).
std::unique_ptr<Platens> make_platens(const Model& model, const FaceDrives& drives,
                                      const SimulationOptions& options, const NodeGroups* groups);

}  // namespace kolsky::solver::detail
