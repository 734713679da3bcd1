#include "kolsky/bar/gauge_record.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string_view>

#include "gauge_table.h"
#include "kolsky/bar/worksheet.h"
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

// A whole field as a decimal number (NaN and infinities included: they are refused later, by
// name). Hexadecimal ("0x10", which strtod would read as 16) and fields holding a NUL byte are
// not numbers.
bool parse_number(const std::string& field, bool comma, double* value) {
  if (field.empty() || field.find('\0') != std::string::npos) return false;
  if (field.find_first_of("xXpP") != std::string::npos) return false;
  std::string s = field;
  if (comma) std::replace(s.begin(), s.end(), ',', '.');
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin) return false;
  while (*end == ' ') ++end;
  if (end != begin + s.size()) return false;
  *value = v;
  return true;
}

// The candidate (tab, ';', ',', blanks) that splits the lines from the middle of the file on into
// one number of fields (at least two) for nearly all of them (a stray line, such as a number
// written with a decimal comma in a comma-separated file, is refused later by its line), with
// the most numeric fields (decimal commas allowed); ties go to the earlier candidate.
char detect_delimiter(const std::vector<Line>& lines) {
  std::vector<const Line*> tail;
  for (std::size_t i = lines.size() / 2; i < lines.size() && tail.size() < 20; ++i)
    if (!blank(lines[i].text)) tail.push_back(&lines[i]);
  char best = ' ';
  int best_score = -1;
  for (char d : {'\t', ';', ',', ' '}) {
    std::map<std::size_t, std::size_t> counts;
    for (const Line* l : tail) ++counts[split_fields(l->text, d).size()];
    std::size_t count = 0, agree = 0;
    for (const auto& [c, k] : counts)
      if (k > agree) count = c, agree = k;
    if (tail.empty() || count < 2 || agree * 10 < tail.size() * 8) continue;
    const Line* typical = nullptr;
    for (const Line* l : tail)
      if (split_fields(l->text, d).size() == count) {
        typical = l;
        break;
      }
    int score = 0;
    double v;
    for (const auto& f : split_fields(typical->text, d))
      if (parse_number(f, d != ',', &v)) ++score;
    if (score > best_score) {
      best = d;
      best_score = score;
    }
  }
  return best;
}

