#pragma once
// The calibration's edges: the [calibration] table of a small TOML file, NAME=VALUE settings
// with units in the name, and the /calibration group of the case file (docs/calibration.md).
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kolsky/calibrate/calibrator.h"
#include "kolsky/data/case_file.h"

namespace kolsky::calibrate {

// "tensile_strength_MPa" -> ("tensile_strength", 1e6); "time_offset_us" -> ("time_offset",
// 1e-6); a bare catalogue name -> SI. Suffixes: _Pa _kPa _MPa _GPa _s _ms _us _ns _m _mm _um
// _J_m2. Throws data::InputError naming `source` for an unknown name or unit.
std::pair<std::string, double> parse_named_value(const std::string& key, double value,
                                                 const std::string& source);
// "a=1.2,tensile_strength_MPa=12" -> SI values by name; throws data::InputError.
std::map<std::string, double> parse_assignments(const std::string& text, const std::string& source);
// "a=0.2,k=0.05" -> values in internal units (Parameter::fd_step): bare catalogue names only
// (a unit suffix is refused: the step is a multiple of `typical`, or relative for log-scale
// parameters); throws data::InputError naming `source`.
std::map<std::string, double> parse_internal_steps(const std::string& text,
                                                   const std::string& source);

// What a [calibration] table (or the command line) may set. Unset fields keep defaults.
struct CalibrationConfig {
  std::vector<std::string> fit;
  std::map<std::string, double> start;                      // SI
  std::map<std::string, std::pair<double, double>> bounds;  // SI
  // Linear-scale parameters: the internal unit (SI, > 0; Parameter::typical). The
  // finite-difference step and the threshold scan's spacing are in that unit.
  std::map<std::string, double> typical;
  std::map<std::string, double> fd_step;  // internal units (Parameter::fd_step), > 0
  std::optional<int> budget;
  std::optional<int> threads;
  std::optional<int> max_iterations;
  std::optional<bool> staged;
  std::optional<double> pre_fracture_end_s;
  std::optional<double> window_start_s, window_end_s;
  std::optional<std::vector<GaugeChannel>> channels;
  std::optional<bool> use_dic;
  std::optional<RobustLoss> dic_loss;
  std::optional<int> threshold_scan_points;  // Options::threshold_scan_points
};
// Reads the [calibration] table of a TOML file; throws data::InputError naming file, line and
// key for unknown keys and bad values.
CalibrationConfig read_calibration_config(const std::filesystem::path& path);
GaugeChannel parse_channel(const std::string& name, const std::string& source);
RobustLoss parse_loss(const std::string& name, const std::string& source);

// Writes a Summary into the /calibration group (layout in docs/calibration.md).
void write_calibration(data::GroupWriter& group, const Summary& summary, const Options& options);

}  // namespace kolsky::calibrate
