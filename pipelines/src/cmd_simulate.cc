// `kolsky simulate S.toml --out CASE.h5 [--gauges-csv FILE] [--threads N]
//  [--element-size-mm X] [--end-time-us T] [--stress-paths-csv DIR]`: the CDEM simulation of the
//  scenario's SHPB test.
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "fracture_caveat.h"
#include "interface_choices.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"
#include "kolsky/data/physical_ranges.h"
#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/progress.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"
#include "kolsky/solver/stress_paths.h"
#include "output_checks.h"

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

void write_gauges_csv(const std::string& path, const solver::SimulationResult& r) {
  std::ostringstream out;
  // Gauge sense, as a real gauge reads: tension positive.
  out << "time_s,incident,transmitted\n" << std::setprecision(10);
  for (std::size_t k = 0; k < r.gauges.time_s.size(); ++k) {
    out << r.gauges.time_s[k] << ',' << -r.gauges.incident_gauge[k] << ','
        << -r.gauges.transmitted_gauge[k] << '\n';
  }
  data::write_file_atomically(path, out.str());
}

void run_simulate(const SimulateArgs& a) {
  data::Scenario s = data::load_scenario(a.scenario);
  if (a.threads < 1) throw data::InputError("", 0, "--threads", "must be at least 1");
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
  // Outputs are checked before the run: a missing or read-only folder, or an output naming the
  // scenario, is found now, not after the work.
  data::check_output_path(a.out, "--out");
  const std::vector<data::NamedInput> inputs = {{a.scenario, "the scenario"}};
  data::check_not_an_input(a.out, "--out", inputs);
  if (!a.gauges_csv.empty()) {
    data::check_output_path(a.gauges_csv, "--gauges-csv");
    data::check_not_an_input(a.gauges_csv, "--gauges-csv", inputs);
    if (std::filesystem::absolute(a.gauges_csv) == std::filesystem::absolute(a.out)) {
      throw data::InputError("", 0, "--gauges-csv", "names the case file given to --out");
    }
  }
  if (!a.stress_paths_csv.empty())
    data::check_output_folder(a.stress_paths_csv, "--stress-paths-csv");
  if (a.element_size_mm < 0.0)
    throw data::InputError("", 0, "--element-size-mm", "must be positive");
  if (a.end_time_us < 0.0) throw data::InputError("", 0, "--end-time-us", "must be positive");
  if (a.time_step_ns < 0.0) throw data::InputError("", 0, "--time-step-ns", "must be positive");
  if (a.damping_per_us < 0.0)
    throw data::InputError("", 0, "--damping-per-us", "must not be negative");
  // Overrides go through the scenario, so that /setup stores what is run.
  std::vector<data::ScenarioOverride> overrides;
  if (a.element_size_mm > 0.0) overrides.push_back({"mesh.max_element_size_mm", a.element_size_mm});
  if (a.end_time_us > 0.0) overrides.push_back({"output.end_time_us", a.end_time_us});
  a.interfaces.append_overrides(&overrides);
  if (!overrides.empty()) s = data::override_scenario(s, overrides);

  for (const auto& w : data::physical_warnings(s)) std::cerr << "simulate: warning: " << w << "\n";
  report_scenario_change(a.out, s, "/setup and /simulation");
  const solver::Mesh mesh = solver::mesh_specimen(s.specimen, s.mesh);
  const solver::Model model = solver::build_model(mesh, s.material, s.mesh, s.specimen.thickness_m);
  std::cerr << "simulate: " << model.num_blocks << " blocks, " << model.num_springs()
            << " semi-springs, " << a.threads << " thread(s)\n";
  solver::SimulationOptions opt = solver::scenario_simulation_options(s);
  opt.num_threads = a.threads;
  opt.time_step_s = a.time_step_ns * 1e-9;
  opt.mass_damping_1_s = a.damping_per_us * 1e6;
  if (a.fracture) {
    // Breaking by the scenario's strengths (softening with its fracture energies), with general
    // contact of faces never joined and of broken edges besides the broken pairs
    // (docs/fracture.md "Contact in the loop").
    opt.fracture = s.material;
    opt.contact.faces = !a.no_face_contact;
    if (const auto note = springs_fracture_caveat(s)) std::cerr << "simulate: " << *note << '\n';
  } else if (a.no_face_contact) {
    throw data::InputError("", 0, "--no-face-contact", "applies only with --fracture");
  }
  // Ctrl-C: the run stops at the next step and what it computed so far is written (below);
  // a second Ctrl-C ends the process at once.
  const InterruptGuard interrupt;
  opt.interrupt = interrupt.flag();
  const auto start = std::chrono::steady_clock::now();
  ProgressOptions po;
  po.stage = "simulate";
  po.unit = "us";
  po.unit_scale = 1e6;  // simulated time, s -> us
  ProgressReporter progress(po);
  opt.progress_interval_steps = 200;  // the reporter limits what is printed
  opt.progress = [&](double t, double end) { progress.update(t, end); };
  const solver::SimulationResult r = solver::simulate(model, s.bars, s.loading, opt);
  const bool interrupted = r.termination == solver::Termination::interrupted;
  if (!r.ok() && !interrupted)
    throw std::runtime_error("simulation of " + a.scenario + " failed: " + r.message);
  progress.finish(interrupted ? "interrupted: " + r.message : "finished");
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // /setup, /simulation and its stress paths land together (one transaction).
  const auto paths = solver::scenario_stress_paths(s.stress_paths, s.specimen, model, r.frames);
  data::CommitResult written;
  {
    data::CaseTransaction transaction(a.out, case_write_options(!r.ok()));
    data::write_setup(transaction, s);
    solver::write_simulation_case(transaction, mesh, model, r);
    solver::write_stress_paths_case(transaction, paths);
    written = transaction.commit();
  }
  report_commit(written);
  const std::string out = written.written_to.string();
  solver::write_simulation_xdmf(written.written_to, model, r);
  if (!a.gauges_csv.empty()) write_gauges_csv(a.gauges_csv, r);
  if (!a.stress_paths_csv.empty()) {
    for (const auto& f : solver::write_stress_paths_csv(a.stress_paths_csv, paths))
      std::cout << "stress path -> " << f.string() << "\n";
  }
  std::cout << "simulate: " << r.steps << " steps of " << r.time_step_s * 1e9
            << " ns (stable limit " << r.stable.limit_s * 1e9 << " ns) to " << r.end_time_s * 1e6
            << " us, " << r.frames.size() << " frames, " << wall << " s wall ("
            << (wall > 0 ? model.num_blocks * double(r.steps) / wall / 1e6 : 0.0)
            << " M block-steps/s) -> " << out << ", "
            << solver::simulation_xdmf_path(written.written_to).string() << "\n";
  if (!a.gauges_csv.empty()) std::cout << "gauges -> " << a.gauges_csv << "\n";
  if (interrupted) {
    // /simulation says so: termination attribute (not "finished"), message, end_time_s = the
    // time reached; the frames are those up to it.
    exit_interrupted("simulation stopped at t = " + std::to_string(r.end_time_s * 1e6) + " us; " +
                     out + " holds the " + std::to_string(r.frames.size()) + " frames up to it");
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
  cmd->add_option("--threads", args->threads,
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
