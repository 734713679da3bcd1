#pragma once
// One CDEM run of a scenario: the chain scenario -> mesh -> model -> options -> simulate, written
// once for every caller (kolsky simulate, the study, synth, tradeoff, the calibrator's forward
// model). The scenario is taken as given: overrides (data::override_scenario) are applied before,
// so that /setup stores what is run.
//
// The run's options come from the scenario (solver::scenario_simulation_options: end time, frame
// times, gauge sampling, platens on both bars, the [mesh] interface choices) with the choices of
// RunOptions on top. Nothing here prints or reads the terminal: progress is a callback, Ctrl-C a
// flag, both from the caller.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/data/scenario.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"

namespace kolsky::run {

struct RunOptions {
  int num_threads = 1;            // OpenMP threads of the run; the result does not depend on it
  double time_step_s = 0.0;       // 0: time_step_safety times the stable limit
  double time_step_safety = 0.9;  // fraction of the stable limit when time_step_s is 0
  double mass_damping_1_s = 0.0;  // alpha of C = alpha M
  // Ends the run here instead of the scenario's output.end_time_s (> 0).
  std::optional<double> end_time_s;
  // Frames at these times instead of the scenario's (data::output_times_s); empty: no frames.
  std::optional<std::vector<double>> output_times_s;
  // Breaking by the scenario's strengths, softening with its fracture energies, with broken-pair
  // contact and, with face_contact, node-to-face contact of faces never joined and of broken
  // edges (docs/fracture.md "Contact in the loop").
  bool fracture = false;
  bool face_contact = true;
  solver::ModelOptions model;
  // Called from the calling thread about every progress_interval_steps with (t, end time) in s;
  // may be empty.
  std::function<void(double t_s, double end_s)> progress;
  int progress_interval_steps = 2000;
  // Checked at every step; when set the run ends as solver::Termination::interrupted with what it
  // computed so far. May be null.
  const std::atomic<bool>* interrupt = nullptr;

  bool validate(std::string* error) const;
};

// The scenario's specimen meshed (gmsh: call from one thread at a time) and its block model.
struct PreparedRun {
  solver::Mesh mesh;
  solver::Model model;
  double wall_s = 0.0;  // meshing and model building
};

// Throws data::InputError for unusable settings, std::runtime_error when gmsh fails.
solver::Mesh mesh_scenario(const data::Scenario& scenario);
solver::Model scenario_model(const data::Scenario& scenario, const solver::Mesh& mesh,
                             const solver::ModelOptions& options = {});
PreparedRun prepare_run(const data::Scenario& scenario, const solver::ModelOptions& options = {});

// The solver's options of a run of `scenario` with `options`. Throws data::InputError when the
// options do not validate.
solver::SimulationOptions simulation_options(const data::Scenario& scenario,
                                             const RunOptions& options);

// The run itself on a prepared model. A run that stops (unstable, interrupted) is a result with
// its termination and message, not an exception.
solver::SimulationResult simulate_scenario(const data::Scenario& scenario,
                                           const solver::Model& model, const RunOptions& options);

struct ScenarioRun {
  PreparedRun prepared;
  solver::SimulationResult result;
  double wall_s = 0.0;  // the simulation alone
  double cpu_s = 0.0;   // CPU time of the process during the simulation (all threads)
};

// The whole chain: mesh, model, options, simulate.
ScenarioRun run_scenario(const data::Scenario& scenario, const RunOptions& options);

// CPU time of the process so far (s), all threads.
double process_cpu_s();

}  // namespace kolsky::run
