// `kolsky calibrate CASE.h5 --fit NAME[,NAME...] [--from S.toml] [--start NAME=VALUE,...]
// [--budget N] [--threads N] --out CASE.h5`: fits CDEM constants to the measured pulses and DIC
// fields of a case file (docs/calibration.md) and writes /calibration.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "calibrate_args.h"
#include "commands.h"
#include "kolsky/calibrate/calibration_io.h"
#include "kolsky/calibrate/calibrator.h"
#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/progress.h"

namespace kolsky::pipelines {
namespace {

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, sep)) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace

std::string format_value(double v, const std::string& unit) {
  std::ostringstream s;
  s << std::setprecision(5) << v << (unit == "1" ? "" : " " + unit);
  return s.str();
}

kolsky::calibrate::CalibrationConfig calibration_config(const CalibrateArgs& a) {
  namespace cal = kolsky::calibrate;
  cal::CalibrationConfig cfg;
  if (!a.from.empty()) cfg = cal::read_calibration_config(a.from);
  if (!a.fit.empty()) cfg.fit = split(a.fit, ',');
  for (const auto& [k, v] : cal::parse_assignments(a.start, "--start")) cfg.start[k] = v;
  for (const auto& item : split(a.bounds, ',')) {
    const auto eq = item.find('=');
    const auto colon = item.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || colon == std::string::npos) {
      throw data::InputError("--bounds: expected NAME=LOWER:UPPER, got '" + item + "'");
    }
    const std::string name = item.substr(0, eq);
    const auto lo =
        cal::parse_assignments(name + "=" + item.substr(eq + 1, colon - eq - 1), "--bounds");
    const auto hi = cal::parse_assignments(name + "=" + item.substr(colon + 1), "--bounds");
    cfg.bounds[lo.begin()->first] = {lo.begin()->second, hi.begin()->second};
  }
  for (const auto& [k, v] : cal::parse_assignments(a.typical, "--typical")) cfg.typical[k] = v;
  for (const auto& [k, v] : cal::parse_internal_steps(a.fd_step, "--fd-step")) cfg.fd_step[k] = v;
  if (a.budget > 0) cfg.budget = a.budget;
  if (a.threads > 0) cfg.threads = a.threads;
  if (a.max_iterations > 0) cfg.max_iterations = a.max_iterations;
  if (a.threshold_scan < -1) {
    throw data::InputError("--threshold-scan: " + std::to_string(a.threshold_scan) +
                           " must not be negative");
  }
  if (a.threshold_scan >= 0) cfg.threshold_scan_points = a.threshold_scan;
  if (a.staged) cfg.staged = true;
  if (a.pre_fracture_end_us > 0.0) cfg.pre_fracture_end_s = a.pre_fracture_end_us * 1e-6;
  if (a.window_end_us > a.window_start_us) {
    cfg.window_start_s = a.window_start_us * 1e-6;
    cfg.window_end_s = a.window_end_us * 1e-6;
  }
  if (!a.channels.empty()) {
    std::vector<cal::GaugeChannel> ch;
    for (const auto& c : split(a.channels, ',')) ch.push_back(cal::parse_channel(c, "--channels"));
    cfg.channels = ch;
  }
  if (a.no_dic) cfg.use_dic = false;
  if (!a.dic_loss.empty()) cfg.dic_loss = cal::parse_loss(a.dic_loss, "--dic-loss");
  if (cfg.fit.empty()) throw data::InputError("--fit: name at least one parameter to fit");
  return cfg;
}

