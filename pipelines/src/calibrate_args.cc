// The settings and steps the one-shot calibrate stage and the several-shot run share
// (calibrate_args.h).
#include "calibrate_args.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "kolsky/calibrate/calibration_io.h"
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

}  // namespace

std::string format_value(double v, const std::string& unit) {
  std::ostringstream s;
  s << std::setprecision(5) << v << (unit == "1" ? "" : " " + unit);
  return s.str();
}

std::string free_parameter_table(const kolsky::calibrate::Summary& s, int name_width) {
  std::ostringstream text;
  text << std::left << std::setw(name_width) << "parameter" << std::setw(16) << "start"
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
    text << std::setw(name_width) << p.name << std::setw(16)
         << format_value(s.start[i].value, p.unit) << std::setw(16) << format_value(p.value, p.unit)
         << std::setw(16) << sd << note << "\n";
  }
  return text.str();
}

kolsky::calibrate::CalibrationConfig calibration_config(const CalibrateOptions& a) {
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

}  // namespace kolsky::pipelines
