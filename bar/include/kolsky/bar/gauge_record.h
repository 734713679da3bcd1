#pragma once
// Reading gauge records from oscilloscope and data-recorder text exports (CSV, TSV,
// semicolon or whitespace separated, UTF-8 with or without a BOM, or UTF-16) and from
// spreadsheets (.xls, .xlsx: bar/worksheet.h), docs/pulses.md.
//
// Untidy exports are expected: lines of scope settings above the data (kept as metadata when
// they look like `key, value`), header names, decimal commas, bytes that are not UTF-8 (never
// decoded, only passed through), Windows line ends, and time columns printed with too few
// digits. Rows are data when every requested column parses as a number, so settings printed
// beside the data (Tektronix) do not disturb it. Bad input throws data::InputError naming the
// file, the line and the column; recoverable oddities become named warnings.
//
// Checked, never guessed: every data line has the data's field count (an extra field is refused
// like a missing one, which catches decimal commas in comma-separated lines); numbers are
// decimal (no hexadecimal, no NUL bytes); a step in the time column above max_step_ratio times
// the median step is a gap, refused with its place and size; units in the headers (time,
// strain, voltage: bar/header_units.h) are read, and an unknown one is refused by name.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "kolsky/bar/header_units.h"
#include "kolsky/bar/warning.h"
#include "kolsky/data/bars.h"

namespace kolsky::bar {

enum class DecimalMark { auto_detect, point, comma };
// lanl_raw: the LANL .raw layout (key/value settings in columns 1-2; channel names in row 1,
// start time and sample interval in rows 2-3 of the data columns, then the samples).
enum class TableLayout { generic, lanl_raw };

struct TableOptions {
  char delimiter = 0;  // 0: detected among tab, ';', ',' and whitespace
  DecimalMark decimal = DecimalMark::auto_detect;
  TableLayout layout = TableLayout::generic;
  // Seconds per unit of the time column; 0: from the header name ("(ms)", "(us)", "(µs)",
  // "(ns)", "(s)"), else seconds with a warning when the result looks wrong.
  double time_unit_s = 0.0;
  // Sample interval; used when there is no time column, and to rebuild a coarse time column.
  double sample_interval_s = 0.0;
  // Consecutive samples at the channel's extreme that count as clipping.
  int clip_run = 8;
  // Largest step of the time column, as a multiple of its median step, not taken for a gap.
  double max_step_ratio = 1.5;
  // Unit of every channel column; quantity none: from each column's header (or none).
  HeaderUnit channel_unit;
  // Spreadsheets: the sheet by name or 1-based position; empty: the first.
  std::string sheet;

  bool validate(std::string* error) const;
};

// Columns are named by header name (exact, then case-insensitive) or by 1-based position.
struct TableRequest {
  std::string time_column;           // empty: no time column (needs sample_interval_s)
  std::vector<std::string> columns;  // channels to read
};

struct GaugeTable {
  std::string source;
  std::vector<double> time_s;  // uniform after reading (rebuilt when coarse)
  double dt_s = 0.0;
  std::vector<std::vector<double>> columns;  // one per requested channel, in request order
  std::vector<std::string> column_names;     // header names where known, else "column N"
  std::vector<HeaderUnit> column_units;      // per channel; quantity none when no unit is known
  HeaderUnit time_unit;  // of the time column as read (quantity none: assumed s)
  std::string sheet;     // the sheet read, for spreadsheets
  std::map<std::string, std::string> metadata;  // `key, value` header lines, as written
  std::vector<Warning> warnings;
};

GaugeTable parse_gauge_table(const std::string& text, const std::string& source,
                             const TableRequest& request, const TableOptions& options);
// Text exports by content; .xls and .xlsx (by extension) as spreadsheets.
GaugeTable read_gauge_table(const std::filesystem::path& path, const TableRequest& request,
                            const TableOptions& options);

// Strain per volt of a gauge circuit (bars.h): strain_per_volt when > 0, else
// bridge_factor / (gauge_factor * excitation * gain), bridge factor 4, 2, 1 for quarter,
// half, full. Throws InputError when neither is usable.
double strain_per_volt(const data::GaugeCircuit& circuit, const std::string& what);

// Averages several channels sample by sample (gauges on opposite sides of a bar).
std::vector<double> average_channels(const std::vector<std::vector<double>>& channels);

}  // namespace kolsky::bar
