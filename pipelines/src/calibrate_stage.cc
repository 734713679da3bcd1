#include "kolsky/pipelines/calibrate_stage.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "kolsky/calibrate/calibration_io.h"
#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"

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

std::string format_value(double v, const std::string& unit) {
  std::ostringstream s;
  s << std::setprecision(5) << v << (unit == "1" ? "" : " " + unit);
  return s.str();
}

}  // namespace

bool CalibrateOptions::validate(std::string* error) const {
  if (case_file.empty()) {
    *error = "CalibrateOptions::case_file (CASE) is required";
    return false;
  }
  if (threshold_scan < -1) {
    *error = "--threshold-scan: " + std::to_string(threshold_scan) + " must not be negative";
    return false;
  }
  return true;
}

CalibrateSummary calibrate_stage(const CalibrateOptions& a) {
  std::string error;
  if (!a.validate(&error)) throw data::InputError(error);
  const StageCallbacks& cb = a.callbacks;
  namespace cal = kolsky::calibrate;
  const std::filesystem::path in = a.case_file;
  const std::filesystem::path out = a.out.empty() ? in : std::filesystem::path(a.out);
  if (!std::filesystem::exists(in)) throw data::InputError(a.case_file + ": no such case file");
  data::check_output_path(out, a.out.empty() ? "CASE" : "--out");
  if (!a.from.empty()) data::check_not_an_input(out, "--out", {{a.from, "the --from file"}});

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

  data::Scenario scenario;
  cal::Measurements measured;
  {
    const data::CaseReader reader(in);
    scenario = data::read_setup(reader);
    cal::CaseDataOptions dopt;
    if (cfg.channels) dopt.channels = *cfg.channels;
    if (cfg.window_start_s) dopt.window_start_s = *cfg.window_start_s;
    if (cfg.window_end_s) dopt.window_end_s = *cfg.window_end_s;
    if (cfg.use_dic) dopt.use_dic = *cfg.use_dic;
    measured = cal::read_measurements(reader, scenario.camera, dopt);
  }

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

  cal::Options opt;
  opt.max_simulations = cfg.budget.value_or(100);
  opt.num_threads = cfg.threads.value_or(2);
  opt.max_iterations = cfg.max_iterations.value_or(30);
  opt.staged = cfg.staged.value_or(false);
  if (cfg.threshold_scan_points) opt.threshold_scan_points = *cfg.threshold_scan_points;
  opt.pre_fracture_end_s = cfg.pre_fracture_end_s.value_or(0.0);
  if (cfg.dic_loss) opt.dic_loss = *cfg.dic_loss;
  cb.record("kolsky calibrate: meshing " + scenario.name);
  cal::CdemOptions copt;
  copt.fracture = a.fracture;
  const cal::CdemForwardModel probe(scenario, copt);
  // One time step for every run (finite differences then see no change of discretisation):
  // 0.8 of the start's stable limit; runs much stiffer than the start fail and are rejected.
  copt.time_step_s = 0.8 * probe.stable_time_step_s(cal::simulation_values_of(params));
  const cal::CdemForwardModel model(scenario, probe.mesh(), copt);
  {
    std::ostringstream line;
    line << "  " << probe.mesh().triangles.size() << " blocks, time step " << copt.time_step_s * 1e9
         << " ns, " << measured.gauges.size() << " gauge series"
         << (measured.dic.empty() ? ", no DIC" : ", DIC") << "; budget " << opt.max_simulations
         << " simulations on " << opt.num_threads << " threads (Ctrl-C keeps the best so far)";
    cb.record(line.str());
  }
  cb.record("  stage  iter         cost   sims   wall_s");
  // The calibrator checks the flag between forward runs and keeps the best result so far.
  opt.interrupt = cb.interrupt;
  const cal::Summary s =
      cal::calibrate(model, measured, params, opt, [&](const cal::IterationRecord& r) {
        std::ostringstream line;
        line << "  " << std::setw(5) << r.stage << std::setw(6) << r.iteration << std::setw(13)
             << std::setprecision(6) << r.cost << std::setw(7) << r.simulations << std::setw(9)
             << std::setprecision(3) << r.wall_time_s << (r.step_accepted ? "" : "  (rejected)");
        cb.record(line.str());
        // Simulations used of the budget; the fit may converge before the budget is spent, so
        // the time left is an upper bound.
        if (cb.progress) cb.progress("calibrate", r.simulations, opt.max_simulations);
      });

  cb.record("");
  cb.record(std::string(cal::termination_name(s.termination)) + ": " + s.message);
  if (s.termination == cal::Termination::invalid_start) {
    throw data::InputError("calibration not started: " + s.message);
  }
  std::ostringstream text;
  std::string line_text;
  text << std::left << std::setw(20) << "parameter" << std::setw(16) << "start" << std::setw(16)
       << "result" << std::setw(16) << "sd"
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
    text << std::setw(20) << p.name << std::setw(16) << format_value(s.start[i].value, p.unit)
         << std::setw(16) << format_value(p.value, p.unit) << std::setw(16) << sd << note << "\n";
  }
  for (const auto& d : s.uncertainty.unidentified) {
    text << "not determined by the data: " << d.description << "\n";
  }
  // Shear envelope quantities the shot determines (docs/calibration.md, "Shear envelope
  // quantities a shot determines"), in MPa where they are stresses.
  if (!s.uncertainty.derived.empty()) {
    text << std::setw(28) << "envelope quantity" << std::setw(16) << "result" << std::setw(16)
         << "sd"
         << "definition\n";
    for (const auto& d : s.uncertainty.derived) {
      const bool stress = d.unit == "Pa";
      const std::string unit = stress ? "MPa" : "1";
      const double f = stress ? 1e-6 : 1.0;
      text << std::setw(28) << d.name << std::setw(16) << format_value(d.value * f, unit)
           << std::setw(16)
           << (d.determined ? format_value(d.sd * f, unit) : std::string("not determined"))
           << d.description
           << (d.secant_scale > 1.0
                   ? " (sd widened x" + format_value(d.secant_scale, "1") + " by the secant check)"
                   : std::string())
           << "\n";
    }
  }
  if (!s.uncertainty.computed) text << s.uncertainty.message << "\n";
  // Say when the sd are wider than the noise alone gives (docs/calibration.md, "Model error").
  if (s.uncertainty.computed &&
      (s.uncertainty.reduced_chi_square > 1.0 || s.uncertainty.model_error_detected)) {
    text << "sd scaled: " << s.uncertainty.message << "\n";
  }
  text << s.simulations << " simulations (" << s.failed_simulations << " failed), "
       << std::setprecision(3) << s.wall_time_s << " s, cost " << s.initial_cost << " -> "
       << s.final_cost << (s.converged() ? "" : "  [NOT CONVERGED]") << std::right << "\n";

  for (std::istringstream lines(text.str()); std::getline(lines, line_text);) cb.record(line_text);

  if (out != in)
    std::filesystem::copy_file(in, out, std::filesystem::copy_options::overwrite_existing);
  data::update_case_file(out, "/calibration",
                         [&](data::GroupWriter& g) { cal::write_calibration(g, s, opt); });
  cb.record("wrote " + out.string() + " /calibration");
  CalibrateSummary summary;
  summary.result = s;
  summary.written = out;
  summary.message = s.message;
  switch (s.termination) {
    case cal::Termination::interrupted:
      summary.termination = StageTermination::interrupted;
      break;
    case cal::Termination::failed:
      summary.termination = StageTermination::failed;
      summary.message = "calibration failed: " + s.message;
      break;
    default:
      summary.termination = StageTermination::finished;
  }
  return summary;
}

}  // namespace kolsky::pipelines
