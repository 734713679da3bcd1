#pragma once
// Internal: a checked view of one TOML table that records every key it is asked for, converts
// unit-suffixed values to SI, and reports unknown keys (typos) with their line.
#include <toml++/toml.h>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "kolsky/data/scenario.h"

namespace kolsky::data::detail {

enum class Bound { any, positive, non_negative };

struct Unit {
  std::string name;  // as in the key suffix, e.g. "mm"; "1" for dimensionless
  double to_si = 1.0;
  std::string si_name;  // e.g. "m"
};

class TomlReader {
 public:
  TomlReader(const toml::table& table, std::string prefix, std::string fallback_file,
             std::vector<ResolvedValue>* resolved);

  double number(const std::string& key, const Unit& unit, Bound bound,
                std::optional<double> fallback = std::nullopt);
  std::optional<double> optional_number(const std::string& key, const Unit& unit, Bound bound);
  // Number in [lo, hi) (hi exclusive when hi_open).
  double number_in(const std::string& key, const Unit& unit, double lo, double hi, bool hi_open,
                   std::optional<double> fallback = std::nullopt);
  int integer(const std::string& key, int lo, int hi, std::optional<int> fallback = std::nullopt);
  std::string text(const std::string& key, std::optional<std::string> fallback = std::nullopt);
  std::string choice(const std::string& key, const std::vector<std::string>& options,
                     std::optional<std::string> fallback = std::nullopt);
  Point2 pair(const std::string& key, const Unit& unit);
  std::vector<double> numbers(const std::string& key, const Unit& unit, bool required);
  // An array of [x, y] pairs (a polyline); empty when the key is absent.
  std::vector<Point2> pairs(const std::string& key, const Unit& unit);

  bool has(const std::string& key) const;
  TomlReader table(const std::string& key);
  std::optional<TomlReader> optional_table(const std::string& key);
  std::vector<TomlReader> table_array(const std::string& key);

  // Throws for any key present in the table but never asked for.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  [[noreturn]] void fail_here(const std::string& what) const;  // about the table itself
  std::string full_key(const std::string& key) const;
  int line() const;
  std::string file() const;

 private:
  const toml::node* find(const std::string& key);
  [[noreturn]] void fail_at(const toml::node& node, const std::string& key,
                            const std::string& what) const;
  void record(const std::string& key, const toml::node& node, const std::string& file_value,
              const Unit& unit, double value_si);

  const toml::table& table_;
  std::string prefix_;
  std::string fallback_file_;
  std::vector<ResolvedValue>* resolved_;
  std::set<std::string> known_;
  std::set<std::string> assumed_;
};

}  // namespace kolsky::data::detail