std::vector<kolsky::calibrate::Parameter> calibration_parameters(
    const data::Scenario& scenario, const kolsky::calibrate::CalibrationConfig& cfg) {
  namespace cal = kolsky::calibrate;
  std::vector<cal::Parameter> params = cal::default_parameters(scenario);
  for (const auto& [name, value] : cfg.start) {
    if (cal::Parameter* p = cal::find_parameter(params, name)) {
      p->value = value;
    } else {
      cal::apply_parameters(scenario, {{name, value}});  // refuses a model mismatch
      params.push_back(cal::catalogue_parameter(name, value));
    }
  }
  for (const auto& name : cfg.fit) {
    cal::Parameter* p = cal::find_parameter(params, name);
    if (!p) {
      if (!cal::is_known_parameter(name)) {
        throw data::InputError("--fit: unknown parameter '" + name + "'");
      }
      throw data::InputError("--fit: " + name +
                             " is not defined by this scenario's material or strength model; "
                             "give a start value with --start " +
                             name + "=VALUE");
    }
    p->free = true;
  }
  for (const auto& [name, b] : cfg.bounds) {
    cal::Parameter* p = cal::find_parameter(params, name);
    if (!p) throw data::InputError("--bounds: parameter '" + name + "' is not in the fit");
    p->lower = b.first;
    p->upper = b.second;
  }
  for (const auto& [name, v] : cfg.typical) {
    cal::Parameter* p = cal::find_parameter(params, name);
    if (!p) throw data::InputError("--typical: parameter '" + name + "' is not in the fit");
    if (p->scale != cal::Scale::linear) {
      throw data::InputError("--typical: " + name +
                             " is fitted on a log scale (its internal unit is a factor e); "
                             "typical applies to linear-scale parameters");
    }
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw data::InputError("--typical: " + name + "=" + std::to_string(v) + " must be positive");
    }
    p->typical = v;
  }
  for (const auto& [name, v] : cfg.fd_step) {
    cal::Parameter* p = cal::find_parameter(params, name);
    if (!p) throw data::InputError("--fd-step: parameter '" + name + "' is not in the fit");
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw data::InputError("--fd-step: " + name + "=" + std::to_string(v) + " must be positive");
    }
    p->fd_step = v;
  }
  return params;
}

kolsky::calibrate::Options calibration_options(const kolsky::calibrate::CalibrationConfig& cfg) {
  kolsky::calibrate::Options opt;
  opt.max_simulations = cfg.budget.value_or(100);
  opt.num_threads = cfg.threads.value_or(2);
  opt.max_iterations = cfg.max_iterations.value_or(30);
  opt.staged = cfg.staged.value_or(false);
  if (cfg.threshold_scan_points) opt.threshold_scan_points = *cfg.threshold_scan_points;
  opt.pre_fracture_end_s = cfg.pre_fracture_end_s.value_or(0.0);
  if (cfg.dic_loss) opt.dic_loss = *cfg.dic_loss;
  return opt;
}

kolsky::calibrate::CaseDataOptions case_data_options(
    const kolsky::calibrate::CalibrationConfig& cfg) {
  kolsky::calibrate::CaseDataOptions dopt;
  if (cfg.channels) dopt.channels = *cfg.channels;
  if (cfg.window_start_s) dopt.window_start_s = *cfg.window_start_s;
  if (cfg.window_end_s) dopt.window_end_s = *cfg.window_end_s;
  if (cfg.use_dic) dopt.use_dic = *cfg.use_dic;
  return dopt;
}

