#pragma once
// The calibrate stage (`kolsky calibrate`, docs/calibration.md): CDEM constants fitted by
// calibrate::calibrate to the measured pulses and DIC fields of a case file, through the CDEM
// forward model (kolsky::run) on the case file's /setup; writes /calibration (of the case file,
// or of a copy of it at `out`).
//
// The options are the command's flags in the command's words and units, so that bad input names
// the flag (data::InputError) whichever front end gave it.
#include <filesystem>
#include <string>

#include "kolsky/calibrate/calibrator.h"
#include "kolsky/pipelines/stage.h"

namespace kolsky::pipelines {

struct CalibrateOptions {
  std::string case_file;  // CASE: /setup, /experiment/pulses and (unless no_dic) /dic
  std::string out;        // --out; empty: CASE
  std::string fit;        // --fit NAME[,NAME...]
  std::string from;       // --from: TOML file with a [calibration] table
  std::string start, bounds, typical, fd_step;      // --start, --bounds, --typical, --fd-step
  std::string channels, dic_loss;                   // --channels, --dic-loss
  int budget = 0, threads = 0, max_iterations = 0;  // 0: the [calibration] table's or default
  int threshold_scan = -1;                          // -1: not given
  bool staged = false, no_dic = false, fracture = false;
  double pre_fracture_end_us = 0.0, window_start_us = 0.0, window_end_us = 0.0;
  // progress: phase "calibrate", simulations used of the budget (the fit may converge first);
  // log: the settings, the iteration table and the result tables, line by line; interrupt:
  // checked by the calibrator between forward runs (runs started finish; the best result so far
  // is kept and written, marked interrupted).
  StageCallbacks callbacks;

  // The checks that need no file. On false, `error` is the text of the data::InputError
  // calibrate_stage would throw.
  bool validate(std::string* error) const;
};

struct CalibrateSummary {
  // finished: converged, or stopped at the iteration limit or the budget (result.termination
  // says which); interrupted; failed: Ceres or the forward model failed at an accepted point
  // (/calibration is still written, so the account is kept).
  StageTermination termination = StageTermination::failed;
  std::string message;
  calibrate::Summary result;
  std::filesystem::path written;  // the case file holding /calibration
};

// Throws data::InputError for bad options, parameters or a start the calibrator refuses
// (before /calibration is written), data::CaseFileError for a case file that cannot be read or
// written.
CalibrateSummary calibrate_stage(const CalibrateOptions& options);

}  // namespace kolsky::pipelines
