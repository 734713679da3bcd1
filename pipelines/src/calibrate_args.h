#pragma once
// Internal to `kolsky calibrate`: the command's settings, and the steps that the one-shot run
// (cmd_calibrate.cc) and the several-shot run (cmd_calibrate_shots.cc) share.
#include <string>
#include <vector>

#include "kolsky/calibrate/calibration_io.h"
#include "kolsky/calibrate/calibrator.h"
#include "kolsky/calibrate/measurements.h"
#include "kolsky/data/scenario.h"

namespace kolsky::pipelines {

struct CalibrateArgs {
  std::string case_file;                // the one case file
  std::vector<std::string> case_files;  // as given; several: calibrate_shots
  std::string out;
  std::string fit;
  std::string from;
  std::string start;
  std::string bounds;
  std::string typical;
  std::string fd_step;
  std::string channels;
  std::string dic_loss;
  std::string per_shot;          // several shots: parameters fitted per shot
  std::string design_target;     // several shots: experiment design target
  std::string design_loads_MPa;  // several shots: candidate loads
  int budget = 0;
  int threads = 0;
  int max_iterations = 0;
  int threshold_scan = -1;  // -1: not given
  bool staged = false;
  bool no_dic = false;
  bool fracture = false;
  double pre_fracture_end_us = 0.0;
  double window_start_us = 0.0;
  double window_end_us = 0.0;
};

std::string format_value(double v, const std::string& unit);
// --from file, then the command line; throws data::InputError.
kolsky::calibrate::CalibrationConfig calibration_config(const CalibrateArgs& a);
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
