#pragma once
// `kolsky pulses` internals shared by the single-shot and the batch paths (cmd_pulses.cc,
// pulses_batch.cc).
#include <optional>
#include <string>
#include <vector>

#include "kolsky/bar/pulse_analysis.h"

namespace kolsky::pipelines::detail {

struct PulsesArgs {
  std::string scenario, out, csv, plot;
  std::vector<std::string> gauges;
  std::string case_in, gauges_from = "experiment";
  std::string format = "generic";
  std::string params, params_format = "lanl";
  std::string time_col;
  std::vector<std::string> incident_cols, transmitted_cols;
  std::string time_unit = "auto", delimiter, decimal = "auto";
  std::string sheet, strain_unit = "auto", voltage_unit = "auto";
  double max_time_step_ratio = 1.5;
  std::string batch_out;  // a directory: each --gauges file (or sheet) is one shot
  std::optional<double> sample_interval_us;
  std::string signal = "auto";
  std::optional<double> strain_per_volt, gauge_factor, excitation_V, gain, gain_incident,
      gain_transmitted;
  std::string bridge;
  std::optional<double> bar_diameter_mm, bar_modulus_GPa, bar_density, bar_poisson,
      gauge_incident_mm, gauge_transmitted_mm, specimen_diameter_mm, specimen_length_mm;
  std::string polarity;
  std::optional<double> lowpass_kHz;
  bool dispersion = false, dispersion_amplitude = false;
  std::string wave_speed = "nominal";
  std::optional<double> incident_start_us, reflected_start_us, transmitted_start_us, window_us;
};

// What one shot gave, for the batch summary.
struct ShotOutcome {
  std::string record_name;
  std::size_t samples = 0;
  double sample_interval_s = 0.0;
  std::string units;  // the units read, as printed
  bar::PulseSummary summary;
  std::size_t warnings = 0;
};

// One shot: reads the record, analyses it, writes --out (and --csv, --plot), prints the summary.
ShotOutcome run_pulses_shot(const PulsesArgs& a);

// --batch-out DIR: each --gauges file (each sheet with --sheet all) is one shot, written to
// DIR/SHOT.h5 and DIR/SHOT.csv, with DIR/summary.csv and DIR/summary.md; a shot that fails is a
// row with its reason, and the command then exits 2.
void run_pulses_batch(const PulsesArgs& a);

}  // namespace kolsky::pipelines::detail
