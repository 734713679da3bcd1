// `kolsky calibrate CASE.h5 --fit NAME[,NAME...] [--from S.toml] [--start NAME=VALUE,...]
// [--budget N] [--threads N] --out CASE.h5`: fits CDEM constants to the measured pulses and DIC
// fields of a case file (docs/calibration.md) and writes /calibration: the flags of the
// calibrate stage (calibrate_stage.h) and one call.
#include <iostream>
#include <memory>
#include <stdexcept>

#include "calibrate_args.h"
#include "commands.h"
#include "kolsky/calibrate/calibrator.h"
#include "kolsky/pipelines/calibrate_stage.h"
#include "kolsky/pipelines/progress.h"
#include "stage_printer.h"
#include "threads_option.h"

namespace kolsky::pipelines {
namespace {

void run_calibrate(CalibrateOptions o) {
  // Ctrl-C (the shared InterruptGuard, progress.h): the calibrator checks the flag between runs
  // and keeps the best result so far; runs already started finish first; /calibration is written
  // marked interrupted and the exit status is 0. A second Ctrl-C ends the process.
  const InterruptGuard interrupt;
  // Whole lines: the iteration table shares the terminal.
  StageProgressPrinter progress("calibrate", "simulations of the budget", 1.0,
                                ProgressStyle::plain);
  o.callbacks = progress.callbacks(interrupt.flag());
  o.callbacks.log = [](const std::string& line) { std::cout << line << std::endl; };
  progress.reporter();  // its clock starts with the stage, not at the first iteration
  const CalibrateSummary r = calibrate_stage(o);
  if (r.termination == StageTermination::failed) throw std::runtime_error(r.message);
}

std::string parameter_help() {
  std::string text =
      "Parameters (--fit, --start; units as suffix, e.g. tensile_strength_MPa=12):\n";
  for (const auto& p : kolsky::calibrate::parameter_catalogue()) {
    text += "  " + p.name + " [" + p.unit + "]: " + p.description + "\n";
  }
  return text;
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* c = app.add_subcommand("calibrate",
                               "Fit CDEM constants to a case file's pulses and DIC fields (Ceres)");
  c->footer(parameter_help());
  c->add_option("CASE", a->case_files,
                "Case file (HDF5) with /setup, /experiment/pulses, /dic; several: one material "
                "from several shots (docs/calibration.md, \"Several shots\")")
      ->required();
  c->add_option("--per-shot", a->per_shot,
                "With several case files: parameters fitted per shot, comma separated (e.g. "
                "time_offset,offset_x: results named time_offset@SHOT, SHOT the file's stem)");
  c->add_option("--design-target", a->design_target,
                "With several case files: the constant (or envelope quantity) whose sd the "
                "experiment design reduces");
  c->add_option("--design-loads-MPa", a->design_loads_MPa,
                "With --design-target: candidate incident peaks (MPa, comma separated), each a "
                "shot like the first case file's at that load");
  c->add_option("--fit", a->fit, "Free parameters, comma separated (see below)");
  c->add_option("--from", a->from, "TOML file with a [calibration] table (docs/calibration.md)");
  c->add_option("--start", a->start, "Start values NAME=VALUE,... (SI, or unit suffix)");
  c->add_option("--bounds", a->bounds, "Bounds NAME=LOWER:UPPER,...");
  c->add_option("--typical", a->typical,
                "Internal unit of linear-scale parameters NAME=VALUE,... (SI, or unit suffix); "
                "steps and scans are in that unit (e.g. a=0.01,b=0.01 for Eq. 5)");
  c->add_option("--fd-step", a->fd_step,
                "Finite-difference steps NAME=STEP,... in internal units (relative for log "
                "scale, times typical for linear; default 0.02)");
  c->add_option("--budget", a->budget, "Budget in simulations (default 100)");
  add_threads_option(c, &a->threads, "Concurrent forward runs (default 2)");
  c->add_option("--max-iterations", a->max_iterations, "Ceres iterations (default 30)");
  c->add_flag("--staged", a->staged, "Elastic and placement constants first, then all");
  c->add_option("--threshold-scan", a->threshold_scan,
                "Steps of 10 % either side at which tensile_strength and tau0 are tried before "
                "the fit (default 3; 0: no scan)");
  c->add_option("--pre-fracture-end-us", a->pre_fracture_end_us,
                "End of the pre-fracture window for --staged (us)");
  c->add_option("--window-start-us", a->window_start_us, "Start of the compared gauge window (us)");
  c->add_option("--window-end-us", a->window_end_us, "End of the compared gauge window (us)");
  c->add_option(
      "--channels", a->channels,
      "Gauge channels: incident,reflected,transmitted,stress (default reflected,transmitted)");
  c->add_flag("--no-dic", a->no_dic, "Compare gauges only");
  c->add_flag("--fracture", a->fracture,
              "Simulate with spring breaking (needed for strength parameters; --staged then "
              "ends stage 1 at the start run's first broken spring)");
  c->add_option("--dic-loss", a->dic_loss, "Robust loss for DIC points: huber, cauchy, none");
  c->add_option("--out", a->out, "Case file to write /calibration into (default: CASE)");
  c->callback([a] {
    if (a->case_files.size() > 1) {
      run_calibrate_shots(*a);
      return;
    }
    if (!a->per_shot.empty() || !a->design_target.empty() || !a->design_loads_MPa.empty()) {
      throw data::InputError("--per-shot and --design-*: apply to several case files");
    }
    a->case_file = a->case_files.front();
    run_calibrate(*a);
  });
}

}  // namespace kolsky::pipelines
