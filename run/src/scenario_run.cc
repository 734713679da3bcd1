#include "kolsky/run/scenario_run.h"

#include <chrono>
#include <cmath>
#include <ctime>

#include "kolsky/data/error.h"
#include "kolsky/solver/case_output.h"

namespace kolsky::run {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool RunOptions::validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    *error = m;
    return false;
  };
  if (num_threads < 1) return fail("RunOptions::num_threads must be at least 1");
  if (!(time_step_s >= 0.0) || !std::isfinite(time_step_s)) {
    return fail("RunOptions::time_step_s must be a finite number, 0 or positive");
  }
  if (!(time_step_safety > 0.0 && time_step_safety <= 1.0)) {
    return fail("RunOptions::time_step_safety must lie in (0, 1]");
  }
  if (!(mass_damping_1_s >= 0.0) || !std::isfinite(mass_damping_1_s)) {
    return fail("RunOptions::mass_damping_1_s must be a finite number, 0 or positive");
  }
  if (end_time_s && !(*end_time_s > 0.0 && std::isfinite(*end_time_s))) {
    return fail("RunOptions::end_time_s must be positive");
  }
  if (progress_interval_steps < 1) {
    return fail("RunOptions::progress_interval_steps must be at least 1");
  }
  return model.validate(error);
}

solver::Mesh mesh_scenario(const data::Scenario& scenario) {
  return solver::mesh_specimen(scenario.specimen, scenario.mesh);
}

solver::Model scenario_model(const data::Scenario& scenario, const solver::Mesh& mesh,
                             const solver::ModelOptions& options) {
  return solver::build_model(mesh, scenario.material, scenario.mesh, scenario.specimen.thickness_m,
                             options);
}

PreparedRun prepare_run(const data::Scenario& scenario, const solver::ModelOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  PreparedRun p{mesh_scenario(scenario), {}, 0.0};
  p.model = scenario_model(scenario, p.mesh, options);
  p.wall_s = seconds_since(start);
  return p;
}

solver::SimulationOptions simulation_options(const data::Scenario& scenario,
                                             const RunOptions& options) {
  std::string error;
  if (!options.validate(&error)) throw data::InputError(error);
  solver::SimulationOptions o = solver::scenario_simulation_options(scenario);
  o.num_threads = options.num_threads;
  o.time_step_s = options.time_step_s;
  o.time_step_safety = options.time_step_safety;
  o.mass_damping_1_s = options.mass_damping_1_s;
  if (options.end_time_s) o.end_time_s = *options.end_time_s;
  if (options.output_times_s) o.output_times_s = *options.output_times_s;
  if (options.fracture) {
    o.fracture = scenario.material;
    o.contact.faces = options.face_contact;
  }
  o.progress = options.progress;
  o.progress_interval_steps = options.progress_interval_steps;
  o.interrupt = options.interrupt;
  return o;
}

solver::SimulationResult simulate_scenario(const data::Scenario& scenario,
                                           const solver::Model& model, const RunOptions& options) {
  return solver::simulate(model, scenario.bars, scenario.loading,
                          simulation_options(scenario, options));
}

ScenarioRun run_scenario(const data::Scenario& scenario, const RunOptions& options) {
  std::string error;
  if (!options.validate(&error)) throw data::InputError(error);
  ScenarioRun run{prepare_run(scenario, options.model), {}, 0.0, 0.0};
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = process_cpu_s();
  run.result = simulate_scenario(scenario, run.prepared.model, options);
  run.wall_s = seconds_since(start);
  run.cpu_s = process_cpu_s() - cpu_start;
  return run;
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace kolsky::run
