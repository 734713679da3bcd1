#pragma once
// The pulses stage's internals (pulses_stage.h): reading the channels of a text record, one
// shot, and the batch (pulses_channels.cc, pulses_stage.cc, pulses_batch.cc).
#include <string>
#include <vector>

#include "kolsky/bar/header_units.h"
#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/bar/pulse_output.h"
#include "kolsky/pipelines/pulses_stage.h"

namespace kolsky::pipelines::detail {

// The record's channels as read from the --gauges files, in SI (strain, or volts).
struct Channels {
  bar::GaugeRecordInfo info;
  double start_s = 0.0, dt_s = 0.0;
  // What the headers (or --strain-unit / --voltage-unit) say the channels hold; none: unknown.
  bar::Quantity incident_quantity = bar::Quantity::none, transmitted_quantity = bar::Quantity::none;
  std::string units;  // logged: "time us (header 'Time (us)'); incident microstrain (...)"
};

// Throws data::InputError naming the file and column.
Channels read_channels(const PulsesOptions& a, std::vector<bar::Warning>* warnings);

// The checks of PulsesOptions::validate, thrown as data::InputError naming the flag.
void check_pulses_options(const PulsesOptions& a);

// One shot: reads the record, analyses it, writes --out (and --csv, --plot), logs the summary
// through a.callbacks. A failed analysis comes back with ok = false and its reason (nothing
// written); bad input throws.
PulsesShot run_pulses_shot(const PulsesOptions& a);

// batch_out: each --gauges file (each sheet with --sheet all) is one shot, written to
// DIR/SHOT.h5 and DIR/SHOT.csv, with DIR/summary.csv and DIR/summary.md; a shot that fails is a
// row with its reason, and the summary is then `failed`.
PulsesSummary run_pulses_batch(const PulsesOptions& a);

}  // namespace kolsky::pipelines::detail
