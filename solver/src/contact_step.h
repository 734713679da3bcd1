#pragma once
// Contact as a step of the loop (docs/fracture.md "Contact in the loop"): the penalty forces at
// u_n of the broken springs' pairs (springs mode) and of the faces (node to edge, both modes),
// written to State::contact_fx / contact_fy on the copies in State::touched, which the
// interface model's update applies with the blocks' forces. In the shared-nodes mode the broken
// pairs belong to the crack interfaces (crack_interfaces.h), not to this step.
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "contact_system.h"
#include "kolsky/solver/simulate.h"
#include "step_state.h"

namespace kolsky::solver::detail {

// The Coulomb coefficient of every contact: ContactOptions' or the fracture material's (0).
inline double friction_coefficient(const SimulationOptions& options) {
  return options.contact.friction_coefficient.value_or(
      options.fracture ? options.fracture->friction_coefficient : 0.0);
}

class ContactStep {
 public:
  // nullptr when the options ask for no contact of this step (ContactOptions).
  static std::unique_ptr<ContactStep> make(const Model& model, const SimulationOptions& options) {
    if (!options.fracture && !options.contact.without_fracture) return nullptr;
    const bool shared = options.intact_interfaces == data::IntactInterfaces::shared_nodes;
    ContactSettings cs;
    cs.friction_coefficient = friction_coefficient(options);
    cs.broken_pairs = options.contact.broken_pairs && !shared;
    cs.faces = options.contact.faces;
    cs.face_penalty_fraction = options.contact.face_penalty_fraction;
    cs.margin_fraction = options.contact.margin_fraction;
    cs.num_threads = options.num_threads;
    if (shared) {
      // Face contacts of the shared-nodes mode at its own penalty (SharedNodesOptions).
      cs.face_penalty_fraction *= options.shared_nodes.contact_penalty / model.spring_penalty;
    }
    if (!cs.broken_pairs && !cs.faces) return nullptr;
    return std::unique_ptr<ContactStep>(new ContactStep(model, cs));
  }

  // Forces at u_n (v holds v_{n-1/2}) into s->contact_fx/fy and s->touched; adds the
  // frictional work of the increment to s->friction_J. `weight`: 1 - damage per semi-spring.
  void forces(const float* weight, State* s) {
    if (s->contact_fx.empty()) {
      s->contact_fx.assign(s->num_nodes(), 0.0);
      s->contact_fy.assign(s->num_nodes(), 0.0);
    }
    s->friction_J +=
        system_.forces(weight, s->ux.data(), s->uy.data(), s->vx.data(), s->vy.data(), s->dt, s->n,
                       node_step_bound_, s->contact_fx.data(), s->contact_fy.data(), &s->touched);
  }
  // After the update of step n: a bound on any copy's displacement over the step, for the broad
  // phase: |u_{n+1} - u_n| = dt |v_{n+1/2}| <= sqrt(2) dt vmax (vmax the largest velocity
  // component after every correction), with 1 % for round-off (the kinematic platens' rounding
  // of x0 + u, about 1e-17 m a step, is not covered when vmax is tiny; it is nothing against the
  // margin it is compared with).
  void note_step(const State& s) { node_step_bound_ = 1.01 * std::sqrt(2.0) * s.vmax * s.dt; }

  ContactSystem& system() { return system_; }
  double stored_J() const { return system_.stored_J(); }
  int builds() const { return system_.builds(); }

 private:
  ContactStep(const Model& model, const ContactSettings& settings) : system_(model, settings) {}
  ContactSystem system_;
  double node_step_bound_ = std::numeric_limits<double>::infinity();
};

}  // namespace kolsky::solver::detail
