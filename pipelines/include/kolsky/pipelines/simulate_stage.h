#pragma once
// The simulate stage (`kolsky simulate`): a scenario, with overrides, run by the CDEM solver to
// /setup, /simulation and /simulation/stress_paths of a case file (one transaction), with the
// XDMF sidecar, and optionally the gauges as CSV and the stress paths as CSV files.
#include <filesystem>
#include <string>
#include <vector>

#include "kolsky/data/case_transaction.h"
#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/stage.h"
#include "kolsky/run/scenario_run.h"

namespace kolsky::pipelines {

struct SimulateOptions {
  data::Scenario scenario;                        // as read (data::load_scenario)
  std::filesystem::path scenario_file;            // where it was read; never written over
  std::vector<data::ScenarioOverride> overrides;  // applied first; /setup stores the result
  std::filesystem::path case_path;                // required (flag --out)
  std::filesystem::path gauges_csv;               // empty: none (flag --gauges-csv)
  std::filesystem::path stress_paths_dir;         // empty: none (flag --stress-paths-csv)
  // Threads, time step, damping, fracture and face contact. Its progress and interrupt are set
  // by the stage from `callbacks` (phase "simulate", simulated seconds).
  run::RunOptions run;
  StageCallbacks callbacks;

  bool validate(std::string* error) const;
};

struct SimulateSummary {
  StageTermination termination = StageTermination::failed;
  std::string message;  // the solver's message, or why nothing was written
  int blocks = 0, semi_springs = 0, steps = 0, frames = 0;
  double time_step_s = 0.0, stable_limit_s = 0.0, end_time_s = 0.0;
  double wall_s = 0.0;         // the simulation, meshing apart
  data::CommitResult written;  // case file (or the file beside it) and the commit's note
  std::filesystem::path xdmf;
  std::vector<std::filesystem::path> stress_path_files;
};

// Throws data::InputError for bad options or outputs (before any work), data::CaseFileError and
// data::OutputError when an output cannot be written. A failed run writes nothing and comes back
// as StageTermination::failed.
SimulateSummary simulate_stage(const SimulateOptions& options);

// The simulated gauges (gauge sense, tension positive) as `time_s,incident,transmitted`.
void write_gauges_csv(const std::filesystem::path& path, const solver::SimulationResult& result);

}  // namespace kolsky::pipelines
