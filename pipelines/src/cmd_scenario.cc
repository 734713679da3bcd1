// `kolsky scenario check FILE` and `kolsky scenario show FILE`.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "kolsky/data/physical_ranges.h"
#include "kolsky/data/scenario.h"

namespace kolsky::pipelines {
namespace {

void check(const std::string& file) {
  const data::Scenario s = data::load_scenario(file);
  for (const auto& w : data::physical_warnings(s)) std::cerr << file << ": warning: " << w << "\n";
  std::size_t assumed = 0;
  for (const auto& r : s.resolved) assumed += r.assumed ? 1 : 0;
  std::cout << file << ": ok (" << s.name << "; " << s.specimen.flaws.size() << " flaws, "
            << s.resolved.size() << " values, " << assumed << " marked assumed)\n";
}

void show(const std::string& file) {
  const data::Scenario s = data::load_scenario(file);
  std::cout << "# " << s.name << "\n";
  if (!s.description.empty()) std::cout << "# " << s.description << "\n";
  std::cout << std::left << std::setw(46) << "key" << std::setw(26) << "value (file unit)"
            << std::setw(24) << "value (SI)"
            << "source\n";
  for (const auto& r : s.resolved) {
    std::ostringstream file_value, si;
    file_value << r.file_value
               << (r.file_unit.empty() || r.file_unit == "1" ? "" : " " + r.file_unit);
    if (std::isnan(r.value_si)) {
      si << "-";
    } else {
      si << std::setprecision(6) << r.value_si << (r.si_unit == "1" ? "" : " " + r.si_unit);
    }
    std::cout << std::setw(46) << r.key << std::setw(26) << file_value.str() << std::setw(24)
              << si.str() << r.source << (r.assumed ? "  [assumed]" : "") << "\n";
  }
}

}  // namespace

void add_scenario_command(CLI::App& app) {
  auto* scenario = app.add_subcommand("scenario", "Check or show a scenario file (TOML)");
  scenario->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  auto* check_cmd = scenario->add_subcommand(
      "check", "Validate a scenario; exits non-zero with file, line and key on the first error");
  check_cmd->add_option("FILE", *file, "Scenario file")->required();
  check_cmd->callback([file] { check(*file); });
  auto* show_cmd = scenario->add_subcommand(
      "show", "Print every resolved value in the file's units and in SI, with its source line");
  show_cmd->add_option("FILE", *file, "Scenario file")->required();
  show_cmd->callback([file] { show(*file); });
}

}  // namespace kolsky::pipelines
