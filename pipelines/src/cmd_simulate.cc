// `kolsky simulate S.toml --out CASE.h5 [--gauges-csv FILE] [--threads N]
//  [--element-size-mm X] [--end-time-us T] [--stress-paths-csv DIR]`: the CDEM simulation of the
//  scenario's SHPB test.
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "interface_choices.h"
#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/progress.h"
#include "kolsky/pipelines/simulate_stage.h"
#include "output_checks.h"
#include "stage_printer.h"
#include "threads_option.h"

namespace kolsky::pipelines {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string out;
  std::string gauges_csv;
  std::string stress_paths_csv;
  int threads = 2;  // both cores of the 2-core reference machine; the result does not depend on it
  double element_size_mm = 0.0;
  double end_time_us = 0.0;
  double time_step_ns = 0.0;
  double damping_per_us = 0.0;
  bool element_size_given = false, end_time_given = false, time_step_ns_given = false;
  bool fracture = false;
  InterfaceChoices interfaces;  // [mesh] choices replaced from the command line
  bool no_face_contact = false;
};

void run_simulate(const SimulateArgs& a) {
  SimulateOptions o;
  o.scenario = data::load_scenario(a.scenario);
  o.scenario_file = a.scenario;
  check_threads(a.threads);
  check_finite_flag(a.element_size_mm, "--element-size-mm");
  check_finite_flag(a.end_time_us, "--end-time-us");
  check_finite_flag(a.time_step_ns, "--time-step-ns");
  check_finite_flag(a.damping_per_us, "--damping-per-us");
  if (a.time_step_ns_given && a.time_step_ns <= 0.0) {
    throw data::InputError("", 0, "--time-step-ns",
                           "must be positive (leave it out for 0.9 of the "
                           "stable limit)");
  }
  if (a.element_size_given && a.element_size_mm <= 0.0) {
    throw data::InputError("", 0, "--element-size-mm", "must be positive");
  }
  if (a.end_time_given && a.end_time_us <= 0.0) {
    throw data::InputError("", 0, "--end-time-us", "must be positive");
  }
  if (a.element_size_mm < 0.0)
    throw data::InputError("", 0, "--element-size-mm", "must be positive");
  if (a.end_time_us < 0.0) throw data::InputError("", 0, "--end-time-us", "must be positive");
  if (a.time_step_ns < 0.0) throw data::InputError("", 0, "--time-step-ns", "must be positive");
  if (a.damping_per_us < 0.0)
    throw data::InputError("", 0, "--damping-per-us", "must not be negative");
  if (a.no_face_contact && !a.fracture) {
    throw data::InputError("", 0, "--no-face-contact", "applies only with --fracture");
  }
  o.case_path = a.out;
  o.gauges_csv = a.gauges_csv;
  o.stress_paths_dir = a.stress_paths_csv;
  // Overrides go through the scenario, so that /setup stores what is run.
  if (a.element_size_mm > 0.0)
    o.overrides.push_back({"mesh.max_element_size_mm", a.element_size_mm});
  if (a.end_time_us > 0.0) o.overrides.push_back({"output.end_time_us", a.end_time_us});
  a.interfaces.append_overrides(&o.overrides);
  o.run.num_threads = a.threads;
  o.run.time_step_s = a.time_step_ns * 1e-9;
  o.run.mass_damping_1_s = a.damping_per_us * 1e6;
  o.run.progress_interval_steps = 200;  // the reporter limits what is printed
  // Breaking by the scenario's strengths (softening with its fracture energies), with general
  // contact of faces never joined and of broken edges besides the broken pairs
  // (docs/fracture.md "Contact in the loop").
  o.run.fracture = a.fracture;
  o.run.face_contact = !a.no_face_contact;
  // Ctrl-C: the run stops at the next step and what it computed so far is written; a second
  // Ctrl-C ends the process at once.
  const InterruptGuard interrupt;
  StageProgressPrinter progress("simulate", "us", 1e6);  // simulated time, s -> us
  o.callbacks = progress.callbacks(interrupt.flag());
  const SimulateSummary r = simulate_stage(o);
  if (r.termination == StageTermination::failed) throw std::runtime_error(r.message);
  const bool interrupted = r.termination == StageTermination::interrupted;
  progress.finish(interrupted ? "interrupted: " + r.message : "finished");
  const std::string out = r.written.written_to.string();
  for (const auto& f : r.stress_path_files) std::cout << "stress path -> " << f.string() << "\n";
  std::cout << "simulate: " << r.steps << " steps of " << r.time_step_s * 1e9
            << " ns (stable limit " << r.stable_limit_s * 1e9 << " ns) to " << r.end_time_s * 1e6
            << " us, " << r.frames << " frames, " << r.wall_s << " s wall ("
            << (r.wall_s > 0 ? r.blocks * double(r.steps) / r.wall_s / 1e6 : 0.0)
            << " M block-steps/s) -> " << out << ", " << r.xdmf.string() << "\n";
  if (!a.gauges_csv.empty()) std::cout << "gauges -> " << a.gauges_csv << "\n";
  if (interrupted) {
    // /simulation says so: termination attribute (not "finished"), message, end_time_s = the
    // time reached; the frames are those up to it.
    exit_interrupted("simulation stopped at t = " + std::to_string(r.end_time_s * 1e6) + " us; " +
                     out + " holds the " + std::to_string(r.frames) + " frames up to it");
  }
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto* cmd =
      app.add_subcommand("simulate", "Simulate a scenario's SHPB test with the CDEM solver");
  cmd->add_option("SCENARIO", args->scenario, "Scenario file (TOML)")->required();
  cmd->add_option("--out", args->out, "Case file (HDF5): writes /setup and /simulation")
      ->required();
  cmd->add_option("--gauges-csv", args->gauges_csv,
                  "Also write the simulated gauges (time_s, incident, transmitted strain; "
                  "tension positive) to this CSV file");
  cmd->add_option("--stress-paths-csv", args->stress_paths_csv,
                  "Also write the scenario's [[stress_path]]s, one CSV per path, into this "
                  "folder (time_s, point, x_mm, y_mm, max_principal_MPa, max_shear_MPa)");
  add_threads_option(cmd, &args->threads,
                     "OpenMP threads (default 2; the result does not depend on it)");
  cmd->add_option("--element-size-mm", args->element_size_mm,
                  "Maximum element size (mm), replacing mesh.max_element_size_mm")
      ->each([args](const std::string&) { args->element_size_given = true; });
  cmd->add_option("--end-time-us", args->end_time_us, "End time (us), replacing output.end_time_us")
      ->each([args](const std::string&) { args->end_time_given = true; });
  cmd->add_option("--time-step-ns", args->time_step_ns,
                  "Time step (ns); refused above the stable limit (default: 0.9 of it)")
      ->each([args](const std::string&) { args->time_step_ns_given = true; });
  cmd->add_option("--damping-per-us", args->damping_per_us,
                  "Mass-proportional damping alpha (1/us), default 0");
  cmd->add_flag("--fracture", args->fracture,
                "Break interfaces by the material's tensile and shear strength, softening with its "
                "fracture energies, with broken-pair and face contact (docs/fracture.md)");
  cmd->add_flag("--no-face-contact", args->no_face_contact,
                "With --fracture: contact of broken pairs only, no node-to-face contact");
  args->interfaces.add_options(cmd, "the scenario's");
  cmd->callback([args] { run_simulate(*args); });
}

}  // namespace kolsky::pipelines