namespace {

void run(const CalibrateArgs& a) {
  namespace cal = kolsky::calibrate;
  const std::filesystem::path in = a.case_file;
  const std::filesystem::path out = a.out.empty() ? in : std::filesystem::path(a.out);
  if (!std::filesystem::exists(in)) throw data::InputError(a.case_file + ": no such case file");
  data::check_output_path(out, a.out.empty() ? "CASE" : "--out");
  if (!a.from.empty()) data::check_not_an_input(out, "--out", {{a.from, "the --from file"}});

  const cal::CalibrationConfig cfg = calibration_config(a);
  data::Scenario scenario;
  cal::Measurements measured;
  {
    const data::CaseReader reader(in);
    scenario = data::read_setup(reader);
    measured = cal::read_measurements(reader, scenario.camera, case_data_options(cfg));
  }

  const std::vector<cal::Parameter> params = calibration_parameters(scenario, cfg);
  cal::Options opt = calibration_options(cfg);
  // Ctrl-C (the shared InterruptGuard, progress.h) while the fit runs: the calibrator checks the
  // flag between runs and keeps the best result so far; runs already started finish first. A
  // second Ctrl-C ends the process. The guard lives around calibrate() only.
  std::optional<InterruptGuard> interrupt;

  std::cout << "kolsky calibrate: meshing " << scenario.name << "\n";
  cal::CdemOptions copt;
  copt.fracture = a.fracture;
  const cal::CdemForwardModel probe(scenario, copt);
  // One time step for every run (finite differences then see no change of discretisation):
  // 0.8 of the start's stable limit; runs much stiffer than the start fail and are rejected.
  copt.time_step_s = 0.8 * probe.stable_time_step_s(cal::simulation_values_of(params));
  const cal::CdemForwardModel model(scenario, probe.mesh(), copt);
  std::cout << "  " << probe.mesh().triangles.size() << " blocks, time step "
            << copt.time_step_s * 1e9 << " ns, " << measured.gauges.size() << " gauge series"
            << (measured.dic.empty() ? ", no DIC" : ", DIC") << "; budget " << opt.max_simulations
            << " simulations on " << opt.num_threads << " threads (Ctrl-C keeps the best so far)\n";
  std::cout << "  stage  iter         cost   sims   wall_s\n";
  interrupt.emplace();
  opt.interrupt = interrupt->flag();
  ProgressOptions po;
  po.stage = "calibrate";
  po.unit = "simulations of the budget";
  po.style = ProgressStyle::plain;  // whole lines: the iteration table shares the terminal
  ProgressReporter progress(po);
  const cal::Summary s =
      cal::calibrate(model, measured, params, opt, [&](const cal::IterationRecord& r) {
        std::cout << "  " << std::setw(5) << r.stage << std::setw(6) << r.iteration << std::setw(13)
                  << std::setprecision(6) << r.cost << std::setw(7) << r.simulations << std::setw(9)
                  << std::setprecision(3) << r.wall_time_s
                  << (r.step_accepted ? "" : "  (rejected)") << std::endl;
        // Simulations used of the budget; the fit may converge before the budget is spent, so
        // the time left is an upper bound.
        progress.update(r.simulations, opt.max_simulations);
      });
  interrupt.reset();

  std::cout << "\n" << cal::termination_name(s.termination) << ": " << s.message << "\n";
  if (s.termination == cal::Termination::invalid_start) {
    throw data::InputError("calibration not started: " + s.message);
  }
  std::cout << std::left << std::setw(20) << "parameter" << std::setw(16) << "start"
            << std::setw(16) << "result" << std::setw(16) << "sd"
            << "note\n";
  for (std::size_t i = 0; i < s.parameters.size(); ++i) {
    const auto& p = s.parameters[i];
    if (!p.free) continue;
    std::string sd = "-", note;
    for (std::size_t j = 0; j < s.free_names.size(); ++j) {
      if (s.free_names[j] != p.name || !s.uncertainty.computed) continue;
      if (s.uncertainty.identifiable[j]) {
        sd = format_value(s.uncertainty.sd[j], p.unit);
      } else {
        note = "not identifiable";
      }
    }
    std::cout << std::setw(20) << p.name << std::setw(16) << format_value(s.start[i].value, p.unit)
              << std::setw(16) << format_value(p.value, p.unit) << std::setw(16) << sd << note
              << "\n";
  }
  for (const auto& d : s.uncertainty.unidentified) {
    std::cout << "not determined by the data: " << d.description << "\n";
  }
  // Shear envelope quantities the shot determines (docs/calibration.md, "Shear envelope
  // quantities a shot determines"), in MPa where they are stresses.
  if (!s.uncertainty.derived.empty()) {
    std::cout << std::setw(28) << "envelope quantity" << std::setw(16) << "result" << std::setw(16)
              << "sd"
              << "definition\n";
    for (const auto& d : s.uncertainty.derived) {
      const bool stress = d.unit == "Pa";
      const std::string unit = stress ? "MPa" : "1";
      const double f = stress ? 1e-6 : 1.0;
      std::cout << std::setw(28) << d.name << std::setw(16) << format_value(d.value * f, unit)
                << std::setw(16)
                << (d.determined ? format_value(d.sd * f, unit) : std::string("not determined"))
                << d.description
                << (d.secant_scale > 1.0 ? " (sd widened x" + format_value(d.secant_scale, "1") +
                                               " by the secant check)"
                                         : std::string())
                << "\n";
    }
  }
  if (!s.uncertainty.computed) std::cout << s.uncertainty.message << "\n";
  // Say when the sd are wider than the noise alone gives (docs/calibration.md, "Model error").
  if (s.uncertainty.computed &&
      (s.uncertainty.reduced_chi_square > 1.0 || s.uncertainty.model_error_detected)) {
    std::cout << "sd scaled: " << s.uncertainty.message << "\n";
  }
  std::cout << s.simulations << " simulations (" << s.failed_simulations << " failed), "
            << std::setprecision(3) << s.wall_time_s << " s, cost " << s.initial_cost << " -> "
            << s.final_cost << (s.converged() ? "" : "  [NOT CONVERGED]") << std::right << "\n";

  if (out != in)
    std::filesystem::copy_file(in, out, std::filesystem::copy_options::overwrite_existing);
  data::update_case_file(out, "/calibration",
                         [&](data::GroupWriter& g) { cal::write_calibration(g, s, opt); });
  std::cout << "wrote " << out.string() << " /calibration\n";
  if (s.termination == cal::Termination::failed) {
    throw std::runtime_error("calibration failed: " + s.message);
  }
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
  c->add_option("--threads", a->threads, "Concurrent forward runs (default 2)");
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
    run(*a);
  });
}

}  // namespace kolsky::pipelines
