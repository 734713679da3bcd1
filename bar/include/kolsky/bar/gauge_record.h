#pragma once
// Reading gauge records from oscilloscope and data-recorder text exports (CSV, TSV,
// semicolon or whitespace separated), docs/pulses.md.
//
// Untidy exports are expected: lines of scope settings above the data (kept as metadata when
// they look like `key, value`), header names, decimal commas, bytes that are not UTF-8 (never
// decoded, only passed through), Windows line ends, and time columns printed with too few
// digits. Rows are data when every requested column parses as a number, so settings printed
// beside the data (Tektronix) do not disturb it. Bad input throws data::InputError naming the
// file, the line and the column; recoverable oddities become named warnings.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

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
  std::vector<std::vector<double>> columns;     // one per requested channel, in request order
  std::vector<std::string> column_names;        // header names where known, else "column N"
  std::map<std::string, std::string> metadata;  // `key, value` header lines, as written
  std::vector<Warning> warnings;
};

GaugeTable parse_gauge_table(const std::string& text, const std::string& source,
                             const TableRequest& request, const TableOptions& options);
GaugeTable read_gauge_table(const std::filesystem::path& path, const TableRequest& request,
                            const TableOptions& options);

// Strain per volt of a gauge circuit (bars.h): strain_per_volt when > 0, else
// bridge_factor / (gauge_factor * excitation * gain), bridge factor 4, 2, 1 for quarter,
// half, full. Throws InputError when neither is usable.
double strain_per_volt(const data::GaugeCircuit& circuit, const std::string& what);

// Averages several channels sample by sample (gauges on opposite sides of a bar).
std::vector<double> average_channels(const std::vector<std::vector<double>>& channels);

}  // namespace kolsky::bar
