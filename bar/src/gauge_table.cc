#include "gauge_table.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "kolsky/data/error.h"

namespace kolsky::bar::detail {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// A cell's text for metadata values and messages.
std::string cell_text(const Cell& c) {
  if (c.kind == CellKind::number && c.text.empty()) return fmt(c.number);
  return c.text;
}

bool unit_only(const Cell& c) {
  if (c.kind != CellKind::text) return false;
  const std::string& s = c.text;
  if (s.size() >= 2 &&
      ((s.front() == '(' && s.back() == ')') || (s.front() == '[' && s.back() == ']')))
    return true;
  return unit_by_symbol(s).quantity != Quantity::none;
}

// A time unit written anywhere in a header line that is not split like the data
// ("Time(μs)   Incident Bar (V)" above tab-separated data): the first "(unit)" or "[unit]"
// group that is a time unit.
HeaderUnit unit_in_line(const SheetRow& row) {
  std::string line;
  for (const Cell& c : row.cells) line += cell_text(c) + " ";
  for (std::size_t a = line.find_first_of("(["); a != std::string::npos;
       a = line.find_first_of("([", a + 1)) {
    const std::size_t b = line.find_first_of(")]", a);
    if (b == std::string::npos) break;
    HeaderUnit u = unit_by_symbol(line.substr(a + 1, b - a - 1));
    if (u.quantity == Quantity::time) {
      u.header = line.substr(0, line.size() - 1);
      return u;
    }
  }
  return {};
}

double metadata_sample_interval(const std::map<std::string, std::string>& meta) {
  for (const auto& [key, value] : meta) {
    const std::string k = lower(key);
    if (k.find("sample interval") != std::string::npos ||
        k.find("sampling interval") != std::string::npos || k == "dt" || k == "timestep") {
      double v = 0.0;
      const auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
      if (ec == std::errc() && v > 0.0) return v;
    }
  }
  return 0.0;
}

class Places {
 public:
  explicit Places(const Worksheet& s) : s_(s) {}
  // "FILE:LINE, column NAME" or "FILE, sheet 'S' cell B5 (NAME)".
  std::string at(int row, std::size_t col, const std::string& name) const {
    if (!s_.from_workbook) return s_.source + ":" + std::to_string(row) + ", column " + name;
    return s_.source + ", sheet '" + s_.name + "' cell " + column_letters(col) +
           std::to_string(row) + " (" + name + ")";
  }
  std::string row_word() const { return s_.from_workbook ? "row" : "line"; }

 private:
  const Worksheet& s_;
};
}  // namespace

std::string printable(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    // A well-formed UTF-8 sequence is kept whole.
    const std::size_t len = c >= 0xF0 && c < 0xF5   ? 4
                            : c >= 0xE0             ? 3
                            : c >= 0xC2 && c < 0xE0 ? 2
                                                    : 0;
    bool utf8 = len > 0 && c < 0xF5 && i + len <= s.size();
    for (std::size_t k = 1; utf8 && k < len; ++k)
      utf8 = (static_cast<unsigned char>(s[i + k]) & 0xC0) == 0x80;
    if (utf8) {
      out.append(s, i, len);
      i += len - 1;
    } else if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      static const char* hex = "0123456789ABCDEF";
      out += "\\x";
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  return out;
}

