#include "kolsky/pipelines/pulses_stage.h"

#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>

#include "kolsky/bar/case_gauges.h"
#include "kolsky/bar/gauge_record.h"
#include "kolsky/bar/pulse_output.h"
#include "kolsky/bar/sources.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/data/units.h"
#include "pulses_shot.h"

namespace kolsky::pipelines {
namespace detail {
namespace {
using data::units::mm;

void apply_circuit_flags(const PulsesOptions& a, data::GaugeCircuit* g,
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

void check_pulses_options(const PulsesOptions& a) {
  if (!a.batch_out.empty()) {
    if (a.gauges.empty())
      throw data::InputError("", 0, "--gauges", "--batch-out needs --gauges files");
    if (!a.case_in.empty() || !a.out.empty() || !a.csv.empty() || !a.plot.empty())
      throw data::InputError("", 0, "--batch-out",
                             "--batch-out writes DIR/SHOT.h5 and DIR/SHOT.csv for every shot; "
                             "--out, --csv, --plot and --case do not apply");
    for (const auto& spec : a.incident_cols)
      if (spec.find('@') != std::string::npos)
        throw data::InputError("", 0, "--incident-col",
                               "--batch-out: every --gauges file is a shot; 'COL@FILE' does not "
                               "apply");
    for (const auto& spec : a.transmitted_cols)
      if (spec.find('@') != std::string::npos)
        throw data::InputError("", 0, "--transmitted-col",
                               "--batch-out: every --gauges file is a shot; 'COL@FILE' does not "
                               "apply");
    return;
  }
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
}

PulsesShot run_pulses_shot(const PulsesOptions& a) {
  check_pulses_options(a);
  std::vector<bar::Warning> warnings;
  const bool from_case = !a.case_in.empty();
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
    a.callbacks.say("kolsky pulses: warning [" + w.code + "] " + w.message);
  PulsesShot outcome;
  outcome.record_name = record_name;
  if (r.termination != bar::PulseTermination::success) {
    outcome.message = "pulse analysis failed: " + r.message;
    return outcome;
  }
  ch.info.warnings = warnings;
  bar::PulseResult stored = r;
  stored.warnings = warnings;
  if (from_case) {
    bar::write_pulses_group(out_path, stored, *specimen, case_record->group);
  } else {
    bar::write_pulses_case(out_path, ch.info, stored, *specimen);
  }
  if (!a.csv.empty()) bar::write_pulses_csv(a.csv, r.histories);
  outcome.ok = true;
  outcome.case_path = out_path;
  outcome.samples = g.incident.size();
  outcome.sample_interval_s = g.dt_s;
  outcome.units = ch.units;
  outcome.summary = r.summary;
  outcome.warnings = warnings.size();
  if (!a.plot.empty()) bar::write_pulses_svg(a.plot, r, "kolsky pulses: " + record_name);

  const auto& s = r.summary;
  std::ostringstream text;
  text << "kolsky pulses: " << record_name << " (bars and specimen from " << setup_from << ")\n"
       << (ch.units.empty() ? std::string() : "  units: " + ch.units + "\n")
       << "  sign convention: " << bar::sign_convention_text() << "\n"
       << "  test mode: " << (s.mode == bar::TestMode::compression ? "compression" : "tension")
       << "\n"
       << "  wave speed (incident, transmitted): " << fmt(s.wave_speed_incident_m_s) << ", "
       << fmt(s.wave_speed_transmitted_m_s) << " m/s\n"
       << "  windows at the gauges (incident, reflected, transmitted): "
       << fmt(s.incident_start_s * 1e6) << ", " << fmt(s.reflected_start_s * 1e6) << ", "
       << fmt(s.transmitted_start_s * 1e6) << " us; length " << fmt(s.window_s * 1e6) << " us\n"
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
    text << "  Brazilian tensile stress 2P/(pi D t), peak: "
         << fmt(s.peak_brazilian_stress_Pa / 1e6) << " MPa\n";
  text << "  wrote " << out_path
       << (from_case ? " (/experiment/pulses)" : " (/experiment/gauges, /experiment/pulses)")
       << (a.csv.empty() ? "" : ", " + a.csv) << (a.plot.empty() ? "" : ", " + a.plot) << "\n";
  std::istringstream lines(text.str());
  for (std::string line; std::getline(lines, line);) a.callbacks.record(line);
  return outcome;
}

}  // namespace detail

bool PulsesOptions::validate(std::string* error) const {
  try {
    detail::check_pulses_options(*this);
  } catch (const data::InputError& e) {
    *error = e.what();
    return false;
  }
  return true;
}

PulsesSummary pulses_stage(const PulsesOptions& options) {
  if (!options.batch_out.empty()) return detail::run_pulses_batch(options);
  PulsesSummary summary;
  summary.shots.push_back(detail::run_pulses_shot(options));
  const PulsesShot& shot = summary.shots.back();
  summary.termination = shot.ok ? StageTermination::finished : StageTermination::failed;
  summary.message = shot.ok ? "wrote " + shot.case_path.string() : shot.message;
  return summary;
}

}  // namespace kolsky::pipelines
