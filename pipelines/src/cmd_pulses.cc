// `kolsky pulses`: SHPB gauge analysis, from raw bar signals to specimen stress, strain and
// strain rate (issue 3; docs/pulses.md): the flags of the pulses stage (pulses_stage.h), one
// call, its warnings on stderr and its account on stdout.
#include <iostream>
#include <memory>
#include <stdexcept>

#include "commands.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/pulses_stage.h"

namespace kolsky::pipelines {
namespace {

void run_pulses(PulsesOptions o) {
  o.callbacks.notice = [](const std::string& line) { std::cerr << line << "\n"; };
  o.callbacks.log = [](const std::string& line) { std::cout << line << "\n"; };
  const PulsesSummary r = pulses_stage(o);
  if (r.termination != StageTermination::failed) return;
  // A failed batch: its rows are written, and the command exits 2 naming the folder.
  if (!o.batch_out.empty()) throw data::InputError(o.batch_out, 0, "", r.message);
  throw std::runtime_error(r.message);
}

}  // namespace

void add_pulses_command(CLI::App& app) {
  auto a = std::make_shared<PulsesOptions>();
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
  c->callback([a] { run_pulses(*a); });
}

}  // namespace kolsky::pipelines