// Text as UTF-8: a UTF-8 byte-order mark (Excel's "CSV UTF-8") is dropped; UTF-16 (with a
// byte-order mark, or NUL in every other byte as Windows tools write it without one) is
// converted. Other bytes are passed through undecoded.
std::string as_utf8(const std::string& raw, const std::string& source,
                    std::vector<Warning>* warnings) {
  auto u8 = [](const std::string& s) { return std::string_view(s).substr(0, 3) == "\xEF\xBB\xBF"; };
  if (u8(raw)) return raw.substr(3);
  bool le = raw.size() >= 2 && raw[0] == '\xFF' && raw[1] == '\xFE';
  bool be = raw.size() >= 2 && raw[0] == '\xFE' && raw[1] == '\xFF';
  std::size_t from = 2;
  if (!le && !be && raw.size() >= 8) {
    std::size_t odd_nul = 0, even_nul = 0, n = std::min<std::size_t>(raw.size() & ~1u, 256);
    for (std::size_t i = 0; i < n; i += 2) {
      even_nul += raw[i] == '\0';
      odd_nul += raw[i + 1] == '\0';
    }
    le = odd_nul * 10 >= n / 2 * 9 && even_nul == 0;
    be = even_nul * 10 >= n / 2 * 9 && odd_nul == 0;
    from = 0;
  }
  if (!le && !be) return raw;
  warnings->push_back({"utf16", source + ": UTF-16 text (" + std::string(le ? "LE" : "BE") +
                                    (from ? "" : ", no byte-order mark") + "), read as UTF-8"});
  std::string out;
  out.reserve(raw.size() / 2);
  for (std::size_t i = from; i + 1 < raw.size(); i += 2) {
    auto unit = [&](std::size_t k) {
      const auto lo = static_cast<unsigned char>(raw[k]),
                 hi = static_cast<unsigned char>(raw[k + 1]);
      return le ? static_cast<char32_t>(lo | hi << 8) : static_cast<char32_t>(hi | lo << 8);
    };
    char32_t c = unit(i);
    if (c >= 0xD800 && c < 0xDC00 && i + 3 < raw.size()) {
      const char32_t d = unit(i + 2);
      if (d >= 0xDC00 && d < 0xE000) {
        c = 0x10000 + ((c - 0xD800) << 10) + (d - 0xDC00);
        i += 2;
      }
    }
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
    } else if (c < 0x800) {
      out.push_back(static_cast<char>(0xC0 | c >> 6));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else if (c < 0x10000) {
      out.push_back(static_cast<char>(0xE0 | c >> 12));
      out.push_back(static_cast<char>(0x80 | (c >> 6 & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else {
      out.push_back(static_cast<char>(0xF0 | c >> 18));
      out.push_back(static_cast<char>(0x80 | (c >> 12 & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (c >> 6 & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    }
  }
  if (u8(out)) out.erase(0, 3);
  return out;
}
}  // namespace

bool TableOptions::validate(std::string* error) const {
  if (!(time_unit_s >= 0.0 && std::isfinite(time_unit_s)))
    *error = "time unit must be > 0 seconds (0: from the header)";
  else if (!(sample_interval_s >= 0.0 && std::isfinite(sample_interval_s)))
    *error = "sample interval must be > 0 (0: from the time column)";
  else if (!(max_step_ratio > 1.0 && std::isfinite(max_step_ratio)))
    *error = "max_step_ratio (--max-time-step-ratio) must be a finite number > 1";
  else if (clip_run < 2)
    *error = "clip_run must be at least 2 samples";
  else if (channel_unit.quantity == Quantity::time)
    *error = "a channel unit must be a strain or voltage unit";
  else
    return true;
  return false;
}

GaugeTable parse_gauge_table(const std::string& raw, const std::string& source,
                             const TableRequest& request, const TableOptions& options) {
  std::string why;
  if (!options.validate(&why)) throw data::InputError(source, 0, "options", why);
  std::vector<Warning> warnings;
  const std::string text = as_utf8(raw, source, &warnings);
  const std::vector<Line> lines = split_lines(text);
  const char delim = options.delimiter ? options.delimiter : detect_delimiter(lines);
  if (options.decimal == DecimalMark::comma && delim == ',')
    throw data::InputError(source, 0, "--decimal",
                           "a decimal comma cannot be read in comma-separated lines (give "
                           "--delimiter ';' or tab, or --decimal point)");

  // The decimal mark, from a line in the middle of the file (data in any real export). A comma
  // is a decimal mark only where the delimiter is not a comma.
  std::size_t probe = lines.size() / 2;
  while (probe < lines.size() && blank(lines[probe].text)) ++probe;
  if (probe >= lines.size()) {
    probe = lines.size();
    while (probe > 0 && blank(lines[probe - 1].text)) --probe;
    if (probe == 0) throw data::InputError(source, 0, "", "file is empty");
    --probe;
  }
  bool comma = options.decimal == DecimalMark::comma;
  if (options.decimal == DecimalMark::auto_detect && delim != ',') {
    bool has_comma = false, has_point = false;
    for (const auto& f : split_fields(lines[probe].text, delim)) {
      has_comma |= f.find(',') != std::string::npos;
      has_point |= f.find('.') != std::string::npos;
    }
    comma = has_comma && !has_point;
    if (comma) warnings.push_back({"decimal_comma", source + ": numbers use a decimal comma"});
  }

  Worksheet sheet;
  sheet.source = source;
  std::map<std::string, std::string> metadata;
  for (const Line& l : lines) {
    if (blank(l.text)) continue;
    SheetRow row;
    row.number = l.number;
    for (std::string& f : split_fields(l.text, delim)) {
      Cell c;
      if (parse_number(f, comma, &c.number))
        c.kind = CellKind::number;
      else if (!f.empty())
        c.kind = CellKind::text;
      c.text = std::move(f);
      row.cells.push_back(std::move(c));
    }
    // `key: value` lines (one field) are settings.
    if (row.cells.size() == 1 && l.number <= 400) {
      const auto colon = l.text.find(':');
      if (colon != std::string::npos && colon > 0) {
        const std::string key = trim(l.text.substr(0, colon));
        const std::string value = trim(l.text.substr(colon + 1));
        if (!key.empty() && !value.empty()) metadata.emplace(key, value);
      }
    }
    sheet.rows.push_back(std::move(row));
  }
  return detail::table_from_rows(sheet, request, options, std::move(metadata), std::move(warnings));
}

GaugeTable read_gauge_table(const std::filesystem::path& path, const TableRequest& request,
                            const TableOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw data::InputError(path.string(), 0, "",
                           path.string() + " is a directory; give a gauge record file in it");
  if (workbook_kind(path) != WorkbookKind::none) {
    std::string why;
    if (!options.validate(&why)) throw data::InputError(path.string(), 0, "options", why);
    return detail::table_from_rows(read_worksheet(path, options.sheet), request, options, {}, {});
  }
  if (!options.sheet.empty())
    throw data::InputError(path.string(), 0, "--sheet",
                           "--sheet applies to .xls and .xlsx workbooks; " + path.string() +
                               " is read as a text export");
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
