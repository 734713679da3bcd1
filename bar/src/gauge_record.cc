#include "kolsky/bar/gauge_record.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "kolsky/data/error.h"

namespace kolsky::bar {
namespace {

struct Line {
  int number;  // 1-based
  std::string text;
};

std::vector<Line> split_lines(const std::string& text) {
  std::vector<Line> lines;
  std::size_t i = 0;
  int number = 1;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && text[j] != '\n' && text[j] != '\r') ++j;
    lines.push_back({number++, text.substr(i, j - i)});
    if (j < text.size() && text[j] == '\r' && j + 1 < text.size() && text[j + 1] == '\n') ++j;
    i = j + 1;
  }
  return lines;
}

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t')) --b;
  std::string out = s.substr(a, b - a);
  if (out.size() >= 2 && out.front() == '"' && out.back() == '"')
    out = out.substr(1, out.size() - 2);
  return out;
}

bool blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c == ' ' || c == '\t'; });
}

// Splits on `delim`; ' ' means runs of blanks and tabs.
std::vector<std::string> split_fields(const std::string& line, char delim) {
  std::vector<std::string> out;
  if (delim == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i >= line.size()) break;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      out.push_back(trim(line.substr(i, j - i)));
      i = j;
    }
    return out;
  }
  std::size_t i = 0;
  while (true) {
    const std::size_t j = line.find(delim, i);
    out.push_back(trim(line.substr(i, j == std::string::npos ? std::string::npos : j - i)));
    if (j == std::string::npos) break;
    i = j + 1;
  }
  return out;
}

// A whole field as a number (NaN and infinities included: they are rejected later, by name).
bool parse_number(const std::string& field, bool comma, double* value) {
  if (field.empty()) return false;
  std::string s = field;
  if (comma) std::replace(s.begin(), s.end(), ',', '.');
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin) return false;
  while (*end == ' ') ++end;
  if (*end != '\0') return false;
  *value = v;
  return true;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Bytes >= 0x80 shown as \xNN so that messages stay valid text whatever the file's encoding.
std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c >= 0x20 && c < 0x7f) {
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

// The candidate (tab, ';', ',', blanks) that splits the lines from the middle of the file on into a
// constant number of fields (at least two) with the most numeric fields (decimal commas allowed);
// ties go to the earlier candidate.
char detect_delimiter(const std::vector<Line>& lines) {
  std::vector<const Line*> tail;
  for (std::size_t i = lines.size() / 2; i < lines.size() && tail.size() < 20; ++i)
    if (!blank(lines[i].text)) tail.push_back(&lines[i]);
  char best = ' ';
  int best_score = -1;
  for (char d : {'\t', ';', ',', ' '}) {
    std::size_t count = 0;
    bool ok = !tail.empty();
    for (const Line* l : tail) {
      const std::size_t c = split_fields(l->text, d).size();
      if (count == 0) count = c;
      if (c != count || c < 2) {
        ok = false;
        break;
      }
    }
    if (!ok) continue;
    int score = 0;
    double v;
    for (const auto& f : split_fields(tail.front()->text, d))
      if (parse_number(f, d != ',', &v)) ++score;
    if (score > best_score) {
      best = d;
      best_score = score;
    }
  }
  return best;
}

// Seconds per unit from a unit token in `text`, 0 when none.
double unit_from_text(const std::string& text) {
  const std::string t = lower(text);
  const std::pair<const char*, double> units[] = {
      {"(ms)", 1e-3},        {"(us)", 1e-6},    {"(\xc2\xb5s)", 1e-6},
      {"(\xce\xbcs)", 1e-6}, {"(\xb5s)", 1e-6}, {"(ns)", 1e-9},
      {"(s)", 1.0},          {"[ms]", 1e-3},    {"[us]", 1e-6},
      {"[ns]", 1e-9},        {"[s]", 1.0},      {"_ms", 1e-3},
      {"_us", 1e-6},         {"_ns", 1e-9},     {"_s", 1.0}};
  for (const auto& [token, factor] : units)
    if (t.find(token) != std::string::npos) return factor;
  return 0.0;
}

double metadata_sample_interval(const std::map<std::string, std::string>& meta) {
  for (const auto& [key, value] : meta) {
    const std::string k = lower(key);
    if (k.find("sample interval") != std::string::npos ||
        k.find("sampling interval") != std::string::npos || k == "dt" || k == "timestep") {
      double v = 0.0;
      if (parse_number(value, false, &v) && v > 0.0) return v;
    }
  }
  return 0.0;
}

std::string line_col(const std::string& source, int line, const std::string& column) {
  return source + ":" + std::to_string(line) + ", column " + column;
}
}  // namespace

