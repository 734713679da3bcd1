#include "toml_reader.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "kolsky/data/error.h"

namespace kolsky::data::detail {
namespace {

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string format_number(double v) {
  std::ostringstream out;
  out.precision(12);
  out << v;
  return out.str();
}

}  // namespace

TomlReader::TomlReader(const toml::table& table, std::string prefix, std::string fallback_file,
                       std::vector<ResolvedValue>* resolved)
    : table_(table),
      prefix_(std::move(prefix)),
      fallback_file_(std::move(fallback_file)),
      resolved_(resolved) {
  known_.insert("assumed");
  if (const toml::node* node = table_.get("assumed")) {
    const toml::array* list = node->as_array();
    if (list == nullptr) fail_at(*node, "assumed", "must be an array of key names");
    for (const auto& item : *list) {
      const auto name = item.value<std::string>();
      if (!name) fail_at(item, "assumed", "must list key names as strings");
      assumed_.insert(*name);
    }
  }
}

std::string TomlReader::full_key(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

std::string TomlReader::file() const {
  const auto& path = table_.source().path;
  return path ? *path : fallback_file_;
}

int TomlReader::line() const { return static_cast<int>(table_.source().begin.line); }

void TomlReader::fail_at(const toml::node& node, const std::string& key,
                         const std::string& what) const {
  const auto& path = node.source().path;
  throw InputError(path ? *path : file(), static_cast<int>(node.source().begin.line), full_key(key),
                   what);
}

void TomlReader::fail(const std::string& key, const std::string& what) const {
  if (const toml::node* node = table_.get(key)) fail_at(*node, key, what);
  // A missing key is often a typo of one that is present: name it, with its line.
  for (const auto& [present, node] : table_) {
    const std::string name(present.str());
    if (known_.count(name) == 0 && edit_distance(name, key) <= 2) {
      const auto& path = present.source().path;
      throw InputError(path ? *path : file(), static_cast<int>(present.source().begin.line),
                       full_key(name),
                       "unknown key (did you mean '" + key + "'?); " + key + " is " + what);
    }
  }
  throw InputError(file(), line(), full_key(key), what);
}

void TomlReader::fail_here(const std::string& what) const {
  throw InputError(file(), line(), prefix_, what);
}

bool TomlReader::has(const std::string& key) const { return table_.contains(key); }

const toml::node* TomlReader::find(const std::string& key) {
  known_.insert(key);
  return table_.get(key);
}

void TomlReader::record(const std::string& key, const toml::node& node,
                        const std::string& file_value, const Unit& unit, double value_si) {
  if (resolved_ == nullptr) return;
  const auto& path = node.source().path;
  resolved_->push_back({full_key(key), file_value, unit.name, value_si, unit.si_name,
                        assumed_.count(key) > 0,
                        (path ? *path : file()) + ":" + std::to_string(node.source().begin.line)});
}

std::optional<double> TomlReader::optional_number(const std::string& key, const Unit& unit,
                                                  Bound bound) {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  if (!node->is_number()) fail_at(*node, key, "expected a number, got " + type_name(*node));
  const double value = *node->value<double>();
  if (!std::isfinite(value)) fail_at(*node, key, "must be finite");
  if (bound == Bound::positive && !(value > 0.0)) {
    fail_at(*node, key, "must be positive (got " + format_number(value) + ")");
  }
  if (bound == Bound::non_negative && value < 0.0) {
    fail_at(*node, key, "must not be negative (got " + format_number(value) + ")");
  }
  record(key, *node, format_number(value), unit, value * unit.to_si);
  return value * unit.to_si;
}

double TomlReader::number(const std::string& key, const Unit& unit, Bound bound,
                          std::optional<double> fallback) {
  if (auto v = optional_number(key, unit, bound)) return *v;
  if (!fallback) fail(key, "missing (expected a number in " + unit.name + ")");
  if (resolved_ != nullptr) {
    resolved_->push_back({full_key(key), format_number(*fallback) + " (default)", unit.name,
                          *fallback * unit.to_si, unit.si_name, false, "default"});
  }
  return *fallback * unit.to_si;
}

double TomlReader::number_in(const std::string& key, const Unit& unit, double lo, double hi,
                             bool hi_open, std::optional<double> fallback) {
  const double si = number(key, unit, Bound::any, fallback);
  const double v = si / unit.to_si;
  if (v < lo || v > hi || (hi_open && v == hi)) {
    fail(key, "must lie in [" + format_number(lo) + ", " + format_number(hi) +
                  (hi_open ? ")" : "]") + " (got " + format_number(v) + ")");
  }
  return si;
}

int TomlReader::integer(const std::string& key, int lo, int hi, std::optional<int> fallback) {
  const toml::node* node = find(key);
  if (node == nullptr) {
    if (!fallback) fail(key, "missing (expected an integer)");
    return *fallback;
  }
  if (!node->is_integer()) fail_at(*node, key, "expected an integer, got " + type_name(*node));
  const auto value = *node->value<std::int64_t>();
  if (value < lo || value > hi) {
    fail_at(*node, key,
            "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " +
                std::to_string(value) + ")");
  }
  record(key, *node, std::to_string(value), Unit{"1", 1.0, "1"}, static_cast<double>(value));
  return static_cast<int>(value);
}

std::string TomlReader::text(const std::string& key, std::optional<std::string> fallback) {
  const toml::node* node = find(key);
  if (node == nullptr) {
    if (!fallback) fail(key, "missing (expected a string)");
    return *fallback;
  }
  if (!node->is_string()) fail_at(*node, key, "expected a string, got " + type_name(*node));
  std::string value = *node->value<std::string>();
  record(key, *node, value, Unit{"", 1.0, ""}, std::numeric_limits<double>::quiet_NaN());
  return value;
}

std::string TomlReader::choice(const std::string& key, const std::vector<std::string>& options,
                               std::optional<std::string> fallback) {
  const std::string value = text(key, fallback);
  if (std::find(options.begin(), options.end(), value) == options.end()) {
    std::string list;
    for (const auto& o : options) list += (list.empty() ? "'" : ", '") + o + "'";
    fail(key, "'" + value + "' is not one of " + list);
  }
  return value;
}

std::vector<double> TomlReader::numbers(const std::string& key, const Unit& unit, bool required) {
  const toml::node* node = find(key);
  if (node == nullptr) {
    if (required) fail(key, "missing (expected an array of numbers in " + unit.name + ")");
    return {};
  }
  const toml::array* array = node->as_array();
  if (array == nullptr)
    fail_at(*node, key, "expected an array of numbers, got " + type_name(*node));
  std::vector<double> out;
  std::string shown;
  for (const auto& item : *array) {
    if (!item.is_number()) fail_at(item, key, "expected numbers, found " + type_name(item));
    const double v = *item.value<double>();
    if (!std::isfinite(v)) fail_at(item, key, "must be finite");
    out.push_back(v * unit.to_si);
    if (out.size() <= 6) shown += (shown.empty() ? "" : ", ") + format_number(v);
  }
  if (out.size() > 6) shown += ", ... (" + std::to_string(out.size()) + " values)";
  record(key, *node, "[" + shown + "]", unit,
         out.empty() ? std::numeric_limits<double>::quiet_NaN() : out.front());
  return out;
}

Point2 TomlReader::pair(const std::string& key, const Unit& unit) {
  const std::vector<double> v = numbers(key, unit, true);
  if (v.size() != 2) fail(key, "expected two numbers [x, y], got " + std::to_string(v.size()));
  return {v[0], v[1]};
}

std::vector<Point2> TomlReader::pairs(const std::string& key, const Unit& unit) {
  const toml::node* node = find(key);
  if (node == nullptr) return {};
  const toml::array* array = node->as_array();
  if (array == nullptr) {
    fail_at(*node, key, "expected an array of [x, y] pairs, got " + type_name(*node));
  }
  std::vector<Point2> out;
  std::string shown;
  for (const auto& item : *array) {
    const toml::array* xy = item.as_array();
    if (xy == nullptr || xy->size() != 2 || !(*xy)[0].is_number() || !(*xy)[1].is_number()) {
      fail_at(item, key, "expected [x, y] pairs of numbers, found " + type_name(item));
    }
    const double x = *(*xy)[0].value<double>(), y = *(*xy)[1].value<double>();
    if (!std::isfinite(x) || !std::isfinite(y)) fail_at(item, key, "must be finite");
    out.push_back({x * unit.to_si, y * unit.to_si});
    if (out.size() <= 4) {
      shown +=
          (shown.empty() ? "" : ", ") + ("[" + format_number(x) + ", " + format_number(y) + "]");
    }
  }
  if (out.size() > 4) shown += ", ... (" + std::to_string(out.size()) + " points)";
  record(key, *node, "[" + shown + "]", unit,
         out.empty() ? std::numeric_limits<double>::quiet_NaN() : out.front().x);
  return out;
}

TomlReader TomlReader::table(const std::string& key) {
  auto t = optional_table(key);
  if (!t) fail(key, "missing table [" + full_key(key) + "]");
  return *t;
}

std::optional<TomlReader> TomlReader::optional_table(const std::string& key) {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  const toml::table* t = node->as_table();
  if (t == nullptr) fail_at(*node, key, "expected a table, got " + type_name(*node));
  return TomlReader(*t, full_key(key), fallback_file_, resolved_);
}

std::vector<TomlReader> TomlReader::table_array(const std::string& key) {
  const toml::node* node = find(key);
  std::vector<TomlReader> out;
  if (node == nullptr) return out;
  const toml::array* array = node->as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    fail_at(*node, key, "expected an array of tables ([[" + full_key(key) + "]])");
  }
  for (std::size_t i = 0; i < array->size(); ++i) {
    out.emplace_back(*array->get(i)->as_table(), full_key(key) + "[" + std::to_string(i) + "]",
                     fallback_file_, resolved_);
  }
  return out;
}

void TomlReader::finish() const {
  for (const auto& [key, node] : table_) {
    const std::string name(key.str());
    if (known_.count(name)) continue;
    std::string hint;
    std::size_t best = 3;
    for (const auto& k : known_) {
      const std::size_t d = edit_distance(name, k);
      if (d < best) {
        best = d;
        hint = " (did you mean '" + k + "'?)";
      }
    }
    const auto& path = key.source().path;
    throw InputError(path ? *path : file(), static_cast<int>(key.source().begin.line),
                     full_key(name), "unknown key" + hint);
  }
  for (const auto& name : assumed_) {
    if (!table_.contains(name)) {
      const toml::node* node = table_.get("assumed");
      fail_at(*node, "assumed", "names key '" + name + "', which this table does not have");
    }
  }
}

}  // namespace kolsky::data::detail
