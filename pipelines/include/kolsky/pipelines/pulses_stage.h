#pragma once
// The gauge-analysis stage (`kolsky pulses`, docs/pulses.md): bar gauge records (text exports,
// workbooks, a lab's raw files, or a record stored in a case file) -> bar::analyze_pulses ->
// /experiment/gauges and /experiment/pulses of a case file (bar/pulse_output.h), with an
// optional CSV of the histories and an SVG plot. With `batch_out` every gauge file (every sheet
// with sheet = "all") is a shot, written to DIR/SHOT.h5 and DIR/SHOT.csv, with DIR/summary.csv
// and DIR/summary.md.
//
// The options are the command's flags in the command's words and units, so that bad input names
// the flag (data::InputError, the key is the flag) whichever front end gave it.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/pipelines/stage.h"

namespace kolsky::pipelines {

struct PulsesOptions {
  std::string scenario;             // --scenario: bars, gauges and specimen
  std::string out;                  // --out: case file (required with gauges)
  std::string csv, plot;            // --csv, --plot; empty: none
  std::vector<std::string> gauges;  // --gauges: one file per channel, or per shot with batch_out
  std::string case_in;              // --case: read the record from (and write into) this case file
  std::string gauges_from = "experiment";      // --gauges-from: experiment, synthetic, simulation
  std::string format = "generic";              // --format: generic, lanl-raw
  std::string params, params_format = "lanl";  // --params, --params-format: lanl, surepulse
  std::string time_col;
  std::vector<std::string> incident_cols, transmitted_cols;  // NAME, POSITION, optionally @FILE
  std::string time_unit = "auto", delimiter, decimal = "auto";
  std::string sheet, strain_unit = "auto", voltage_unit = "auto";
  double max_time_step_ratio = 1.5;
  std::string batch_out;  // --batch-out: a folder; each --gauges file (or sheet) is one shot
  std::optional<double> sample_interval_us;
  std::string signal = "auto";  // auto, volts, strain
  std::optional<double> strain_per_volt, gauge_factor, excitation_V, gain, gain_incident,
      gain_transmitted;
  std::string bridge;  // quarter, half, full; empty: the setup's
  std::optional<double> bar_diameter_mm, bar_modulus_GPa, bar_density, bar_poisson,
      gauge_incident_mm, gauge_transmitted_mm, specimen_diameter_mm, specimen_length_mm;
  std::string polarity;  // auto, compression, tension; empty: the setup's or auto
  std::optional<double> lowpass_kHz;
  bool dispersion = false, dispersion_amplitude = false;
  std::string wave_speed = "nominal";  // nominal, measured
  std::optional<double> incident_start_us, reflected_start_us, transmitted_start_us, window_us;
  // notice: the warnings; log: the analysis summary and the files written. No progress and no
  // interrupt (a shot takes well under a second).
  StageCallbacks callbacks;

  // The checks that need no file: which inputs and outputs go together. On false, `error` is
  // the text of the data::InputError pulses_stage would throw.
  bool validate(std::string* error) const;
};

// One shot's result.
struct PulsesShot {
  std::string name, file, sheet;  // batch: the shot's name in DIR, its file and sheet
  bool ok = false;
  std::string message;      // why it failed (empty when ok)
  std::string record_name;  // the record read (file, or case file : group)
  std::size_t samples = 0;
  double sample_interval_s = 0.0;
  std::string units;  // the units read, as logged
  bar::PulseSummary summary;
  std::size_t warnings = 0;
  std::filesystem::path case_path;  // written
};

struct PulsesSummary {
  // failed: the analysis of the one shot failed (nothing written), or some batch shots failed
  // (their rows say why; the others are written).
  StageTermination termination = StageTermination::failed;
  std::string message;
  std::vector<PulsesShot> shots;                              // one, or every shot of the batch
  std::filesystem::path batch_summary_csv, batch_summary_md;  // batch only
};

// Throws data::InputError for bad options, records or setup (before anything is written),
// data::CaseFileError for a case file that cannot be read or written.
PulsesSummary pulses_stage(const PulsesOptions& options);

}  // namespace kolsky::pipelines
