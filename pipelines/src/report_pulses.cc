// Report section: the three pulses, stress-strain, strain rate and equilibrium (Eqs. 11-13),
// measured (/experiment/pulses) against simulated (/simulation/gauges put through the same
// analysis, bar/pulse_analysis.h).
#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <string>

#include "kolsky/bar/pulse_analysis.h"
#include "report_builder.h"
#include "report_pulse_curves.h"

namespace kolsky::pipelines::detail {
namespace {

using Curves = PulseCurves;

std::vector<double> scaled(const std::vector<double>& v, double f) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] * f;
  return out;
}

// A stored history the plots can use: 1-D, one value per time sample, not all NaN. Otherwise
// empty, with `why` naming the dataset and what is wrong with it.
std::optional<std::vector<double>> history(const data::CaseReader& r, const std::string& dataset,
                                           std::size_t samples, std::string* why) {
  if (!r.exists(dataset)) {
    *why = dataset + " is missing";
    return std::nullopt;
  }
  const auto dims = r.shape(dataset);
  if (dims.size() != 1) {
    *why = dataset + " is " + std::to_string(dims.size()) + "-D, not one value per sample";
    return std::nullopt;
  }
  auto v = r.read_vector(dataset);
  if (v.size() != samples) {
    *why = dataset + " has " + std::to_string(v.size()) + " samples, time_s " +
           std::to_string(samples);
    return std::nullopt;
  }
  if (std::none_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) {
    *why = dataset + " holds no finite value";
    return std::nullopt;
  }
  return v;
}

}  // namespace

std::optional<Curves> measured_pulse_curves(const data::CaseReader& r, std::string* why) {
  const std::string g = "/experiment/pulses/";
  if (!r.exists(g + "stress_Pa")) {
    *why = "/experiment/pulses: processed gauge pulses (kolsky pulses)";
    return std::nullopt;
  }
  std::string problem;
  const auto time = history(
      r, g + "time_s", r.exists(g + "time_s") ? r.read_vector(g + "time_s").size() : 0, &problem);
  Curves c;
  std::vector<double>* targets[] = {&c.eps_i,  &c.eps_r, &c.eps_t,      &c.stress_MPa,
                                    &c.strain, &c.rate,  &c.equilibrium};
  const char* names[] = {"eps_i",      "eps_r", "eps_t", "stress_Pa", "strain", "strain_rate_per_s",
                         "equilibrium"};
  if (time) {
    c.time_us = scaled(*time, 1e6);
    for (std::size_t k = 0; k < std::size(names) && problem.empty(); ++k) {
      if (auto h = history(r, g + names[k], time->size(), &problem)) *targets[k] = std::move(*h);
    }
  }
  if (!problem.empty()) {
    *why =
        "/experiment/pulses is not usable (" + problem + "); the measured pulses are not plotted";
    return std::nullopt;
  }
  c.stress_MPa = scaled(c.stress_MPa, 1e-6);
  c.peak_stress_Pa = r.attribute_double("/experiment/pulses", "peak_stress_Pa");
  c.strain_at_peak = r.attribute_double("/experiment/pulses", "strain_at_peak");
  c.rate_mean = r.attribute_double("/experiment/pulses", "mean_strain_rate_per_s");
  c.equilibrium_mean = r.attribute_double("/experiment/pulses", "mean_abs_equilibrium");
  return c;
}

std::optional<Curves> simulated_pulse_curves(const data::CaseReader& r, std::string* why) {
  if (!r.exists("/simulation/gauges/incident")) {
    *why = "/simulation/gauges: simulated gauge records (kolsky simulate, or kolsky calibrate)";
    return std::nullopt;
  }
  if (!r.exists("/setup/scenario_toml")) {
    *why = "/setup: needed to analyse the simulated gauges";
    return std::nullopt;
  }
  const data::Scenario s = data::read_setup(r);
  const auto t = r.read_vector("/simulation/gauges/time");
  const auto gi = r.read_vector("/simulation/gauges/incident");
  const auto gt = r.read_vector("/simulation/gauges/transmitted");
  if (t.size() < 4) {
    *why = "/simulation/gauges holds fewer than four samples";
    return std::nullopt;
  }
  // A quiet stretch before the record, as a recorder's pre-trigger, for the baseline step.
  bar::GaugeStrains g;
  g.dt_s = t[1] - t[0];
  const std::size_t pre = 200;
  g.start_s = t.front() - static_cast<double>(pre) * g.dt_s;
  g.incident.assign(pre, 0.0);
  g.transmitted.assign(pre, 0.0);
  g.incident.insert(g.incident.end(), gi.begin(), gi.end());
  g.transmitted.insert(g.transmitted.end(), gt.begin(), gt.end());
  const bar::PulseResult p =
      bar::analyze_pulses(s.bars, bar::specimen_section(s.specimen), g, bar::PulseOptions{});
  if (p.termination != bar::PulseTermination::success) {
    *why = "the simulated gauges could not be analysed: " + p.message;
    return std::nullopt;
  }
  const auto& h = p.histories;
  Curves c;
  c.time_us = scaled(h.time_s, 1e6);
  c.eps_i = h.eps_i;
  c.eps_r = h.eps_r;
  c.eps_t = h.eps_t;
  c.stress_MPa = scaled(h.stress_Pa, 1e-6);
  c.strain = h.strain;
  c.rate = h.strain_rate_per_s;
  c.equilibrium = h.equilibrium;
  c.peak_stress_Pa = p.summary.peak_stress_Pa;
  c.strain_at_peak = p.summary.strain_at_peak;
  c.rate_mean = p.summary.mean_strain_rate_per_s;
  c.equilibrium_mean = p.summary.mean_abs_equilibrium;
  return c;
}

