#pragma once
// Units written in gauge-record column headers, in the forms labs write them (docs/pulses.md):
// `Time/s`, `Time (us)`, `strain [με]`, `signal/ε`, `(V)`, `inc_mV`, `microstrain`, `strain ue`.
// A unit in parentheses, brackets or after a '/' is explicit: an unknown one is reported (the
// reader refuses it by name rather than guessing); a unit word at the end of a name (after a
// blank, '_' or '-') counts only when it is a known unit.
#include <string>

namespace kolsky::bar {

enum class Quantity { none, time, strain, voltage };

struct HeaderUnit {
  Quantity quantity = Quantity::none;
  double to_si = 1.0;  // seconds, strain (1) or volts per unit
  std::string symbol;  // as written in the header, e.g. "με", "us"
  std::string header;  // the header the unit was read from (empty when given by option)
};

enum class UnitStatus { none, known, unknown };

struct UnitReading {
  UnitStatus status = UnitStatus::none;
  HeaderUnit unit;    // when known
  std::string token;  // the explicit token when unknown
};

// The unit of one header text; never throws.
UnitReading read_header_unit(const std::string& header);

// A unit by its symbol ("s", "us", "microstrain", "mV", ...); quantity none when unknown.
HeaderUnit unit_by_symbol(const std::string& symbol);

// "time", "strain", "voltage", "no unit".
const char* quantity_name(Quantity q);

// The header with its unit removed ("incident_bar_signal/με" -> "incident_bar_signal"), so
// that columns can be named without their unit.
std::string name_without_unit(const std::string& header);

}  // namespace kolsky::bar
