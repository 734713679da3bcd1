#pragma once
// Internal to `kolsky calibrate`: the command's settings, and the steps that the one-shot stage
// (calibrate_stage.cc) and the several-shot run (cmd_calibrate_shots.cc) share.
#include <string>
#include <vector>

#include "kolsky/calibrate/calibration_io.h"
#include "kolsky/calibrate/calibrator.h"
#include "kolsky/calibrate/measurements.h"
#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/calibrate_stage.h"

namespace kolsky::pipelines {

// The one-shot stage's options (calibrate_stage.h) and what several shots add.
struct CalibrateArgs : CalibrateOptions {
  std::vector<std::string> case_files;  // as given; several: calibrate_shots
  std::string per_shot;                 // several shots: parameters fitted per shot
  std::string design_target;            // several shots: experiment design target
  std::string design_loads_MPa;         // several shots: candidate loads
};

std::string format_value(double v, const std::string& unit);
// The table of the free parameters (name, start, result, sd or "not identifiable"), the name
// column `name_width` wide, one line per parameter after the header.
std::string free_parameter_table(const kolsky::calibrate::Summary& s, int name_width);
// --from file, then the command line; throws data::InputError.
kolsky::calibrate::CalibrationConfig calibration_config(const CalibrateOptions& a);
// The parameters of `scenario` with the configuration's fit, starts, bounds, typical magnitudes
// and steps; throws data::InputError naming the flag.
std::vector<kolsky::calibrate::Parameter> calibration_parameters(
    const data::Scenario& scenario, const kolsky::calibrate::CalibrationConfig& cfg);
kolsky::calibrate::Options calibration_options(const kolsky::calibrate::CalibrationConfig& cfg);
kolsky::calibrate::CaseDataOptions case_data_options(
    const kolsky::calibrate::CalibrationConfig& cfg);

// `kolsky calibrate CASE1.h5 CASE2.h5 ...` (cmd_calibrate_shots.cc).
void run_calibrate_shots(const CalibrateArgs& a);

}  // namespace kolsky::pipelines