GaugeTable parse_gauge_table(const std::string& text, const std::string& source,
                             const TableRequest& request, const TableOptions& options) {
  GaugeTable table;
  table.source = source;
  const std::vector<Line> lines = split_lines(text);
  if (request.columns.empty())
    throw data::InputError(source, 0, "columns", "no channel column requested");
  const char delim = options.delimiter ? options.delimiter : detect_delimiter(lines);

  // A line from the middle of the file (data in any real export) fixes the field count and
  // which fields are numeric.
  int last = static_cast<int>(lines.size()) / 2;
  while (last < static_cast<int>(lines.size()) && blank(lines[static_cast<std::size_t>(last)].text))
    ++last;
  if (last >= static_cast<int>(lines.size())) {
    last = static_cast<int>(lines.size()) - 1;
    while (last >= 0 && blank(lines[static_cast<std::size_t>(last)].text)) --last;
  }
  if (last < 0) throw data::InputError(source, 0, "", "file is empty");
  const auto tail = split_fields(lines[static_cast<std::size_t>(last)].text, delim);
  bool comma = options.decimal == DecimalMark::comma;
  if (options.decimal == DecimalMark::auto_detect && delim != ',') {
    bool has_comma = false, has_point = false;
    for (const auto& f : tail) {
      has_comma |= f.find(',') != std::string::npos;
      has_point |= f.find('.') != std::string::npos;
    }
    comma = has_comma && !has_point;
    if (comma)
      table.warnings.push_back({"decimal_comma", source + ": numbers use a decimal comma"});
  }
  std::vector<std::size_t> numeric_cols;
  for (std::size_t c = 0; c < tail.size(); ++c) {
    double v;
    if (parse_number(tail[c], comma, &v)) numeric_cols.push_back(c);
  }
  if (numeric_cols.empty())
    throw data::InputError(source, lines[static_cast<std::size_t>(last)].number, "",
                           "no numeric column in the last line");
  auto is_data = [&](const Line& l) {
    const auto f = split_fields(l.text, delim);
    if (f.size() < tail.size()) return false;
    double v;
    for (std::size_t c : numeric_cols)
      if (!parse_number(f[c], comma, &v)) return false;
    return true;
  };
  std::size_t start = 0;
  while (start < lines.size() &&
         !(is_data(lines[start]) && (start + 1 >= lines.size() || blank(lines[start + 1].text) ||
                                     is_data(lines[start + 1]))))
    ++start;

  // Metadata: `key<delim>value` or `key: value` lines in the header and beside the data.
  const std::size_t meta_end = std::min(lines.size(), start + 64);
  for (std::size_t i = 0; i < meta_end; ++i) {
    const auto f = split_fields(lines[i].text, delim);
    double v;
    if (f.size() >= 2 && !f[0].empty() && !parse_number(f[0], comma, &v) && !f[1].empty()) {
      table.metadata.emplace(f[0], f[1]);
    } else {
      const auto colon = lines[i].text.find(':');
      if (i < start && colon != std::string::npos && colon > 0) {
        const std::string key = trim(lines[i].text.substr(0, colon));
        const std::string value = trim(lines[i].text.substr(colon + 1));
        if (!key.empty() && !value.empty()) table.metadata.emplace(key, value);
      }
    }
  }

  // Header names: the last header line with the data's field count not made of units only.
  std::vector<std::string> names;
  std::string units_line;
  int names_line = 0;
  for (std::size_t i = start; i-- > 0;) {
    const auto f = split_fields(lines[i].text, delim);
    if (f.size() != tail.size()) continue;
    const bool all_units = std::all_of(f.begin(), f.end(), [](const std::string& s) {
      return s.empty() || (s.front() == '(' && s.back() == ')') ||
             (s.front() == '[' && s.back() == ']');
    });
    if (all_units) {
      if (units_line.empty()) units_line = lines[i].text;
      continue;
    }
    names = f;
    names_line = lines[i].number;
    break;
  }
  auto resolve = [&](const std::string& spec, const std::string& role) -> std::size_t {
    std::size_t index = 0;
    bool is_index = !spec.empty() && std::all_of(spec.begin(), spec.end(), [](char c) {
      return std::isdigit(static_cast<unsigned char>(c));
    });
    if (is_index) {
      index = static_cast<std::size_t>(std::stoul(spec));
      if (index < 1 || index > tail.size())
        throw data::InputError(source, 0, role,
                               "column " + spec + " out of range: the data has " +
                                   std::to_string(tail.size()) + " columns");
      return index - 1;
    }
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t c = 0; c < names.size(); ++c) {
        if (pass == 0 ? names[c] == spec : lower(names[c]) == lower(spec)) return c;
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

  // Data rows.
  table.columns.assign(cols.size(), {});
  std::vector<double> time;
  std::vector<int> line_of;
  auto parse_field = [&](const std::vector<std::string>& f, std::size_t c, const Line& l) {
    if (c >= f.size())
      throw data::InputError(source, l.number, col_name(c),
                             line_col(source, l.number, col_name(c)) +
                                 ": missing value (line has " + std::to_string(f.size()) +
                                 " fields)");
    double v;
    if (!parse_number(f[c], comma, &v))
      throw data::InputError(source, l.number, col_name(c),
                             line_col(source, l.number, col_name(c)) + ": non-numeric value '" +
                                 printable(f[c]) + "'");
    if (!std::isfinite(v))
      throw data::InputError(
          source, l.number, col_name(c),
          line_col(source, l.number, col_name(c)) + ": value is " + printable(f[c]));
    return v;
  };
  // The block ends at the last line shaped like the data; lines after it (another section of
  // the export) are ignored with a warning, malformed lines inside it are errors.
  std::size_t end = lines.size();
  while (end > start && !(split_fields(lines[end - 1].text, delim).size() == tail.size() &&
                          is_data(lines[end - 1])))
    --end;
  std::size_t ignored = 0;
  for (std::size_t i = end; i < lines.size(); ++i) ignored += blank(lines[i].text) ? 0 : 1;
  if (ignored > 0)
    table.warnings.push_back({"trailing_lines_ignored",
                              source + ": " + std::to_string(ignored) + " lines after line " +
                                  std::to_string(end < lines.size() ? lines[end - 1].number : 0) +
                                  " do not have the data's columns and were ignored"});
  for (std::size_t i = start; i < end; ++i) {
    if (blank(lines[i].text)) continue;
    const auto f = split_fields(lines[i].text, delim);
    for (std::size_t k = 0; k < cols.size(); ++k)
      table.columns[k].push_back(parse_field(f, cols[k], lines[i]));
    if (has_time) time.push_back(parse_field(f, time_col, lines[i]));
    line_of.push_back(lines[i].number);
  }

  std::size_t n = table.columns.front().size();
  double t0 = 0.0, dt = 0.0;
  std::string dt_source;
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
    dt_source = "the .raw rows 2-3 (start " + std::to_string(t0) + " s)";
  } else if (has_time) {
    double unit = options.time_unit_s;
    if (unit <= 0.0) {
      unit = time_col < names.size() ? unit_from_text(names[time_col]) : 0.0;
      if (unit <= 0.0 && !units_line.empty())
        unit = unit_from_text(split_fields(units_line, delim)[time_col]);
      if (unit <= 0.0 && start > 0) unit = unit_from_text(lines[start - 1].text);
      if (unit <= 0.0) {
        unit = 1.0;
      } else if (unit != 1.0) {
        table.warnings.push_back(
            {"time_unit_from_header", source + ": time column read in units of " +
                                          std::to_string(unit) + " s, from its header"});
      }
    }
    for (double& t : time) t *= unit;
    std::size_t repeats = 0;
    for (std::size_t k = 1; k < n; ++k) {
      if (time[k] < time[k - 1])
        throw data::InputError(source, line_of[k], col_name(time_col),
                               line_col(source, line_of[k], col_name(time_col)) +
                                   ": time goes backwards (" + std::to_string(time[k]) + " after " +
                                   std::to_string(time[k - 1]) + ")");
      if (time[k] == time[k - 1]) ++repeats;
    }
    if (n < 2) throw data::InputError(source, 0, "", "record too short: fewer than two samples");
    t0 = time.front();
    if (repeats > 0) {
      dt = options.sample_interval_s > 0.0 ? options.sample_interval_s
                                           : metadata_sample_interval(table.metadata);
      dt_source = options.sample_interval_s > 0.0 ? "the given sample interval"
                  : dt > 0.0                      ? "the header's sample interval"
                                                  : "the first and last time and the count";
      if (!(dt > 0.0)) dt = (time.back() - time.front()) / static_cast<double>(n - 1);
      table.warnings.push_back(
          {"coarse_time_column", source + ": time column '" + col_name(time_col) +
                                     "' repeats values (" + std::to_string(repeats) +
                                     " equal neighbours): printed with too few digits; rebuilt a "
                                     "uniform time base with dt = " +
                                     std::to_string(dt) + " s from " + dt_source});
    } else {
      dt = (time.back() - time.front()) / static_cast<double>(n - 1);
      double worst = 0.0;
      for (std::size_t k = 1; k < n; ++k)
        worst = std::max(worst, std::abs(time[k] - time[k - 1] - dt));
      if (worst > 0.01 * dt)
        table.warnings.push_back(
            {"nonuniform_time", source + ": sample spacing varies by up to " +
                                    std::to_string(100.0 * worst / dt) +
                                    " %; a uniform base from the first and last time is used"});
    }
    if (dt > 1e-3 && options.time_unit_s <= 0.0)
      table.warnings.push_back(
          {"time_unit_assumed", source + ": time unit assumed seconds but the sample interval is " +
                                    std::to_string(dt) + " s; give the time unit"});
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
    for (double extreme : {*mx, *mn}) {
      std::size_t run = 0, best = 0, at = 0;
      for (std::size_t k = 0; k < n; ++k) {
        run = x[k] == extreme ? run + 1 : 0;
        if (run > best) {
          best = run;
          at = k + 1 - run;
        }
      }
      if (*mx == *mn) break;
      if (best >= static_cast<std::size_t>(std::max(options.clip_run, 2))) {
        table.warnings.push_back(
            {"clipped_channel", line_col(source, line_of[at], table.column_names[c]) + ": " +
                                    std::to_string(best) + " consecutive samples pinned at " +
                                    std::to_string(extreme) +
                                    ": the channel is clipped or saturated there"});
        break;
      }
    }
  }
  return table;
}

