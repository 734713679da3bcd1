#include "output_checks.h"

#include <cmath>
#include <iostream>
#include <sstream>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"

namespace kolsky::pipelines {

void check_finite_flag(double value, const std::string& flag) {
  if (!std::isfinite(value)) {
    throw data::InputError(
        "", 0, flag,
        "must be a finite number (got " + std::string(std::isnan(value) ? "nan" : "inf") + ")");
  }
}

std::optional<std::string> scenario_change_note(const std::filesystem::path& case_path,
                                                const data::Scenario& scenario,
                                                const std::string& replaced_groups) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(case_path, ec)) return std::nullopt;
  try {
    const data::CaseReader reader(case_path);
    if (!reader.exists("/setup/scenario_toml")) return std::nullopt;
    const std::string old_name =
        reader.has_attribute("/setup", "name") ? reader.attribute_string("/setup", "name") : "";
    const std::string old_toml = reader.read_text("/setup/scenario_toml");
    if (old_name == scenario.name && old_toml == scenario.resolved_toml) return std::nullopt;
    std::vector<std::string> kept;
    for (const char* group : {"/experiment", "/dic", "/simulation", "/calibration"}) {
      const std::string g(group);
      if (replaced_groups.find(g) != std::string::npos) continue;
      if (!reader.list(g).empty()) kept.push_back(g);
    }
    // The same scenario with other values and no other stage's data: nothing to warn about.
    if (old_name == scenario.name && kept.empty()) return std::nullopt;
    std::string keeps;
    for (const auto& k : kept) keeps += (keeps.empty() ? "" : ", ") + k;
    std::ostringstream note;
    note << "kolsky: note: " << case_path.string() << " holds scenario '" << old_name << "'"
         << (old_name == scenario.name ? " (with other values)" : "") << "; this run replaces "
         << replaced_groups << " with scenario '" << scenario.name << "'"
         << (keeps.empty() ? std::string("; no other stage's data is stored")
                           : "; it keeps " + keeps + ", which came from scenario '" + old_name +
                                 "' (rerun those stages, or use another --out)");
    return note.str();
  } catch (const data::CaseFileError&) {
    // The write itself reports a file it cannot use.
  }
  return std::nullopt;
}

void report_scenario_change(const std::filesystem::path& case_path, const data::Scenario& scenario,
                            const std::string& replaced_groups) {
  if (const auto note = scenario_change_note(case_path, scenario, replaced_groups)) {
    std::cerr << *note << "\n";
  }
}

data::CaseWriteOptions case_write_options(bool partial) {
  data::CaseWriteOptions o = data::default_case_write_options();
  o.partial = partial;
  return o;
}

std::optional<std::string> commit_note(const data::CommitResult& result) {
  if (result.message.empty()) return std::nullopt;
  return "kolsky: note: " + result.message;
}

void report_commit(const data::CommitResult& result) {
  if (const auto note = commit_note(result)) std::cerr << *note << "\n";
}

}  // namespace kolsky::pipelines
