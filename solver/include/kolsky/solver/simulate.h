#pragma once
// Explicit dynamics of the CDEM model between two bar platens (PAPER.md Eqs. 7, 9, 10):
//   M u'' + C u' + K u = F_ext,  C = alpha M (mass-proportional damping),
//   v_{n+1/2} = ((1 - alpha dt / 2) v_{n-1/2} + dt M^-1 F_n) / (1 + alpha dt / 2),
//   u_{n+1} = u_n + dt v_{n+1/2}.
// Platens are the rigid flat bar faces, planes x = x_1(t) (incident) and x = x_2(t)
// (transmitted). Specimen nodes touch them by penalty, in compression only. With bar loading
// the platen velocities follow the exact 1D coupling of kolsky::bar (bar_coupling.h), treated
// implicitly in the contact stiffness. t = 0 when the incident front reaches the incident face.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/bar/bar_coupling.h"
#include "kolsky/data/bars.h"
#include "kolsky/data/loading.h"
#include "kolsky/data/scenario.h"
#include "kolsky/solver/fracture.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver {

// Stable time step of central differences for the model, with the platen contact penalties of
// both ends closed when include_contacts (an upper bound on the contact stiffness).
struct StableStep {
  double limit_s = 0.0;  // 2 / omega_max (with the damping correction), omega_max
                         // from Lanczos iterations on M^-1/2 K M^-1/2
  double omega_max_rad_s = 0.0;
  double block_estimate_s = 0.0;    // min over blocks of smallest altitude / P-wave speed
  double gershgorin_bound_s = 0.0;  // 2 / sqrt(max row sum of M^-1 |K|): blocks and springs
  // Shared-nodes mode with fracture: the limit of the fully split mesh with every semi-spring
  // at the contact penalty (stable_step.cc); limit_s is the smaller of it and the intact one.
  // 0 otherwise.
  double fracture_bound_s = 0.0;
  int lanczos_iterations = 0;
};
StableStep stable_time_step(const Model& model, double mass_damping_1_s = 0.0,
                            bool include_contacts = true, int num_threads = 1);

enum class PlatenMode {
  bar,                  // exact 1D coupling to the bar (incident pulse on the incident side)
  prescribed_velocity,  // x'(t) = velocity_m_s(t)
  none,                 // no platen: a free end
};

struct PlatenDrive {
  PlatenMode mode = PlatenMode::bar;
  std::function<double(double)> velocity_m_s;  // for prescribed_velocity
};

// Contact in the loop (docs/fracture.md "Contact in the loop").
struct ContactOptions {
  // Broken (and softening) springs act as contact pairs: penalty in compression only with the
  // stiffness the spring lost ((1 - w) K_n, (1 - w) K_s: never stiffer than the intact spring,
  // so the intact mesh's stable step holds), Coulomb friction. With fracture on.
  bool broken_pairs = true;
  // Node-to-edge contact of faces never joined (flaw faces, outline) and of broken edges,
  // with a grid broad phase; off by default: in the fracture scene it does not yet keep the
  // energy balance (docs/fracture.md). With fracture on, or always when `without_fracture`.
  bool faces = false;
  bool without_fracture = false;
  // Coulomb coefficient; absent: the fracture material's friction_coefficient (0 without).
  std::optional<double> friction_coefficient;
  // Node-to-edge stiffness: fraction * P * M * t * L^2 / (4 A), L the edge, A its block's
  // area (a semi-spring of that edge when the fraction is 1 / 2... see docs/fracture.md).
  double face_penalty_fraction = 0.5;
  // Search margin as a fraction of the mean surface edge length: the grid is rebuilt when a
  // surface node has moved half of it; new surface (broken edges) is admitted at once.
  double margin_fraction = 0.35;

  bool validate(std::string* error) const;
};

