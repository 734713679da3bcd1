#include "kolsky/pipelines/simulate_stage.h"

#include <chrono>
#include <iomanip>
#include <sstream>

#include "fracture_caveat.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/data/physical_ranges.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/stress_paths.h"
#include "output_checks.h"

namespace kolsky::pipelines {

bool SimulateOptions::validate(std::string* error) const {
  if (case_path.empty()) {
    *error = "SimulateOptions::case_path (--out) is required";
    return false;
  }
  return run.validate(error);
}

void write_gauges_csv(const std::filesystem::path& path, const solver::SimulationResult& r) {
  std::ostringstream out;
  // Gauge sense, as a real gauge reads: tension positive.
  out << "time_s,incident,transmitted\n" << std::setprecision(10);
  for (std::size_t k = 0; k < r.gauges.time_s.size(); ++k) {
    out << r.gauges.time_s[k] << ',' << -r.gauges.incident_gauge[k] << ','
        << -r.gauges.transmitted_gauge[k] << '\n';
  }
  data::write_file_atomically(path, out.str());
}

SimulateSummary simulate_stage(const SimulateOptions& o) {
  std::string error;
  if (!o.validate(&error)) throw data::InputError(error);
  const StageCallbacks& cb = o.callbacks;
  // Outputs are checked before the run: a missing or read-only folder, or an output naming the
  // scenario, is found now, not after the work.
  data::check_output_path(o.case_path, "--out");
  const std::vector<data::NamedInput> inputs = {{o.scenario_file, "the scenario"}};
  data::check_not_an_input(o.case_path, "--out", inputs);
  if (!o.gauges_csv.empty()) {
    data::check_output_path(o.gauges_csv, "--gauges-csv");
    data::check_not_an_input(o.gauges_csv, "--gauges-csv", inputs);
    if (std::filesystem::absolute(o.gauges_csv) == std::filesystem::absolute(o.case_path)) {
      throw data::InputError("", 0, "--gauges-csv", "names the case file given to --out");
    }
  }
  if (!o.stress_paths_dir.empty())
    data::check_output_folder(o.stress_paths_dir, "--stress-paths-csv");
  const data::Scenario s =
      o.overrides.empty() ? o.scenario : data::override_scenario(o.scenario, o.overrides);

  for (const auto& w : data::physical_warnings(s)) cb.say("simulate: warning: " + w);
  if (const auto note = scenario_change_note(o.case_path, s, "/setup and /simulation")) {
    cb.say(*note);
  }
  const run::PreparedRun prepared = run::prepare_run(s, o.run.model);
  const solver::Model& model = prepared.model;
  cb.say("simulate: " + std::to_string(model.num_blocks) + " blocks, " +
         std::to_string(model.num_springs()) + " semi-springs, " +
         std::to_string(o.run.num_threads) + " thread(s)");
  if (o.run.fracture) {
    if (const auto note = springs_fracture_caveat(s)) cb.say("simulate: " + *note);
  }
  run::RunOptions ro = o.run;
  ro.interrupt = cb.interrupt;
  if (cb.progress) ro.progress = [&](double t, double end) { cb.progress("simulate", t, end); };
  const auto start = std::chrono::steady_clock::now();
  const solver::SimulationResult r = run::simulate_scenario(s, model, ro);
  SimulateSummary summary;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.blocks = model.num_blocks;
  summary.semi_springs = model.num_springs();
  summary.steps = r.steps;
  summary.frames = static_cast<int>(r.frames.size());
  summary.time_step_s = r.time_step_s;
  summary.stable_limit_s = r.stable.limit_s;
  summary.end_time_s = r.end_time_s;
  summary.message = r.message;
  const bool interrupted = r.termination == solver::Termination::interrupted;
  if (!r.ok() && !interrupted) {
    summary.termination = StageTermination::failed;
    summary.message = "simulation of " + o.scenario_file.string() + " failed: " + r.message;
    return summary;
  }
  summary.termination = interrupted ? StageTermination::interrupted : StageTermination::finished;
  // /setup, /simulation and its stress paths land together (one transaction).
  const auto paths = solver::scenario_stress_paths(s.stress_paths, s.specimen, model, r.frames);
  {
    data::CaseTransaction transaction(o.case_path, case_write_options(!r.ok()));
    data::write_setup(transaction, s);
    solver::write_simulation_case(transaction, prepared.mesh, model, r);
    solver::write_stress_paths_case(transaction, paths);
    summary.written = transaction.commit();
  }
  if (const auto note = commit_note(summary.written)) cb.say(*note);
  solver::write_simulation_xdmf(summary.written.written_to, model, r);
  summary.xdmf = solver::simulation_xdmf_path(summary.written.written_to);
  if (!o.gauges_csv.empty()) write_gauges_csv(o.gauges_csv, r);
  if (!o.stress_paths_dir.empty()) {
    summary.stress_path_files = solver::write_stress_paths_csv(o.stress_paths_dir, paths);
  }
  return summary;
}

}  // namespace kolsky::pipelines
