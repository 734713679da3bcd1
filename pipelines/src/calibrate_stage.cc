#include "kolsky/pipelines/calibrate_stage.h"

#include "calibrate_args.h"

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

  const cal::CalibrationConfig cfg = calibration_config(a);

  data::Scenario scenario;
  cal::Measurements measured;
  {
    const data::CaseReader reader(in);
    scenario = data::read_setup(reader);
    const cal::CaseDataOptions dopt = case_data_options(cfg);
    measured = cal::read_measurements(reader, scenario.camera, dopt);
  }

  const std::vector<cal::Parameter> params = calibration_parameters(scenario, cfg);

  cal::Options opt = calibration_options(cfg);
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
  text << free_parameter_table(s, 20) << std::left;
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