// The shared-nodes treatment of intact interfaces (docs/solver.md "Shared nodes"): while an
// interface is intact the node copies at each of its vertices move as one node (the group of
// copies joined by intact semi-springs: one mass, one velocity), which is exactly the
// shared-node finite-element model of the same mesh; a copy splits off when an interface
// breaks. The penalties below replace ModelOptions::penalty for the contacts of this mode, so
// that they do not bring the stable step back down to the springs' (P = 100) limit.
struct SharedNodesOptions {
  // Broken-pair and face contact: P_c in k_n = P_c M / h per interface area (the springs'
  // formula with P_c for P). A closed pair between two single copies adds about 6 P_c c^2 / h^2
  // to omega^2 (against about 11 c^2 / h^2 of the blocks at the shared-nodes limit), so P_c
  // must stay well below 1 for the limit of the intact mesh to hold (at P_c = 1 a fracture run
  // was unstable). Under compressive traction sigma a pair closes by sigma h / (P_c M): 0.85 %
  // of h per 100 MPa at P_c = 1/4 in granite (plane stress).
  double contact_penalty = 0.25;
  // Platen contact: kinematic (the default: the contact copies that would end behind a face are
  // put on it, docs/solver.md "Kinematic platens"; no penetration, no compliance, no stiffness
  // in the stable step) or penalty (platen_penalty below).
  enum class Platen { kinematic, penalty };
  Platen platen = Platen::kinematic;
  // Penalty platens: the springs-mode formula with this for P. It adds the compliance of a
  // layer about 0.3 h / platen_penalty thick at each end (h the end block's altitude,
  // measured: the SHPB modulus 7.6 % low at 4, 2.2 % low at 16), and lowers the limit
  // (0.45 h / c at 4, 0.25 h / c at 16 on a 1 mm strip).
  double platen_penalty = 8.0;

  bool validate(std::string* error) const;
};

struct SimulationOptions {
  // Intact interfaces as penalty semi-springs (default) or shared nodes (see above).
  data::IntactInterfaces intact_interfaces = data::IntactInterfaces::springs;
  SharedNodesOptions shared_nodes;
  // Springs mode: what the breaking check compares with the strengths (data/scenario.h). The
  // shared-nodes mode always uses the blocks' stresses.
  data::BreakingTraction breaking_traction = data::BreakingTraction::spring_force;
  // Co-rotational blocks (docs/solver.md "Co-rotation"): stresses from the Biot strain in each
  // block's rotated axes, so that a turning fragment holds no spurious strain. Shared-nodes
  // mode only; off: linear small-strain blocks.
  bool corotational_blocks = false;
  double end_time_s = 0.0;
  double time_step_s = 0.0;               // 0: time_step_safety * the stable limit
  double time_step_safety = 0.9;          // default fraction of the stable limit
  bool allow_unstable_time_step = false;  // test-only: run a step above the limit anyway
  // The limit from stable_time_step() for this model, damping and contacts, when already known
  // (repeated runs); computed when absent.
  std::optional<StableStep> stable_step;
  double mass_damping_1_s = 0.0;  // alpha of C = alpha M
  int num_threads = 1;
  std::vector<double> output_times_s;  // frames; each taken at the nearest step
  PlatenDrive incident;
  PlatenDrive transmitted;
  double gauge_sample_interval_s = 1e-7;
  // Gauge records start this long before the incident front reaches the incident gauge (a
  // quiet pre-trigger stretch, as a real record has).
  double gauge_pretrigger_s = 20e-6;
  // A run stops as diverged when a nodal speed exceeds this or is not finite.
  double max_speed_m_s = 1e5;
  // Brittle spring breaking (fracture.h, docs/fracture.md) by this material's strengths,
  // checked at every step; springs never break when absent.
  std::optional<data::Material> fracture;
  ContactOptions contact;
  // Uniform body acceleration (m/s^2) of every node at time t (empty: none); its work enters
  // Energy::work_body_J.
  std::function<double(double)> body_acceleration_x_m_s2, body_acceleration_y_m_s2;
  // Initial nodal velocities (empty: at rest), num_nodes() entries each.
  std::vector<double> initial_vx, initial_vy;
  // Called from the calling thread about every progress_interval_steps with (t, end time).
  std::function<void(double, double)> progress;
  int progress_interval_steps = 2000;
  // Set from elsewhere (a SIGINT handler) to stop; checked every step. The run then ends as
  // Termination::interrupted with the frames, gauges and cracks of the steps done so far.
  const std::atomic<bool>* interrupt = nullptr;

