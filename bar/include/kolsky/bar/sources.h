#pragma once
// Bars, gauges and specimen from the parameter sheets that real SHPB tools write beside their
// records (docs/pulses.md, docs/validation.md). Each known quirk of a sheet is fixed
// visibly: a named warning says what was read and what was assumed.
//   lanl:      LANL / HopPyBar key-value sheets (the .raw header in columns 1-2, or an
//              *_Input.dat): mm, GPa, V; strain = 2 V / (GF * excitation * gain), the
//              "2 / gauge factor" of HopPyBar; gains from "Incident/Reflected Bar Gain" and
//              "Transmitted Bar Gain".
//   surepulse: SURE-Pulse shot descriptions (key : value, inches, lb/in^3, Msi); strain per
//              volt from the shunt calibration: (R_g / (R_g + R_shunt)) / GF per V_cal volts.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/bar/warning.h"
#include "kolsky/data/bars.h"

namespace kolsky::bar {

struct SourceSetup {
  data::BarSetup bars;  // gauge circuits filled in
  std::optional<SpecimenSection> specimen;
  std::optional<Polarity> polarity;  // from the sheet's test type
  std::vector<Warning> warnings;
};

// `key<TAB>value` or `key : value` lines, keys as written (bytes kept).
std::map<std::string, std::string> read_key_values(const std::filesystem::path& path);
std::map<std::string, std::string> parse_key_values(const std::string& text);

SourceSetup lanl_setup(const std::map<std::string, std::string>& sheet, const std::string& source);
SourceSetup surepulse_setup(const std::map<std::string, std::string>& sheet,
                            const std::string& source);

}  // namespace kolsky::bar
