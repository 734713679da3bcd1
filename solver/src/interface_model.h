#pragma once
// The intact interfaces of the CDEM mesh, one model per mode (SimulationOptions::
// intact_interfaces, docs/solver.md): the operations the explicit loop of simulate.cc needs.
//   - springs (springs_model.cc): penalty semi-springs between every pair of coincident copies
//     (Eqs. 1-2); the block kernel gathers each block's CST forces and its share of the springs
//     and advances its own three copies (forces fused with the update);
//   - shared nodes (shared_nodes_model.cc): the copies joined by intact interfaces move as one
//     group (the shared-node finite-element model); a broken interface splits its groups and
//     becomes a cohesive spring and a contact pair (crack_interfaces.h).
#include <memory>
#include <vector>

#include "contact_step.h"
#include "kolsky/solver/fracture.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"
#include "shared_nodes.h"
#include "step_state.h"

namespace kolsky::solver::detail {

class InterfaceModel {
 public:
  virtual ~InterfaceModel() = default;

  // The stable step of central differences for this mode and the options' platens and damping
  // (simulate.h stable_time_step).
  virtual StableStep stable_step() const = 0;
  // Once, before step 0 (the initial velocities in s): makes what the mode keeps consistent.
  virtual void start(State* s) = 0;
  // F_n at u_n of the mesh itself, where the mode computes it apart from the update (shared
  // nodes: the blocks and the crack interfaces, with their friction into s->friction_J; the
  // springs mode fuses it with update()).
  virtual void internal_forces(State* s) = 0;
  // With fracture on: at u_n, breaks the interfaces that fail (fracture.h breaking_mode),
  // appends one CrackEvent per semi-spring to `cracks` and gives the new surfaces to `contact`
  // (nullptr: none).
  virtual void break_interfaces(State* s, ContactStep* contact,
                                std::vector<CrackEvent>* cracks) = 0;
  // Eqs. (9)-(10): v_{n+1/2} and u_{n+1} (s->next_x/y) from F_n and the forces on single
  // copies in s (platen_fx; contact_fx/fy on s->touched), which it zeroes; s->vmax and
  // s->dissipation_J of the step.
  virtual void update(State* s, const StepConstants& c) = 0;
  // At a frame, at u_n: the interfaces' elastic energy, the energy of their contact pairs
  // (shared nodes), and the kinetic energy from v_{n-1/2} (old) and v_{n+1/2} (s).
  virtual double spring_energy_J(const State& s) const = 0;
  virtual double contact_energy_J() const = 0;
  virtual double kinetic_energy_J(const State& s, const std::vector<double>& vx_old,
                                  const std::vector<double>& vy_old) const = 0;
  // The node groups of the shared-nodes mode (kinematic platens act on them), else nullptr.
  virtual const NodeGroups* groups() const { return nullptr; }

  const FractureState& fracture() const { return fracture_; }

 protected:
  InterfaceModel(const Model& model, const SimulationOptions& options)
      : model_(model), options_(options), fracture_(model) {}
  const Model& model_;
  const SimulationOptions& options_;
  FractureState fracture_;
};

// The model of options.intact_interfaces. `model` and `options` must outlive it.
std::unique_ptr<InterfaceModel> make_springs_model(const Model& model,
                                                   const SimulationOptions& options);
std::unique_ptr<InterfaceModel> make_shared_nodes_model(const Model& model,
                                                        const SimulationOptions& options);
inline std::unique_ptr<InterfaceModel> make_interface_model(const Model& model,
                                                            const SimulationOptions& options) {
  return options.intact_interfaces == data::IntactInterfaces::shared_nodes
             ? make_shared_nodes_model(model, options)
             : make_springs_model(model, options);
}

// The stable step of the shared-nodes mode (stable_step.cc).
StableStep shared_nodes_stable_step(const Model& model, const SimulationOptions& options);

}  // namespace kolsky::solver::detail
