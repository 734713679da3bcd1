// `kolsky pulses`: SHPB gauge analysis, from raw bar signals to specimen stress, strain and
// strain rate (issue 3; docs/pulses.md). Reads the records (bar/gauge_record.h), takes the
// bars and specimen from a scenario, a lab's parameter sheet or flags, runs
// bar::analyze_pulses, prints the summary and warnings, and writes the case file, CSV and SVG.
// With --case the record is read back from a case file instead (bar/case_gauges.h): a stored
// record, the synthetic experiment's gauges or a simulation's gauges; bars and specimen come
// from the case file's /setup unless --scenario, --params or flags give them, and only
// /experiment/pulses of that case file is replaced.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.h"
#include "kolsky/bar/case_gauges.h"
#include "kolsky/bar/gauge_record.h"
#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/bar/pulse_output.h"
#include "kolsky/bar/sources.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/data/units.h"
#include "pulses_args.h"

namespace kolsky::pipelines {
namespace detail {
namespace {
using data::units::mm;

// "COL" or "COL@N": column COL (name or 1-based position) of the N-th --gauges file.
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

struct Channels {
  bar::GaugeRecordInfo info;
  double start_s = 0.0, dt_s = 0.0;
  // What the headers (or --strain-unit / --voltage-unit) say the channels hold; none: unknown.
  bar::Quantity incident_quantity = bar::Quantity::none, transmitted_quantity = bar::Quantity::none;
  std::string units;  // printed: "time us (header 'Time (us)'); incident microstrain (...)"
};

bar::HeaderUnit channel_unit_option(const PulsesArgs& a) {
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

Channels read_channels(const PulsesArgs& a, std::vector<bar::Warning>* warnings) {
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

void apply_circuit_flags(const PulsesArgs& a, data::GaugeCircuit* g,
                         const std::optional<double>& side_gain) {
  if (a.strain_per_volt) g->strain_per_volt = *a.strain_per_volt;
  if (a.gauge_factor) {
    g->gauge_factor = *a.gauge_factor;
    g->strain_per_volt = 0.0;
  }
  if (a.excitation_V) {
    g->excitation_V = *a.excitation_V;
    g->strain_per_volt = 0.0;
  }
  if (!a.bridge.empty()) {
    g->bridge = a.bridge == "quarter" ? data::BridgeType::quarter
                : a.bridge == "half"  ? data::BridgeType::half
                                      : data::BridgeType::full;
    g->strain_per_volt = 0.0;
  }
  if (a.gain) g->amplifier_gain = *a.gain;
  if (side_gain) g->amplifier_gain = *side_gain;
  if (a.strain_per_volt) g->strain_per_volt = *a.strain_per_volt;
}

std::string fmt(double v, int precision = 5) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

}  // namespace

ShotOutcome run_pulses_shot(const PulsesArgs& a) {
  std::vector<bar::Warning> warnings;
  const bool from_case = !a.case_in.empty();
  if (from_case && !a.gauges.empty())
    throw data::InputError("", 0, "--case",
                           "give either --gauges (a text record) or --case (a case file's "
                           "record), not both");
  if (!from_case && a.gauges.empty())
    throw data::InputError("", 0, "--gauges", "give at least one --gauges file, or --case");
  if (!from_case && a.out.empty())
    throw data::InputError("", 0, "--out", "give --out CASE.h5 for the results");
  if (from_case && !a.out.empty() &&
      std::filesystem::weakly_canonical(a.out) != std::filesystem::weakly_canonical(a.case_in))
    throw data::InputError("", 0, "--out",
                           "--case " + a.case_in +
                               " writes /experiment/pulses into that case "
                               "file; --out " +
                               a.out + " names another one");
  if (from_case && a.signal == "volts")
    throw data::InputError("", 0, "--signal",
                           "records in a case file are strains; --signal volts does not apply");
  const std::string out_path = from_case ? a.case_in : a.out;
  // Outputs are checked before the analysis; none may name an input (a gauge record, the
  // scenario, the parameter file, or the case file read).
  {
    std::vector<data::NamedInput> inputs;
    for (const auto& g : a.gauges) inputs.push_back({g, "the gauge file"});
    inputs.push_back({a.scenario, "the scenario"});
    inputs.push_back({a.params, "the parameter file"});
    data::check_output_path(out_path, from_case ? "--case" : "--out");
    if (!from_case) data::check_not_an_input(out_path, "--out", inputs);
    inputs.push_back({out_path, "the case file"});
    for (const auto& [path, flag] : {std::pair{a.csv, "--csv"}, std::pair{a.plot, "--plot"}}) {
      if (path.empty()) continue;
      data::check_output_path(path, flag);
      data::check_not_an_input(path, flag, inputs);
    }
  }
  std::optional<bar::CaseGaugeRecord> case_record;
  std::unique_ptr<data::CaseReader> reader;
  if (from_case) {
    const bar::CaseGaugeSource source =
        bar::parse_case_gauge_source(a.gauges_from, "--gauges-from");
    reader = std::make_unique<data::CaseReader>(a.case_in);
    case_record = bar::read_case_gauges(*reader, source);
  }
  const std::string record_name =
      from_case ? a.case_in + ":" + case_record->group : a.gauges.front();
  data::BarSetup bars;
  std::optional<bar::SpecimenSection> specimen;
  std::optional<bar::Polarity> polarity;
  bool have_bars = false, have_circuit = false;
  std::string setup_from = "flags";
  const bool bars_by_flags = a.bar_diameter_mm && a.bar_modulus_GPa && a.bar_density &&
                             a.gauge_incident_mm && a.gauge_transmitted_mm &&
                             a.specimen_diameter_mm && a.specimen_length_mm;
  std::optional<data::Scenario> scenario;
  if (!a.scenario.empty()) {
    scenario = data::load_scenario(a.scenario);
    setup_from = a.scenario;
  } else if (from_case && a.params.empty() &&
             (reader->exists("/setup/scenario_toml") || !bars_by_flags)) {
    scenario = data::read_setup(*reader);  // CaseFileError naming the file when absent
    setup_from = a.case_in + ":/setup";
  }
  if (scenario) {
    bars = scenario->bars;
    specimen = bar::specimen_section(scenario->specimen);
    have_bars = true;
    have_circuit =
        bars.incident.gauge.strain_per_volt > 0.0 || bars.incident.gauge.excitation_V > 0.0;
  }
  reader.reset();  // closed before the case file is rewritten
  std::string params = a.params;
  std::string params_format = a.params_format;
  if (params.empty() && a.format == "lanl-raw") {
    params = a.gauges.front();
    params_format = "lanl";
  }
  if (!params.empty()) {
    const auto sheet = bar::read_key_values(params);
    const bar::SourceSetup src = params_format == "surepulse" ? bar::surepulse_setup(sheet, params)
                                                              : bar::lanl_setup(sheet, params);
    for (const auto& w : src.warnings) warnings.push_back(w);
    if (!have_bars) bars = src.bars;
    if (!specimen && src.specimen) specimen = src.specimen;
    polarity = src.polarity;
    have_bars = true;
    have_circuit = true;
    setup_from = params;
  }
  for (data::Bar* b : {&bars.incident, &bars.transmitted}) {
    if (a.bar_diameter_mm) b->diameter_m = *a.bar_diameter_mm * mm;
    if (a.bar_modulus_GPa) b->youngs_modulus_Pa = *a.bar_modulus_GPa * data::units::GPa;
    if (a.bar_density) b->density_kg_m3 = *a.bar_density;
    if (a.bar_poisson) b->poisson_ratio = *a.bar_poisson;
  }
  if (!have_bars && !a.bar_poisson)
    bars.incident.poisson_ratio = bars.transmitted.poisson_ratio = 0.3;
  if (a.gauge_incident_mm) bars.incident.gauge_distance_m = *a.gauge_incident_mm * mm;
  if (a.gauge_transmitted_mm) bars.transmitted.gauge_distance_m = *a.gauge_transmitted_mm * mm;
  apply_circuit_flags(a, &bars.incident.gauge, a.gain_incident);
  apply_circuit_flags(a, &bars.transmitted.gauge, a.gain_transmitted);
  if (a.strain_per_volt || a.gauge_factor || a.excitation_V) have_circuit = true;
  if (a.specimen_diameter_mm && a.specimen_length_mm)
    specimen = bar::cylinder_section(*a.specimen_diameter_mm * mm, *a.specimen_length_mm * mm);
  else if (a.specimen_diameter_mm || a.specimen_length_mm)
    throw data::InputError("", 0, "--specimen-diameter-mm",
                           "give both --specimen-diameter-mm and --specimen-length-mm");
  for (const auto* b : {&bars.incident, &bars.transmitted}) {
    if (!(b->diameter_m > 0.0))
      throw data::InputError("", 0, "--bar-diameter-mm",
                             "bar diameter missing (scenario, --params or --bar-diameter-mm)");
    if (!(b->youngs_modulus_Pa > 0.0))
      throw data::InputError("", 0, "--bar-modulus-GPa",
                             "bar modulus missing (scenario, --params or --bar-modulus-GPa)");
    if (!(b->density_kg_m3 > 0.0))
      throw data::InputError("", 0, "--bar-density-kg_m3",
                             "bar density missing (scenario, --params or --bar-density-kg_m3)");
    if (!(b->gauge_distance_m > 0.0))
      throw data::InputError("", 0, "--gauge-incident-mm",
                             "gauge distances missing (scenario, --params or --gauge-incident-mm / "
                             "--gauge-transmitted-mm)");
  }
  if (!specimen)
    throw data::InputError(
        "", 0, "--specimen-diameter-mm",
        "specimen missing (scenario, --params or --specimen-diameter-mm and --specimen-length-mm)");

  Channels ch;
  if (from_case) {
    ch.info = case_record->info;
    ch.start_s = case_record->strains.start_s;
    ch.dt_s = case_record->strains.dt_s;
  } else {
    ch = read_channels(a, &warnings);
  }
  // Units in the headers decide what the record holds; --signal may confirm, not contradict.
  bool volts = !from_case && (a.signal == "volts" || (a.signal == "auto" && have_circuit));
  if (!from_case && (ch.incident_quantity != bar::Quantity::none ||
                     ch.transmitted_quantity != bar::Quantity::none)) {
    if (ch.incident_quantity != ch.transmitted_quantity)
      throw data::InputError(
          a.gauges.front(), 0, "",
          std::string("the incident channel holds ") + bar::quantity_name(ch.incident_quantity) +
              " and the transmitted one " + bar::quantity_name(ch.transmitted_quantity) + " (" +
              ch.units + "); give --strain-unit or --voltage-unit");
    const bool header_volts = ch.incident_quantity == bar::Quantity::voltage;
    if ((a.signal == "volts" && !header_volts) || (a.signal == "strain" && header_volts))
      throw data::InputError(
          a.gauges.front(), 0, "--signal",
          "--signal " + a.signal + " contradicts the units read (" + ch.units + ")");
    volts = header_volts;
  }
  ch.info.signal_unit = volts ? "V" : "1";
  if (volts) {
    ch.info.incident_strain_per_unit = bar::strain_per_volt(bars.incident.gauge, "incident gauge");
    ch.info.transmitted_strain_per_unit =
        bar::strain_per_volt(bars.transmitted.gauge, "transmitted gauge");
  }
  bar::GaugeStrains g;
  g.start_s = ch.start_s;
  g.dt_s = ch.dt_s;
  for (double v : ch.info.incident_signal)
    g.incident.push_back(v * ch.info.incident_strain_per_unit);
  for (double v : ch.info.transmitted_signal)
    g.transmitted.push_back(v * ch.info.transmitted_strain_per_unit);

  bar::PulseOptions opt;
  if (!a.polarity.empty()) {
    opt.polarity = a.polarity == "compression" ? bar::Polarity::compression
                   : a.polarity == "tension"   ? bar::Polarity::tension
                                               : bar::Polarity::auto_detect;
  } else if (polarity) {
    opt.polarity = *polarity;
    warnings.push_back({"polarity_from_sheet",
                        std::string("test mode ") +
                            (*polarity == bar::Polarity::compression ? "compression" : "tension") +
                            " taken from " + params + " (override with --polarity)"});
  }
  if (a.lowpass_kHz) opt.lowpass_cutoff_Hz = *a.lowpass_kHz * 1e3;
  opt.dispersion_correction = a.dispersion || a.dispersion_amplitude;
  opt.dispersion_amplitude = a.dispersion_amplitude;
  opt.wave_speed = a.wave_speed == "measured" ? bar::WaveSpeedSource::incident_reflected_delay
                                              : bar::WaveSpeedSource::modulus_density;
  if (a.incident_start_us) opt.windows.incident_start_s = *a.incident_start_us * 1e-6;
  if (a.reflected_start_us) opt.windows.reflected_start_s = *a.reflected_start_us * 1e-6;
  if (a.transmitted_start_us) opt.windows.transmitted_start_s = *a.transmitted_start_us * 1e-6;
  if (a.window_us) opt.windows.duration_s = *a.window_us * 1e-6;
  std::string error;
  if (!opt.validate(&error)) throw data::InputError("", 0, "options", error);

  const bar::PulseResult r = bar::analyze_pulses(bars, *specimen, g, opt);
  for (const auto& w : r.warnings) warnings.push_back(w);
  for (const auto& w : warnings)
    std::cerr << "kolsky pulses: warning [" << w.code << "] " << w.message << "\n";
  if (r.termination != bar::PulseTermination::success)
    throw std::runtime_error("pulse analysis failed: " + r.message);
  ch.info.warnings = warnings;
  bar::PulseResult stored = r;
  stored.warnings = warnings;
  if (from_case) {
    bar::write_pulses_group(out_path, stored, *specimen, case_record->group);
  } else {
    bar::write_pulses_case(out_path, ch.info, stored, *specimen);
  }
  if (!a.csv.empty()) bar::write_pulses_csv(a.csv, r.histories);
  ShotOutcome outcome;
  outcome.record_name = record_name;
  outcome.samples = g.incident.size();
  outcome.sample_interval_s = g.dt_s;
  outcome.units = ch.units;
  outcome.summary = r.summary;
  outcome.warnings = warnings.size();
  if (!a.plot.empty()) bar::write_pulses_svg(a.plot, r, "kolsky pulses: " + record_name);

  const auto& s = r.summary;
  std::cout << "kolsky pulses: " << record_name << " (bars and specimen from " << setup_from
            << ")\n"
            << (ch.units.empty() ? std::string() : "  units: " + ch.units + "\n")
            << "  sign convention: " << bar::sign_convention_text() << "\n"
            << "  test mode: " << (s.mode == bar::TestMode::compression ? "compression" : "tension")
            << "\n"
            << "  wave speed (incident, transmitted): " << fmt(s.wave_speed_incident_m_s) << ", "
            << fmt(s.wave_speed_transmitted_m_s) << " m/s\n"
            << "  windows at the gauges (incident, reflected, transmitted): "
            << fmt(s.incident_start_s * 1e6) << ", " << fmt(s.reflected_start_s * 1e6) << ", "
            << fmt(s.transmitted_start_s * 1e6) << " us; length " << fmt(s.window_s * 1e6)
            << " us\n"
            << "  low-pass: "
            << (s.lowpass ? fmt(s.lowpass_cutoff_Hz / 1e3) + " kHz (zero phase)" : "none")
            << "; dispersion correction: "
            << (!s.dispersion_corrected            ? "none"
                : s.dispersion_amplitude_corrected ? "Pochhammer-Chree, phase and amplitude"
                                                   : "Pochhammer-Chree, phase only")
            << "\n"
            << "  peak stress (3-wave): " << fmt(s.peak_stress_Pa / 1e6) << " MPa at strain "
            << fmt(s.strain_at_peak) << ", t = " << fmt(s.time_at_peak_s * 1e6) << " us\n"
            << "  mean strain rate (loading window): " << fmt(s.mean_strain_rate_per_s) << " 1/s\n"
            << "  mean |equilibrium ratio| (|F_avg| > half max): " << fmt(s.mean_abs_equilibrium, 3)
            << "\n";
  if (!r.histories.brazilian_stress_Pa.empty())
    std::cout << "  Brazilian tensile stress 2P/(pi D t), peak: "
              << fmt(s.peak_brazilian_stress_Pa / 1e6) << " MPa\n";
  std::cout << "  wrote " << out_path
            << (from_case ? " (/experiment/pulses)" : " (/experiment/gauges, /experiment/pulses)")
            << (a.csv.empty() ? "" : ", " + a.csv) << (a.plot.empty() ? "" : ", " + a.plot) << "\n";
  return outcome;
}

}  // namespace detail

void add_pulses_command(CLI::App& app) {
  using detail::PulsesArgs;
  auto a = std::make_shared<PulsesArgs>();
  auto* c = app.add_subcommand(
      "pulses",
      "SHPB gauge analysis: bar gauge records -> specimen stress, strain, strain rate "
      "(Eqs. 11-13; compression positive)");
  c->add_option("--scenario", a->scenario, "Scenario file (TOML): bars, gauges and specimen");
  c->add_option("--gauges", a->gauges,
                "Gauge record(s): CSV / text export or .xls / .xlsx workbook; repeat for one "
                "file per channel (with --batch-out: one file per shot)");
  c->add_option("--case", a->case_in,
                "Read the record from this case file instead of --gauges, and write "
                "/experiment/pulses into it (bars and specimen from its /setup by default)");
  c->add_option("--gauges-from", a->gauges_from,
                "With --case: experiment (/experiment/gauges), synthetic (/experiment/synthetic) "
                "or simulation (/simulation/gauges)")
      ->check(CLI::IsMember({"experiment", "synthetic", "simulation"}));
  c->add_option("--format", a->format, "Record layout")
      ->check(CLI::IsMember({"generic", "lanl-raw"}));
  c->add_option("--params", a->params,
                "Parameter sheet of the lab's tool (bars, gauges, specimen)");
  c->add_option("--params-format", a->params_format, "Parameter sheet kind")
      ->check(CLI::IsMember({"lanl", "surepulse"}));
  c->add_option("--out", a->out,
                "Case file (HDF5) to write /experiment/gauges and /experiment/pulses into "
                "(required with --gauges)");
  c->add_option("--csv", a->csv, "CSV of the histories (contract column names)");
  c->add_option("--plot", a->plot, "SVG plot of the pulses and the stress-strain curve");
  c->add_option("--time-col", a->time_col,
                "Time column: header name or 1-based position (none: --sample-interval-us)");
  c->add_option("--incident-col", a->incident_cols,
                "Incident-bar gauge column(s), NAME or POSITION, optionally @FILE (1-based); "
                "several are averaged");
  c->add_option("--transmitted-col", a->transmitted_cols,
                "Transmitted-bar gauge column(s), as --incident-col");
  c->add_option("--time-unit", a->time_unit,
                "Unit of the time column, overriding its header (auto: from its header)")
      ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}));
  c->add_option("--sample-interval-us", a->sample_interval_us,
                "Sample interval, us (no time column, or to rebuild a coarse one)");
  c->add_option("--delimiter", a->delimiter,
                "Field delimiter: tab, space, ',' or ';' (default: detected)");
  c->add_option("--decimal", a->decimal, "Decimal mark")
      ->check(CLI::IsMember({"auto", "point", "comma"}));
  c->add_option("--signal", a->signal,
                "Values in the record: volts or strain (auto: volts when a conversion is known)")
      ->check(CLI::IsMember({"auto", "volts", "strain"}));
  c->add_option("--strain-per-volt", a->strain_per_volt,
                "Calibration factor, strain per volt (both gauges)");
  c->add_option("--gauge-factor", a->gauge_factor, "Gauge factor (both gauges)");
  c->add_option("--bridge", a->bridge, "Bridge type")
      ->check(CLI::IsMember({"quarter", "half", "full"}));
  c->add_option("--excitation-V", a->excitation_V, "Bridge excitation voltage, V");
  c->add_option("--gain", a->gain, "Amplifier gain (both gauges)");
  c->add_option("--gain-incident", a->gain_incident, "Amplifier gain of the incident gauge");
  c->add_option("--gain-transmitted", a->gain_transmitted,
                "Amplifier gain of the transmitted gauge");
  c->add_option("--bar-diameter-mm", a->bar_diameter_mm, "Bar diameter, mm (both bars)");
  c->add_option("--bar-modulus-GPa", a->bar_modulus_GPa, "Bar Young's modulus, GPa");
  c->add_option("--bar-density-kg_m3", a->bar_density, "Bar density, kg/m3");
  c->add_option("--bar-poisson", a->bar_poisson,
                "Bar Poisson ratio (dispersion correction; default 0.3)");
  c->add_option("--gauge-incident-mm", a->gauge_incident_mm,
                "Incident gauge distance from the specimen face, mm");
  c->add_option("--gauge-transmitted-mm", a->gauge_transmitted_mm,
                "Transmitted gauge distance from the specimen face, mm");
  c->add_option("--specimen-diameter-mm", a->specimen_diameter_mm,
                "Cylindrical specimen diameter, mm");
  c->add_option("--specimen-length-mm", a->specimen_length_mm, "Cylindrical specimen length, mm");
  c->add_option("--polarity", a->polarity, "Test mode (auto: from the incident pulse's sign)")
      ->check(CLI::IsMember({"auto", "compression", "tension"}));
  c->add_option("--lowpass-kHz", a->lowpass_kHz, "Zero-phase low-pass cutoff, kHz (default: none)");
  c->add_flag("--dispersion", a->dispersion,
              "Pochhammer-Chree dispersion correction of each pulse (phase)");
  c->add_flag("--dispersion-amplitude", a->dispersion_amplitude,
              "Dispersion correction of phase and amplitude: also the mean-to-surface strain "
              "factor of the first mode (implies --dispersion)");
  c->add_option("--wave-speed", a->wave_speed,
                "Bar wave speed: nominal sqrt(E/rho) or measured from the incident-reflected delay")
      ->check(CLI::IsMember({"nominal", "measured"}));
  c->add_option("--incident-start-us", a->incident_start_us,
                "Manual incident window start at the gauge, us");
  c->add_option("--reflected-start-us", a->reflected_start_us,
                "Manual reflected window start at the gauge, us");
  c->add_option("--transmitted-start-us", a->transmitted_start_us,
                "Manual transmitted window start at the gauge, us");
  c->add_option("--window-us", a->window_us, "Manual window length, us");
  c->add_option("--sheet", a->sheet,
                "Workbook sheet (.xls, .xlsx): NAME or 1-based position (default: the first); "
                "'all' with --batch-out: every sheet is a shot");
  c->add_option("--strain-unit", a->strain_unit,
                "Unit of the channel columns, overriding their headers (auto: from the headers)")
      ->check(CLI::IsMember({"auto", "strain", "microstrain", "percent"}));
  c->add_option("--voltage-unit", a->voltage_unit,
                "Channels hold volts in this unit, overriding their headers")
      ->check(CLI::IsMember({"auto", "V", "mV"}));
  c->add_option("--max-time-step-ratio", a->max_time_step_ratio,
                "Largest step of the time column, as a multiple of its median step, not "
                "refused as a gap (default 1.5)");
  c->add_option("--batch-out", a->batch_out,
                "Batch: each --gauges file (each sheet with --sheet all) is one shot, written to "
                "DIR/SHOT.h5 and DIR/SHOT.csv, with DIR/summary.csv and DIR/summary.md");
  c->callback([a] {
    if (a->batch_out.empty())
      detail::run_pulses_shot(*a);
    else
      detail::run_pulses_batch(*a);
  });
}

}  // namespace kolsky::pipelines