  bool validate(std::string* error) const;
};

struct Energy {
  double kinetic_J = 0.0;
  double block_strain_J = 0.0;
  double spring_J = 0.0;
  double contact_J = 0.0;    // penalty energy of platen, crack and face contacts
  double work_bars_J = 0.0;  // work done on the specimen by the platens, from t = 0
  double damping_J = 0.0;    // dissipated by damping, from t = 0
  double fracture_J = 0.0;   // dissipated by breaking and softening springs, from t = 0
  double friction_J = 0.0;   // dissipated by Coulomb friction in contacts, from t = 0
  double work_body_J = 0.0;  // work of the body acceleration, from t = 0
  // Stored plus dissipated minus supplied: zero for an exact balance.
  double balance_J() const {
    return kinetic_J + block_strain_J + spring_J + contact_J + damping_J + fracture_J + friction_J -
           work_bars_J - work_body_J;
  }
  double dissipated_J() const { return damping_J + fracture_J + friction_J; }
  double mechanical_J() const { return kinetic_J + block_strain_J + spring_J + contact_J; }
};

struct Frame {
  double requested_time_s = 0.0;
  double time_s = 0.0;  // of the step it was taken at
  int step = 0;
  std::vector<double> ux, uy, vx, vy;       // per node
  std::vector<double> sxx, syy, sxy;        // per block (Pa)
  std::vector<std::uint8_t> spring_intact;  // per semi-spring at the frame
  Energy energy;
  double incident_platen_m = 0.0, transmitted_platen_m = 0.0;
  double incident_force_N = 0.0, transmitted_force_N = 0.0;
};

enum class Termination {
  finished,           // reached the end time
  invalid_options,    // nothing run
  time_step_refused,  // requested step above the stable limit; nothing run
  diverged,           // stopped: the solution blew up
  interrupted,        // stopped by SimulationOptions::interrupt; results up to end_time_s
};

const char* termination_name(Termination termination);

struct PlatenHistory {
  std::vector<double> time_s;
  std::vector<double> incident_position_m, transmitted_position_m;
  std::vector<double> incident_force_N, transmitted_force_N;  // compressive positive
};

struct SimulationResult {
  Termination termination = Termination::invalid_options;
  std::string message;
  StableStep stable;
  double time_step_s = 0.0;
  int steps = 0;
  double end_time_s = 0.0;  // time reached
  std::vector<Frame> frames;
  bar::FaceWaves face_waves;                // eps_i, eps_r, eps_t at the faces, one sample per step
  bar::GaugeSignals gauges;                 // at the gauges, every gauge_sample_interval_s
  PlatenHistory platens;                    // every gauge_sample_interval_s
  std::vector<std::uint8_t> spring_intact;  // per semi-spring at the end
  std::vector<CrackEvent> cracks;           // every broken spring, in time order
  std::vector<float> spring_weight;         // per semi-spring at the end: 1 - damage
  // Per semi-spring: when its weight reached 0 (s), +infinity for one that never did.
  std::vector<double> spring_open_time_s;
  int contact_builds = 0;  // broad-phase grid builds of face contact

  bool ok() const { return termination == Termination::finished; }
};

// The stable step simulate() uses for these options: stable_time_step() in the springs mode;
// in the shared-nodes mode omega_max from Lanczos iterations on the group-reduced operator
// M_g^-1/2 P^T K P M_g^-1/2 (P copies a group's displacement to its node copies, M_g the group
// masses) of the intact mesh, with the platen penalties of SharedNodesOptions closed when a
// platen is present. block_estimate_s and gershgorin_bound_s refer to the same operator.
StableStep stable_time_step(const Model& model, const SimulationOptions& options);

// Runs the model. `bars` and `pulse` are used by platens in PlatenMode::bar.
SimulationResult simulate(const Model& model, const data::BarSetup& bars,
                          const data::IncidentPulse& pulse, const SimulationOptions& options);

}  // namespace kolsky::solver