void report_pulses(const data::CaseReader& reader, ReportBuilder& out) {
  out.section("pulses", "Bar pulses, stress and strain (Eqs. 11-13)");
  std::string why_measured, why;
  const auto m = measured_pulse_curves(reader, &why_measured);
  const auto s = simulated_pulse_curves(reader, &why);
  if (!m) out.missing(why_measured);
  if (!s) out.missing(why);
  if (!m && !s) {
    out.paragraph("Neither measured nor simulated pulses are stored.");
    return;
  }
  out.paragraph(std::string("Sign convention: ") + bar::sign_convention_text() +
                " Solid lines: measured; dashed: simulated. Pulses are shifted to the specimen "
                "faces.");
  LinePlot pulses{
      "Pulses at the specimen faces", "time (us)", "bar strain (1)", {}, 640, 400, false, false};
  LinePlot ss{"Stress-strain (3-wave)", "strain (1)", "stress (MPa)", {}, 480, 400, false, false};
  LinePlot rate{"Strain rate", "time (us)", "strain rate (1/s)", {}, 480, 400, false, false};
  LinePlot eq{
      "Stress equilibrium (F1 - F2) / F_avg", "time (us)", "ratio (1)", {}, 480, 400, false, false};
  auto add = [&](const Curves& c, const std::string& who, bool dashed) {
    pulses.series.push_back({who + " incident", c.time_us, c.eps_i, "#1f77b4", dashed, false, {}});
    pulses.series.push_back({who + " reflected", c.time_us, c.eps_r, "#d62728", dashed, false, {}});
    pulses.series.push_back(
        {who + " transmitted", c.time_us, c.eps_t, "#2ca02c", dashed, false, {}});
    ss.series.push_back(
        {who, c.strain, c.stress_MPa, dashed ? "#ff7f0e" : "#1f77b4", dashed, false, {}});
    rate.series.push_back(
        {who, c.time_us, c.rate, dashed ? "#ff7f0e" : "#1f77b4", dashed, false, {}});
    eq.series.push_back(
        {who, c.time_us, c.equilibrium, dashed ? "#ff7f0e" : "#1f77b4", dashed, false, {}});
  };
  if (m) add(*m, "measured", false);
  if (s) add(*s, "simulated", true);
  out.begin_row();
  out.plot("pulses", pulses, "Incident, reflected and transmitted strain at the faces.");
  out.plot("stress_strain", ss, "Specimen stress against strain, 3-wave (Eqs. 11, 12).");
  out.end_row();
  out.begin_row();
  out.plot("strain_rate", rate, "Specimen strain rate (Eq. 13).");
  out.plot("equilibrium", eq, "Front/back force difference over their mean.");
  out.end_row();
  std::vector<std::vector<std::string>> rows;
  auto row = [&](const std::string& name, double mv, double sv, double f, const std::string& unit) {
    rows.push_back({name + " (" + unit + ")", m ? format_number(mv * f) : "-",
                    s ? format_number(sv * f) : "-"});
  };
  row("peak stress", m ? m->peak_stress_Pa : NAN, s ? s->peak_stress_Pa : NAN, 1e-6, "MPa");
  row("strain at peak", m ? m->strain_at_peak : NAN, s ? s->strain_at_peak : NAN, 1.0, "1");
  row("mean strain rate", m ? m->rate_mean : NAN, s ? s->rate_mean : NAN, 1.0, "1/s");
  row("mean |equilibrium ratio|", m ? m->equilibrium_mean : NAN, s ? s->equilibrium_mean : NAN, 1.0,
      "1");
  out.table({"quantity", "measured", "simulated"}, rows);
}

}  // namespace kolsky::pipelines::detail
