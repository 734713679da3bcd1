#pragma once
// Outputs of `kolsky pulses`: the CSV whose column names are a contract (issue 3, point 5),
// an SVG plot, and the case-file groups /experiment/gauges and /experiment/pulses.
#include <filesystem>
#include <string>
#include <vector>

#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/data/case_transaction.h"

namespace kolsky::bar {

// Columns, in order: time_s, eps_i, eps_r, eps_t, force_front_N, force_back_N, stress_Pa,
// strain, strain_rate_per_s, equilibrium, stress_1wave_Pa, stress_2wave_Pa, strain_1wave,
// strain_rate_1wave_per_s, then brazilian_stress_Pa for a disc. One header line, no comments.
std::vector<std::string> pulses_csv_columns(const PulseHistories& h);
void write_pulses_csv(const std::filesystem::path& path, const PulseHistories& h);

// Two panels: the three face pulses against time (us), and stress (MPa) against strain.
std::string pulses_svg(const PulseResult& result, const std::string& title);
void write_pulses_svg(const std::filesystem::path& path, const PulseResult& result,
                      const std::string& title);

// What was read, for /experiment/gauges.
struct GaugeRecordInfo {
  std::vector<std::string> sources;  // files and columns, as given
  std::string signal_unit;           // "V" or "1" (strain)
  std::vector<double> time_s;
  std::vector<double> incident_signal, transmitted_signal;  // as read (averaged channels)
  double incident_strain_per_unit = 1.0, transmitted_strain_per_unit = 1.0;
  std::vector<Warning> warnings;
};

// Writes /experiment/gauges and /experiment/pulses in one transaction (both land or neither);
// the pulses' attribute `gauges_group` is "/experiment/gauges". The CSV and SVG are written
// whole or not at all (data::write_file_atomically).
void write_pulses_case(const std::filesystem::path& case_path, const GaugeRecordInfo& gauges,
                       const PulseResult& result, const SpecimenSection& specimen);

// The two halves of write_pulses_case. write_pulses_group replaces /experiment/pulses only and
// records in its attribute `gauges_group` the case-file group that holds the analysed record
// (a record read back from a case file is not written again: nothing stored is lost).
void write_gauges_group(const std::filesystem::path& case_path, const GaugeRecordInfo& gauges);
void write_pulses_group(const std::filesystem::path& case_path, const PulseResult& result,
                        const SpecimenSection& specimen, const std::string& gauges_group);
void write_gauges_group(data::CaseTransaction& transaction, const GaugeRecordInfo& gauges);
void write_pulses_group(data::CaseTransaction& transaction, const PulseResult& result,
                        const SpecimenSection& specimen, const std::string& gauges_group);

}  // namespace kolsky::bar
