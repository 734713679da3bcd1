// The channels of a `kolsky pulses` text record: columns by name or position, optionally of the
// N-th --gauges file, with their units from the headers or the unit flags, averaged per bar.
#include <cmath>
#include <sstream>

#include "kolsky/bar/gauge_record.h"
#include "kolsky/data/error.h"
#include "pulses_shot.h"

namespace kolsky::pipelines::detail {
namespace {

std::pair<std::size_t, std::string> split_column(const std::string& spec, std::size_t files) {
  const auto at = spec.rfind('@');
  if (at == std::string::npos) return {0, spec};
  const std::string file = spec.substr(at + 1);
  std::size_t index = 0;
  try {
    index = std::stoul(file);
  } catch (const std::exception&) {
    throw data::InputError("", 0, spec,
                           "column '" + spec + "': '@" + file + "' is not a file number");
  }
  if (index < 1 || index > files)
    throw data::InputError(
        "", 0, spec,
        "column '" + spec + "': there are " + std::to_string(files) + " --gauges files");
  return {index - 1, spec.substr(0, at)};
}

bar::HeaderUnit channel_unit_option(const PulsesOptions& a) {
  if (a.strain_unit != "auto" && a.voltage_unit != "auto")
    throw data::InputError("", 0, "--strain-unit",
                           "give --strain-unit or --voltage-unit, not both");
  if (a.strain_unit != "auto") {
    bar::HeaderUnit u = bar::unit_by_symbol(a.strain_unit == "percent" ? "%" : a.strain_unit);
    u.header = "--strain-unit " + a.strain_unit;
    return u;
  }
  if (a.voltage_unit != "auto") {
    bar::HeaderUnit u = bar::unit_by_symbol(a.voltage_unit);
    u.header = "--voltage-unit " + a.voltage_unit;
    return u;
  }
  return {};
}

// "με = 1e-06 strain, from the header 'incident/με'".
std::string describe_unit(const bar::HeaderUnit& u) {
  if (u.quantity == bar::Quantity::none) return "no unit given";
  std::ostringstream s;
  s << u.symbol;
  const char* si = u.quantity == bar::Quantity::time     ? " s"
                   : u.quantity == bar::Quantity::strain ? " strain"
                                                         : " V";
  if (u.to_si != 1.0 || u.quantity == bar::Quantity::strain) s << " = " << u.to_si << si;
  if (!u.header.empty())
    s << (u.header.rfind("--", 0) == 0 ? ", from " + u.header
                                       : ", from the header '" + u.header + "'");
  return s.str();
}

}  // namespace

Channels read_channels(const PulsesOptions& a, std::vector<bar::Warning>* warnings) {
  bar::TableOptions topt;
  if (a.format == "lanl-raw") topt.layout = bar::TableLayout::lanl_raw;
  if (!a.delimiter.empty())
    topt.delimiter = a.delimiter == "tab" ? '\t' : a.delimiter == "space" ? ' ' : a.delimiter[0];
  topt.decimal = a.decimal == "comma"   ? bar::DecimalMark::comma
                 : a.decimal == "point" ? bar::DecimalMark::point
                                        : bar::DecimalMark::auto_detect;
  if (a.time_unit != "auto")
    topt.time_unit_s = a.time_unit == "s"    ? 1.0
                       : a.time_unit == "ms" ? 1e-3
                       : a.time_unit == "us" ? 1e-6
                                             : 1e-9;
  if (a.sample_interval_us) topt.sample_interval_s = *a.sample_interval_us * 1e-6;
  topt.sheet = a.sheet;
  topt.channel_unit = channel_unit_option(a);
  topt.max_step_ratio = a.max_time_step_ratio;

  std::vector<std::string> inc = a.incident_cols, tra = a.transmitted_cols;
  if (a.format == "lanl-raw") {
    if (inc.empty()) inc = {"3"};
    if (tra.empty()) tra = {"4"};
  }
  if (inc.empty() || tra.empty())
    throw data::InputError("", 0, "--incident-col", "give --incident-col and --transmitted-col");
  const std::size_t files = a.gauges.size();
  // Per file: the requested columns, and where each channel's columns land.
  std::vector<bar::TableRequest> req(files);
  std::vector<std::pair<std::size_t, std::size_t>> inc_at, tra_at;
  for (auto& r : req) r.time_column = a.format == "lanl-raw" ? "" : a.time_col;
  auto place = [&](const std::string& spec, std::vector<std::pair<std::size_t, std::size_t>>* at) {
    const auto [file, col] = split_column(spec, files);
    at->push_back({file, req[file].columns.size()});
    req[file].columns.push_back(col);
  };
  for (const auto& s : inc) place(s, &inc_at);
  for (const auto& s : tra) place(s, &tra_at);
  std::vector<bar::GaugeTable> tables;
  for (std::size_t f = 0; f < files; ++f) {
    if (req[f].columns.empty()) req[f].columns.push_back("1");  // unused file: still checked
    tables.push_back(bar::read_gauge_table(a.gauges[f], req[f], topt));
    for (const auto& w : tables.back().warnings) warnings->push_back(w);
  }
  for (std::size_t f = 1; f < files; ++f) {
    if (tables[f].time_s.size() != tables[0].time_s.size() ||
        std::abs(tables[f].dt_s / tables[0].dt_s - 1.0) > 1e-6)
      throw data::InputError(
          a.gauges[f], 0, "",
          a.gauges[f] + ": sample count or interval differs from " + a.gauges[0]);
    if (std::abs(tables[f].time_s[0] - tables[0].time_s[0]) > 0.5 * tables[0].dt_s)
      warnings->push_back({"time_offset", a.gauges[f] + " starts at a different time than " +
                                              a.gauges[0] + "; samples are aligned by index"});
  }
  Channels c;
  c.start_s = tables[0].time_s.front();
  c.dt_s = tables[0].dt_s;
  c.info.time_s = tables[0].time_s;
  c.units = "time " + (a.format == "lanl-raw" ? std::string("s (the .raw rows 2-3)")
                       : tables[0].time_unit.quantity == bar::Quantity::none
                           ? std::string("s (assumed: no unit in the header)")
                           : describe_unit(tables[0].time_unit));
  if (!tables[0].sheet.empty()) c.units = "sheet '" + tables[0].sheet + "'; " + c.units;
  // Each column in SI (strain, or volts) before averaging; a bar's columns must agree.
  auto gather = [&](const std::vector<std::pair<std::size_t, std::size_t>>& at,
                    const std::string& bar_name, bar::Quantity* quantity) {
    std::vector<std::vector<double>> ch;
    for (std::size_t i = 0; i < at.size(); ++i) {
      const auto [f, k] = at[i];
      const bar::HeaderUnit& u = tables[f].column_units[k];
      if (i > 0 && u.quantity != *quantity)
        throw data::InputError(a.gauges[f], 0, tables[f].column_names[k],
                               "the " + bar_name + " columns hold different quantities (" +
                                   bar::quantity_name(*quantity) + " and " +
                                   bar::quantity_name(u.quantity) + ")");
      *quantity = u.quantity;
      ch.push_back(tables[f].columns[k]);
      if (u.quantity != bar::Quantity::none)
        for (double& v : ch.back()) v *= u.to_si;
      c.info.sources.push_back(a.gauges[f] +
                               (tables[f].sheet.empty() ? "" : " [" + tables[f].sheet + "]") +
                               " : " + tables[f].column_names[k]);
      c.units += "; " + bar_name + ": " + describe_unit(u);
    }
    return bar::average_channels(ch);
  };
  c.info.incident_signal = gather(inc_at, "incident", &c.incident_quantity);
  c.info.transmitted_signal = gather(tra_at, "transmitted", &c.transmitted_quantity);
  if (inc.size() > 1 || tra.size() > 1)
    warnings->push_back(
        {"channels_averaged", "several columns per bar were averaged (opposite-side gauges)"});
  return c;
}

}  // namespace kolsky::pipelines::detail
