// Report section: the scenario as resolved (/setup), every value with its unit.
#include <cmath>

#include "report_builder.h"

namespace kolsky::pipelines::detail {

void report_setup(const data::CaseReader& reader, ReportBuilder& out) {
  out.section("setup", "Setup");
  if (!reader.exists("/setup/resolved/key")) {
    out.paragraph("No scenario stored.");
    out.missing(
        "/setup: the scenario (written by every command given --scenario or a scenario file)");
    return;
  }
  out.paragraph("Scenario <b>" + html_escape(reader.attribute_string("/setup", "name")) +
                "</b>. Values marked assumed are not given by the source study or the lab.");
  const auto keys = reader.read_strings("/setup/resolved/key");
  const auto file_values = reader.read_strings("/setup/resolved/file_value");
  const auto file_units = reader.read_strings("/setup/resolved/file_unit");
  const auto si = reader.read_vector("/setup/resolved/value_si");
  const auto si_units = reader.read_strings("/setup/resolved/si_unit");
  const auto assumed = reader.read_int_vector("/setup/resolved/assumed");
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    rows.push_back({keys[i], file_values[i] + (file_units[i].empty() ? "" : " " + file_units[i]),
                    std::isfinite(si[i]) ? format_number(si[i], 6) + " " + si_units[i] : "",
                    assumed[i] != 0 ? "assumed" : ""});
  }
  out.raw("<details><summary>All " + std::to_string(rows.size()) + " scenario values</summary>\n");
  out.table({"key", "value (file unit)", "value (SI)", ""}, rows);
  out.raw("</details>\n");
}

}  // namespace kolsky::pipelines::detail