GaugeTable read_gauge_table(const std::filesystem::path& path, const TableRequest& request,
                            const TableOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw data::InputError(path.string(), 0, "", "cannot open gauge record " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return parse_gauge_table(s.str(), path.string(), request, options);
}

double strain_per_volt(const data::GaugeCircuit& circuit, const std::string& what) {
  if (circuit.strain_per_volt > 0.0) return circuit.strain_per_volt;
  const double bridge = circuit.bridge == data::BridgeType::quarter ? 4.0
                        : circuit.bridge == data::BridgeType::half  ? 2.0
                                                                    : 1.0;
  if (!(circuit.gauge_factor > 0.0 && circuit.excitation_V > 0.0 && circuit.amplifier_gain > 0.0))
    throw data::InputError("", 0, what,
                           what +
                               ": volts to strain needs strain_per_volt, or gauge factor, "
                               "excitation and gain > 0");
  return bridge / (circuit.gauge_factor * circuit.excitation_V * circuit.amplifier_gain);
}

std::vector<double> average_channels(const std::vector<std::vector<double>>& channels) {
  if (channels.empty()) return {};
  std::vector<double> out(channels.front().size(), 0.0);
  for (const auto& c : channels)
    for (std::size_t k = 0; k < out.size() && k < c.size(); ++k) out[k] += c[k];
  for (double& v : out) v /= static_cast<double>(channels.size());
  return out;
}

}  // namespace kolsky::bar
