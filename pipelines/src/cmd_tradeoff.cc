// `kolsky tradeoff [--out DIR] [--quick] [--threads N] [--scenario S.toml]`: accuracy against
// speed on generated cases (tradeoff.h, docs/tradeoff.md).
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/embedded_scenarios.h"
#include "kolsky/pipelines/progress.h"
#include "kolsky/pipelines/tradeoff.h"
#include "threads_option.h"

namespace kolsky::pipelines {
namespace {
namespace fs = std::filesystem;

struct TradeoffArgs {
  std::string out = "kolsky-tradeoff";
  std::string scenario;
  bool quick = false;
  int threads = 1;
};

void run(const TradeoffArgs& a) {
  check_threads(a.threads);
  const fs::path out = a.out;
  data::check_output_folder(out, "--out");
  fs::path scenario_path = a.scenario;
  if (scenario_path.empty()) {
    // The demo's embedded Specimen III at 100 MPa, written out so the input is visible.
    fs::create_directories(out / "scenario");
    for (const auto& file : embedded_scenarios()) {
      data::write_file_atomically(out / "scenario" / file.name, file.text);
    }
    // specimen-III.toml: springs, as the demo (specimen-III-100MPa.toml selects shared nodes).
    scenario_path = out / "scenario" / "specimen-III.toml";
  }
  const data::Scenario s = data::load_scenario(scenario_path);
  TradeoffOptions o = a.quick ? TradeoffOptions::quick() : TradeoffOptions{};
  o.num_threads = a.threads;
  // One reporter per solver run (simulated time); the DIC cases are short and print a line each.
  std::unique_ptr<ProgressReporter> reporter;
  std::string current;
  o.progress = [&](const std::string& line) {
    reporter.reset();  // ends an open terminal line first
    current.clear();
    std::cerr << "tradeoff: " << line << std::endl;
  };
  o.run_progress = [&](const std::string& run, double done, double total) {
    if (run != current) {
      current = run;
      ProgressOptions po;
      po.stage = "tradeoff: " + run;
      po.unit = "us";
      po.unit_scale = 1e6;
      reporter = std::make_unique<ProgressReporter>(po);
    }
    reporter->update(done, total);
  };
  // Ctrl-C: the solver run in hand stops, no page or CSV is written (an incomplete study has
  // no reference to compare against), exit status 130.
  const InterruptGuard interrupt;
  o.interrupt = interrupt.flag();
  std::cout << "tradeoff: " << s.name << " (" << scenario_path.string() << ")"
            << (a.quick ? ", quick plan" : "") << ", " << a.threads << " thread(s)" << std::endl;
  const TradeoffResult r = run_tradeoff(s, o);
  reporter.reset();
  if (r.termination == TradeoffTermination::interrupted) {
    exit_interrupted("tradeoff: " + r.message + "; nothing was written to " + out.string());
  }
  const TradeoffFiles files = write_tradeoff(r, out);
  std::cout << "tradeoff: " << tradeoff_termination_name(r.termination) << ": " << r.message << "\n"
            << "tradeoff: " << files.solver_csv.string() << ", " << files.dic_csv.string() << ", "
            << files.gauges_csv.string() << "\n"
            << files.html.string() << std::endl;
  if (r.termination == TradeoffTermination::failed) {
    throw std::runtime_error("tradeoff: " + r.message);
  }
}

}  // namespace

void add_tradeoff_command(CLI::App& app) {
  auto a = std::make_shared<TradeoffArgs>();
  auto* cmd = app.add_subcommand(
      "tradeoff",
      "Accuracy against speed on generated cases: the solver's element size (gauge-pulse error "
      "and crack-initiation time against a fine reference) and the DIC's subset radius and "
      "interpolation (error against points per second); HTML page and CSV");
  cmd->add_option("--out", a->out, "Output folder (tradeoff.html, *.csv, figures/)")
      ->capture_default_str();
  cmd->add_option("--scenario", a->scenario,
                  "Scenario file (TOML) for the solver study; default: the embedded Specimen III "
                  "at 100 MPa")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--quick", a->quick,
                "Coarse sizes, short runs, small images (well under a minute)");
  add_threads_option(cmd, &a->threads, "OpenMP threads for each run")->capture_default_str();
  cmd->callback([a] { run(*a); });
}

}  // namespace kolsky::pipelines