GaugeTable table_from_rows(const Worksheet& sheet, const TableRequest& request,
                           const TableOptions& options, std::map<std::string, std::string> metadata,
                           std::vector<Warning> warnings) {
  const std::string& source = sheet.source;
  const Places places(sheet);
  GaugeTable table;
  table.source = source;
  table.sheet = sheet.name;
  table.metadata = std::move(metadata);
  table.warnings = std::move(warnings);
  for (const auto& w : sheet.warnings) table.warnings.push_back(w);
  const auto& rows = sheet.rows;
  if (request.columns.empty())
    throw data::InputError(source, 0, "columns", "no channel column requested");
  if (rows.empty())
    throw data::InputError(
        source, 0, "",
        sheet.from_workbook ? "sheet '" + sheet.name + "' is empty" : "file is empty");

  // The field count of the data: the most common one among the rows around the middle (data in
  // any real export), and which of those fields are numbers.
  const std::size_t mid = rows.size() / 2;
  std::map<std::size_t, int> counts;
  for (std::size_t i = mid >= 10 ? mid - 10 : 0; i < std::min(rows.size(), mid + 11); ++i)
    ++counts[rows[i].cells.size()];
  std::size_t fields = 0;
  int best = -1;
  for (const auto& [n, k] : counts)
    if (k > best) fields = n, best = k;
  std::size_t probe = mid;
  while (probe < rows.size() && rows[probe].cells.size() != fields) ++probe;
  const SheetRow& tail = rows[probe];
  std::vector<std::size_t> numeric_cols;
  for (std::size_t c = 0; c < tail.cells.size(); ++c)
    if (tail.cells[c].kind == CellKind::number) numeric_cols.push_back(c);
  if (numeric_cols.empty())
    throw data::InputError(source, tail.number, "",
                           "no numeric column in " + places.row_word() + " " +
                               std::to_string(tail.number) + " (from the middle of the data)");
  auto is_data = [&](const SheetRow& r) {
    if (r.cells.size() != fields) return false;
    for (std::size_t c : numeric_cols)
      if (r.cells[c].kind != CellKind::number) return false;
    return true;
  };
  std::size_t start = 0;
  while (start < rows.size() &&
         !(is_data(rows[start]) && (start + 1 >= rows.size() || is_data(rows[start + 1]))))
    ++start;
  if (start >= rows.size())
    throw data::InputError(source, 0, "", "no two consecutive data rows found");

  // Metadata: `key, value` rows in the header and beside the data.
  for (std::size_t i = 0; i < std::min(rows.size(), start + 64); ++i) {
    const auto& f = rows[i].cells;
    if (f.size() >= 2 && f[0].kind == CellKind::text && !f[0].text.empty() &&
        f[1].kind != CellKind::empty)
      table.metadata.emplace(f[0].text, cell_text(f[1]));
  }

  // Header names: the last header row with the data's field count that is not made of units
  // only; a units-only row (`(s)`, `[V]`, `us`, `με`) below it gives the units.
  std::vector<std::string> names;
  const SheetRow* units_row = nullptr;
  int names_line = 0;
  // Units are read from the names only when they head the data (with at most a units row
  // between): a settings row far above that happens to have the data's field count names
  // columns for lookup by name, not units.
  bool names_adjacent = false;
  for (std::size_t i = start; i-- > 0;) {
    const auto& f = rows[i].cells;
    if (f.size() != fields) continue;
    bool all_units = true, any = false;
    for (const Cell& c : f) {
      if (c.kind == CellKind::empty) continue;
      any = true;
      all_units &= unit_only(c);
    }
    if (!any) continue;
    if (all_units) {
      if (!units_row) units_row = &rows[i];
      continue;
    }
    for (const Cell& c : f) names.push_back(cell_text(c));
    names_line = rows[i].number;
    names_adjacent = i + 1 == start || (units_row && units_row == &rows[i + 1] && i + 2 == start);
    break;
  }
  auto resolve = [&](const std::string& spec, const std::string& role) -> std::size_t {
    const bool is_index =
        !spec.empty() && spec.size() < 6 && std::all_of(spec.begin(), spec.end(), [](char c) {
          return std::isdigit(static_cast<unsigned char>(c));
        });
    if (is_index) {
      const std::size_t index = static_cast<std::size_t>(std::stoul(spec));
      if (index < 1 || index > fields)
        throw data::InputError(source, 0, role,
                               "column " + spec + " out of range: the data has " +
                                   std::to_string(fields) + " columns");
      return index - 1;
    }
    for (int pass = 0; pass < 3; ++pass) {
      for (std::size_t c = 0; c < names.size(); ++c) {
        if (pass == 0   ? names[c] == spec
            : pass == 1 ? lower(names[c]) == lower(spec)
                        : lower(name_without_unit(names[c])) == lower(spec))
          return c;
      }
    }
    std::string known;
    for (const auto& n : names) {
      if (!known.empty()) known.append(", ");
      known.append("'").append(printable(n)).append("'");
    }
    throw data::InputError(
        source, names_line, role,
        "no column named '" + printable(spec) + "'" +
            (names.empty() ? std::string(" (no header names found; give a 1-based position)")
                           : "; columns are " + known));
  };
  std::vector<std::size_t> cols;
  for (const auto& spec : request.columns) cols.push_back(resolve(spec, "column " + spec));
  const bool has_time = !request.time_column.empty();
  const std::size_t time_col = has_time ? resolve(request.time_column, "time column") : 0;
  auto col_name = [&](std::size_t c) {
    return c < names.size() && !names[c].empty() ? printable(names[c])
                                                 : "column " + std::to_string(c + 1);
  };
  for (std::size_t c : cols) table.column_names.push_back(col_name(c));

  // Units from the header name, else from the units row.
  const bool units_adjacent = units_row && units_row == &rows[start - 1];
  auto header_unit = [&](std::size_t c, const std::string& option) -> HeaderUnit {
    for (const std::string& text :
         {c < names.size() && names_adjacent ? names[c] : std::string(),
          units_adjacent ? cell_text(units_row->cells[c]) : std::string()}) {
      const UnitReading r = read_header_unit(text);
      if (r.status == UnitStatus::known) return r.unit;
      if (r.status == UnitStatus::unknown)
        throw data::InputError(source, names_line, col_name(c),
                               "unknown unit '" + printable(r.token) + "' in the header '" +
                                   printable(text) + "' (known: s, ms, us, ns; strain, ε, %, " +
                                   "με, µε, ue, microstrain; V, mV); give " + option);
    }
    return {};
  };
  for (std::size_t c : cols) {
    HeaderUnit u = options.channel_unit;
    if (u.quantity == Quantity::none) u = header_unit(c, "--strain-unit");
    if (u.quantity == Quantity::time)
      throw data::InputError(source, names_line, col_name(c),
                             "the header '" + col_name(c) + "' gives a time unit ('" + u.symbol +
                                 "') for a gauge channel");
    table.column_units.push_back(u);
  }

  // Data rows: from `start` to the last row shaped like the data. Rows after it (another section
  // of the export) are ignored with a warning; inside it every row must have the data's fields.
  // A row with the data's fields (or one more or less), a number in some numeric column and no
  // word there is data with a fault (an extra or missing field, "1.2<NUL>", "0x10"), refused by
  // line below; a footer such as "Mean, 0.5, 0.3" or "End of record" is not.
  auto looks_like_data = [&](const SheetRow& r) {
    if (r.cells.size() + 1 < fields || r.cells.size() > fields + 1 || r.cells.size() < 2)
      return false;
    bool number = false;
    for (std::size_t c : numeric_cols) {
      if (c >= r.cells.size()) continue;
      const Cell& cell = r.cells[c];
      number |= cell.kind == CellKind::number;
      if (cell.kind == CellKind::text && cell.text.find_first_of("0123456789") == std::string::npos)
        return false;
    }
    return number;
  };
  std::size_t end = rows.size();
  while (end > start && !is_data(rows[end - 1]) && !looks_like_data(rows[end - 1])) --end;
  if (end < rows.size())
    table.warnings.push_back(
        {"trailing_lines_ignored", source + ": " + std::to_string(rows.size() - end) + " " +
                                       places.row_word() + "s after " + places.row_word() + " " +
                                       std::to_string(rows[end - 1].number) +
                                       " do not have the data's columns and were ignored"});
  auto value_of = [&](const SheetRow& r, std::size_t c) -> double {
    const std::string where = places.at(r.number, c, col_name(c));
    const Cell& cell = r.cells[c];
    switch (cell.kind) {
      case CellKind::number:
        if (!std::isfinite(cell.number))
          throw data::InputError(source, r.number, col_name(c),
                                 where + ": value is " + printable(cell_text(cell)));
        return cell.number;
      case CellKind::date:
        throw data::InputError(source, r.number, col_name(c),
                               where + ": holds a date or time (" + printable(cell.text) +
                                   "), not a number; format the column as numbers");
      case CellKind::error:
        throw data::InputError(source, r.number, col_name(c),
                               where + ": holds the error value " + printable(cell.text));
      case CellKind::empty:
        throw data::InputError(source, r.number, col_name(c), where + ": missing value");
      case CellKind::text:
        if (sheet.from_workbook) {
          // A number stored as text in a spreadsheet: decimal point only, the whole cell.
          double v = 0.0;
          const char* b = cell.text.data();
          const auto [p, ec] = std::from_chars(b, b + cell.text.size(), v);
          if (ec == std::errc() && p == b + cell.text.size() && std::isfinite(v)) return v;
        }
        break;
    }
    std::string why;
    if (cell.text.find('\0') != std::string::npos) why = " (it holds a NUL byte)";
    if (cell.text.find_first_of("xX") != std::string::npos &&
        cell.text.find_first_of("0123456789") != std::string::npos)
      why = " (hexadecimal numbers are not read: gauge records hold decimal numbers)";
    throw data::InputError(source, r.number, col_name(c),
                           where + ": non-numeric value '" + printable(cell.text) + "'" + why);
  };
  table.columns.assign(cols.size(), {});
  std::vector<double> time;
  std::vector<int> line_of;
  for (std::size_t i = start; i < end; ++i) {
    const SheetRow& r = rows[i];
    if (r.cells.size() != fields) {
      std::string hint;
      if (r.cells.size() > fields && sheet.name.empty() && !options.delimiter)
        hint = " (a decimal comma inside a comma-separated line splits a number in two)";
      throw data::InputError(source, r.number, "",
                             source + ":" + std::to_string(r.number) + ": " +
                                 std::to_string(r.cells.size()) + " fields where the data has " +
                                 std::to_string(fields) + hint);
    }
    for (std::size_t k = 0; k < cols.size(); ++k) table.columns[k].push_back(value_of(r, cols[k]));
    if (has_time) time.push_back(value_of(r, time_col));
    line_of.push_back(r.number);
  }

  std::size_t n = table.columns.front().size();
  double t0 = 0.0, dt = 0.0;
  if (options.layout == TableLayout::lanl_raw) {
    if (n < 3) throw data::InputError(source, 0, "", "LANL .raw: fewer than three data rows");
    t0 = table.columns.front()[0];
    dt = table.columns.front()[1];
    if (!(dt > 0.0))
      throw data::InputError(source, line_of[1], col_name(cols[0]),
                             "LANL .raw: sample interval (row 3) must be > 0");
    for (auto& c : table.columns) c.erase(c.begin(), c.begin() + 2);
    line_of.erase(line_of.begin(), line_of.begin() + 2);
    n -= 2;
    table.time_unit = {Quantity::time, 1.0, "s", "the .raw rows 2-3"};
  } else if (has_time) {
    HeaderUnit unit{Quantity::time, options.time_unit_s, "", "--time-unit"};
    if (!(options.time_unit_s > 0.0)) {
      unit = header_unit(time_col, "--time-unit");
      if (unit.quantity == Quantity::none && !names_adjacent && start > 0 && !sheet.from_workbook)
        unit = unit_in_line(rows[start - 1]);
      if (unit.quantity != Quantity::none && unit.quantity != Quantity::time)
        throw data::InputError(source, names_line, col_name(time_col),
                               "the time column's header '" + col_name(time_col) + "' gives a " +
                                   quantity_name(unit.quantity) + " unit ('" + unit.symbol + "')");
    }
    table.time_unit = unit;
    const double to_s = unit.quantity == Quantity::time ? unit.to_si : 1.0;
    for (double& t : time) t *= to_s;
    if (n < 2) throw data::InputError(source, 0, "", "record too short: fewer than two samples");
    std::size_t repeats = 0;
    std::vector<double> steps;
    for (std::size_t k = 1; k < n; ++k) {
      if (time[k] < time[k - 1])
        throw data::InputError(source, line_of[k], col_name(time_col),
                               places.at(line_of[k], time_col, col_name(time_col)) +
                                   ": time goes backwards (" + fmt(time[k]) + " after " +
                                   fmt(time[k - 1]) + ")");
      if (time[k] == time[k - 1])
        ++repeats;
      else
        steps.push_back(time[k] - time[k - 1]);
    }
    // A gap: a step above max_step_ratio times the median step (of the steps that move, so that
    // a time column printed with too few digits is not taken for one).
    if (!steps.empty()) {
      std::vector<double> sorted = steps;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                       sorted.end());
      const double median = sorted[sorted.size() / 2];
      for (std::size_t k = 1; k < n; ++k) {
        const double step = time[k] - time[k - 1];
        if (step > options.max_step_ratio * median)
          throw data::InputError(
              source, line_of[k], col_name(time_col),
              places.at(line_of[k], time_col, col_name(time_col)) + ": a gap in time of " +
                  fmt(step * 1e6) + " us between " + places.row_word() + "s " +
                  std::to_string(line_of[k - 1]) + " and " + std::to_string(line_of[k]) +
                  " (t = " + fmt(time[k - 1]) + " s to " + fmt(time[k]) + " s), " +
                  fmt(step / median) + " times the median step of " + fmt(median * 1e6) +
                  " us; samples are missing: split the record there, or raise the tolerance "
                  "(--max-time-step-ratio)");
      }
    }
    t0 = time.front();
    if (repeats > 0) {
      dt = options.sample_interval_s > 0.0 ? options.sample_interval_s
                                           : metadata_sample_interval(table.metadata);
      const std::string dt_source = options.sample_interval_s > 0.0 ? "the given sample interval"
                                    : dt > 0.0                      ? "the header's sample interval"
                                               : "the first and last time and the count";
      if (!(dt > 0.0)) dt = (time.back() - time.front()) / static_cast<double>(n - 1);
      table.warnings.push_back(
          {"coarse_time_column", source + ": time column '" + col_name(time_col) +
                                     "' repeats values (" + std::to_string(repeats) +
                                     " equal neighbours): printed with too few digits; rebuilt a "
                                     "uniform time base with dt = " +
                                     fmt(dt) + " s from " + dt_source});
    } else {
      dt = (time.back() - time.front()) / static_cast<double>(n - 1);
      double worst = 0.0;
      for (std::size_t k = 1; k < n; ++k)
        worst = std::max(worst, std::abs(time[k] - time[k - 1] - dt));
      if (worst > 0.01 * dt)
        table.warnings.push_back(
            {"nonuniform_time", source + ": sample spacing varies by up to " +
                                    fmt(100.0 * worst / dt) +
                                    " %; a uniform base from the first and last time is used"});
    }
    if (unit.quantity == Quantity::time && !(options.time_unit_s > 0.0) && unit.to_si != 1.0)
      table.warnings.push_back(
          {"time_unit_from_header", source + ": time column read in " + unit.symbol + " (1 " +
                                        unit.symbol + " = " + fmt(unit.to_si) +
                                        " s), from its header '" + col_name(time_col) + "'"});
    if (unit.quantity == Quantity::none && dt > 1e-3)
      table.warnings.push_back(
          {"time_unit_assumed", source + ": no unit in the time column's header '" +
                                    col_name(time_col) +
                                    "': read as seconds, but the sample interval is then " +
                                    fmt(dt) + " s; give --time-unit"});
  } else {
    dt = options.sample_interval_s > 0.0 ? options.sample_interval_s
                                         : metadata_sample_interval(table.metadata);
    if (!(dt > 0.0))
      throw data::InputError(source, 0, "time column",
                             "no time column and no sample interval (give one, or a time column)");
  }
  if (n < 16)
    throw data::InputError(source, 0, "", "record too short: " + std::to_string(n) + " samples");
  table.dt_s = dt;
  table.time_s.resize(n);
  for (std::size_t k = 0; k < n; ++k) table.time_s[k] = t0 + static_cast<double>(k) * dt;

  // Clipping: a run of samples pinned at the channel's extreme.
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    const auto& x = table.columns[c];
    const auto [mn, mx] = std::minmax_element(x.begin(), x.end());
    if (*mx == *mn) continue;
    for (double extreme : {*mx, *mn}) {
      std::size_t run = 0, longest = 0, at = 0;
      for (std::size_t k = 0; k < n; ++k) {
        run = x[k] == extreme ? run + 1 : 0;
        if (run > longest) {
          longest = run;
          at = k + 1 - run;
        }
      }
      if (longest >= static_cast<std::size_t>(std::max(options.clip_run, 2))) {
        table.warnings.push_back(
            {"clipped_channel", places.at(line_of[at], cols[c], table.column_names[c]) + ": " +
                                    std::to_string(longest) + " consecutive samples pinned at " +
                                    fmt(extreme) + ": the channel is clipped or saturated there"});
        break;
      }
    }
  }
  return table;
}

}  // namespace kolsky::bar::detail
