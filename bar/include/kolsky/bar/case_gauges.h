#pragma once
// Gauge records read back from a case file (docs/case-file.md, docs/pulses.md "From the case
// file"): a stored record (/experiment/gauges, written by `kolsky pulses`), the synthetic
// experiment's noisy gauges (/experiment/synthetic, `kolsky synth`) or a simulation's gauges
// (/simulation/gauges, `kolsky simulate`). All three hold strains in the gauge sense (tension
// positive), the same sense as a text export converted to strain, so the analysis that follows
// is the same as for a CSV record.
//
// Bad input (no such group or dataset, a dataset that is not 1-D, channels of different
// lengths, a missing or wrong `unit` attribute, a time base that is not uniform, too few
// samples, non-finite values) throws data::CaseFileError naming the case file and the dataset.
#include <string>

#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/bar/pulse_output.h"
#include "kolsky/data/case_file.h"

namespace kolsky::bar {

enum class CaseGaugeSource { experiment, synthetic, simulation };

// "experiment", "synthetic" or "simulation" -> the source; anything else throws
// data::InputError naming `key` (the flag) and the value.
CaseGaugeSource parse_case_gauge_source(const std::string& name, const std::string& key);
const char* case_gauge_source_name(CaseGaugeSource source);

// Where each source lives in the case file.
struct CaseGaugeLayout {
  std::string group;                        // e.g. "/experiment/synthetic"
  std::string time, incident, transmitted;  // dataset names within the group
};
CaseGaugeLayout case_gauge_layout(CaseGaugeSource source);

struct CaseGaugeRecord {
  std::string group;     // the group read, e.g. "/simulation/gauges"
  GaugeStrains strains;  // gauge sense, tension positive; uniform time base
  GaugeRecordInfo info;  // as read (signal unit "1", one strain per unit), for the summary
};

// Smallest record accepted (the text readers' limit too).
inline constexpr std::size_t kMinCaseGaugeSamples = 16;
// Largest deviation of a stored time from start + k dt, as a fraction of dt.
inline constexpr double kUniformTimeTolerance = 1e-3;

CaseGaugeRecord read_case_gauges(const data::CaseReader& reader, CaseGaugeSource source);

}  // namespace kolsky::bar
