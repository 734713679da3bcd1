#include "kolsky/bar/pulse_output.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"

namespace kolsky::bar {
namespace {
std::vector<const std::vector<double>*> csv_data(const PulseHistories& h) {
  std::vector<const std::vector<double>*> d = {&h.time_s,
                                               &h.eps_i,
                                               &h.eps_r,
                                               &h.eps_t,
                                               &h.force_front_N,
                                               &h.force_back_N,
                                               &h.stress_Pa,
                                               &h.strain,
                                               &h.strain_rate_per_s,
                                               &h.equilibrium,
                                               &h.stress_1wave_Pa,
                                               &h.stress_2wave_Pa,
                                               &h.strain_1wave,
                                               &h.strain_rate_1wave_per_s};
  if (!h.brazilian_stress_Pa.empty()) d.push_back(&h.brazilian_stress_Pa);
  return d;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x80)
          out.push_back(c);
        else
          out.push_back('?');
    }
  }
  return out;
}

struct Series {
  const std::vector<double>* x;
  const std::vector<double>* y;
  double x_scale, y_scale;
  std::string colour, label;
};

// "Nice" tick step for a span.
double tick_step(double span) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(4);
  s << (std::abs(v) < 1e-12 ? 0.0 : v);
  return s.str();
}

void panel(std::ostringstream& svg, double left, double top, double width, double height,
           const std::vector<Series>& series, const std::string& x_label,
           const std::string& y_label) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.x->size(); ++k) {
      const double x = (*s.x)[k] * s.x_scale, y = (*s.y)[k] * s.y_scale;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  if (!(x1 > x0)) {
    x0 -= 1;
    x1 += 1;
  }
  if (!(y1 > y0)) {
    y0 -= 1;
    y1 += 1;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * width; };
  auto py = [&](double y) { return top + height - (y - y0) / (y1 - y0) * height; };
  svg << "<rect x='" << left << "' y='" << top << "' width='" << width << "' height='" << height
      << "' fill='none' stroke='black'/>\n";
  const double xs = tick_step(x1 - x0), ys = tick_step(y1 - y0);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1 + 1e-9 * xs; t += xs) {
    svg << "<line x1='" << px(t) << "' y1='" << top + height << "' x2='" << px(t) << "' y2='"
        << top + height + 5 << "' stroke='black'/>";
    svg << "<text x='" << px(t) << "' y='" << top + height + 18
        << "' font-size='11' text-anchor='middle'>" << number(t) << "</text>\n";
  }
  for (double t = std::ceil(y0 / ys) * ys; t <= y1 + 1e-9 * ys; t += ys) {
    svg << "<line x1='" << left - 5 << "' y1='" << py(t) << "' x2='" << left << "' y2='" << py(t)
        << "' stroke='black'/>";
    svg << "<text x='" << left - 8 << "' y='" << py(t) + 4 << "' font-size='11' text-anchor='end'>"
        << number(t) << "</text>\n";
  }
  if (y0 < 0.0 && y1 > 0.0)
    svg << "<line x1='" << left << "' y1='" << py(0) << "' x2='" << left + width << "' y2='"
        << py(0) << "' stroke='#bbbbbb' stroke-dasharray='4,3'/>\n";
  svg << "<text x='" << left + width / 2 << "' y='" << top + height + 36
      << "' font-size='13' text-anchor='middle'>" << xml_escape(x_label) << "</text>\n";
  svg << "<text x='" << left - 55 << "' y='" << top + height / 2
      << "' font-size='13' text-anchor='middle' transform='rotate(-90 " << left - 55 << " "
      << top + height / 2 << ")'>" << xml_escape(y_label) << "</text>\n";
  int legend = 0;
  for (const auto& s : series) {
    const std::size_t n = s.x->size();
    const std::size_t stride = std::max<std::size_t>(1, n / 2000);
    svg << "<polyline fill='none' stroke='" << s.colour << "' stroke-width='1.5' points='";
    for (std::size_t k = 0; k < n; k += stride)
      svg << px((*s.x)[k] * s.x_scale) << "," << py((*s.y)[k] * s.y_scale) << " ";
    svg << "'/>\n";
    svg << "<text x='" << left + 10 << "' y='" << top + 16 + 15 * legend
        << "' font-size='12' fill='" << s.colour << "'>" << xml_escape(s.label) << "</text>\n";
    ++legend;
  }
}
}  // namespace

std::vector<std::string> pulses_csv_columns(const PulseHistories& h) {
  std::vector<std::string> c = {"time_s",
                                "eps_i",
                                "eps_r",
                                "eps_t",
                                "force_front_N",
                                "force_back_N",
                                "stress_Pa",
                                "strain",
                                "strain_rate_per_s",
                                "equilibrium",
                                "stress_1wave_Pa",
                                "stress_2wave_Pa",
                                "strain_1wave",
                                "strain_rate_1wave_per_s"};
  if (!h.brazilian_stress_Pa.empty()) c.push_back("brazilian_stress_Pa");
  return c;
}

void write_pulses_csv(const std::filesystem::path& path, const PulseHistories& h) {
  std::ostringstream out;
  const auto names = pulses_csv_columns(h);
  const auto cols = csv_data(h);
  for (std::size_t c = 0; c < names.size(); ++c) out << (c ? "," : "") << names[c];
  out << "\n";
  out.precision(10);
  for (std::size_t k = 0; k < h.time_s.size(); ++k) {
    for (std::size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << (*cols[c])[k];
    out << "\n";
  }
  data::write_file_atomically(path, out.str());
}

std::string pulses_svg(const PulseResult& r, const std::string& title) {
  const auto& h = r.histories;
  std::ostringstream svg;
  svg << "<?xml version='1.0' encoding='UTF-8'?>\n"
      << "<svg xmlns='http://www.w3.org/2000/svg' width='1100' height='480' "
         "font-family='sans-serif'>\n<rect width='1100' height='480' fill='white'/>\n";
  svg << "<text x='550' y='22' font-size='15' text-anchor='middle'>" << xml_escape(title)
      << "</text>\n";
  svg << "<text x='550' y='470' font-size='11' text-anchor='middle' fill='#555555'>"
      << xml_escape(std::string("Sign convention: ") + sign_convention_text()) << "</text>\n";
  panel(svg, 90, 50, 420, 330,
        {{&h.time_s, &h.eps_i, 1e6, 1e6, "#1f77b4", "eps_i (incident, at face)"},
         {&h.time_s, &h.eps_r, 1e6, 1e6, "#d62728", "eps_r (reflected, at face)"},
         {&h.time_s, &h.eps_t, 1e6, 1e6, "#2ca02c", "eps_t (transmitted, at face)"}},
        "time (us)", "bar strain (microstrain)");
  panel(svg, 640, 50, 420, 330,
        {{&h.strain, &h.stress_Pa, 1.0, 1e-6, "#000000", "3-wave (Eq. 11, 12)"},
         {&h.strain_1wave, &h.stress_1wave_Pa, 1.0, 1e-6, "#ff7f0e", "1-wave (back face)"}},
        "specimen strain", "specimen stress (MPa)");
  svg << "</svg>\n";
  return svg.str();
}

void write_pulses_svg(const std::filesystem::path& path, const PulseResult& r,
                      const std::string& title) {
  data::write_file_atomically(path, pulses_svg(r, title));
}

namespace {
std::vector<std::string> warning_lines(const std::vector<Warning>& w) {
  std::vector<std::string> out;
  for (const auto& x : w) out.push_back(x.code + ": " + x.message);
  return out;
}
}  // namespace

void write_pulses_case(const std::filesystem::path& case_path, const GaugeRecordInfo& g,
                       const PulseResult& r, const SpecimenSection& specimen) {
  // The record and its analysis land together (one transaction).
  data::CaseTransaction transaction(case_path);
  write_gauges_group(transaction, g);
  write_pulses_group(transaction, r, specimen, "/experiment/gauges");
  transaction.commit();
}

void write_gauges_group(const std::filesystem::path& case_path, const GaugeRecordInfo& g) {
  data::CaseTransaction transaction(case_path);
  write_gauges_group(transaction, g);
  transaction.commit();
}

void write_pulses_group(const std::filesystem::path& case_path, const PulseResult& r,
                        const SpecimenSection& specimen, const std::string& gauges_group) {
  data::CaseTransaction transaction(case_path);
  write_pulses_group(transaction, r, specimen, gauges_group);
  transaction.commit();
}

void write_gauges_group(data::CaseTransaction& transaction, const GaugeRecordInfo& g) {
  transaction.replace("/experiment/gauges", [&](data::GroupWriter& w) {
    w.write("time_s", g.time_s, "s");
    w.write("incident_signal", g.incident_signal, g.signal_unit);
    w.write("transmitted_signal", g.transmitted_signal, g.signal_unit);
    std::vector<double> si(g.incident_signal.size()), st(g.transmitted_signal.size());
    for (std::size_t k = 0; k < si.size(); ++k)
      si[k] = g.incident_signal[k] * g.incident_strain_per_unit;
    for (std::size_t k = 0; k < st.size(); ++k)
      st[k] = g.transmitted_signal[k] * g.transmitted_strain_per_unit;
    w.write("incident_strain", si, "1");
    w.write("transmitted_strain", st, "1");
    w.set_attribute("incident_strain_per_unit", g.incident_strain_per_unit);
    w.set_attribute("transmitted_strain_per_unit", g.transmitted_strain_per_unit);
    w.set_attribute("strain_sense", std::string("gauge sense: tension positive, before polarity"));
    w.write_strings("sources", g.sources);
    w.write_strings("warnings", warning_lines(g.warnings));
  });
}

void write_pulses_group(data::CaseTransaction& transaction, const PulseResult& r,
                        const SpecimenSection& specimen, const std::string& gauges_group) {
  // The writer runs at commit(), after this returns: `gauges_group` may be a temporary (a
  // string literal at the call), so it is copied; `r` and `specimen` are the caller's.
  transaction.replace("/experiment/pulses", [&, gauges_group](data::GroupWriter& w) {
    const auto& h = r.histories;
    const auto names = pulses_csv_columns(h);
    const auto cols = csv_data(h);
    for (std::size_t c = 0; c < names.size(); ++c) {
      const std::string& n = names[c];
      const std::string unit = n == "time_s"                          ? "s"
                               : n.find("_Pa") != std::string::npos   ? "Pa"
                               : n.find("_N") != std::string::npos    ? "N"
                               : n.find("per_s") != std::string::npos ? "1/s"
                                                                      : "1";
      w.write(n, *cols[c], unit);
    }
    const auto& s = r.summary;
    w.set_attribute("sign_convention", std::string(sign_convention_text()));
    w.set_attribute("test_mode",
                    std::string(s.mode == TestMode::compression ? "compression" : "tension"));
    w.set_attribute(
        "termination",
        std::string(r.termination == PulseTermination::success ? "success" : "failure"));
    w.set_attribute("message", r.message);
    w.set_attribute("peak_stress_Pa", s.peak_stress_Pa);
    w.set_attribute("strain_at_peak", s.strain_at_peak);
    w.set_attribute("time_at_peak_s", s.time_at_peak_s);
    w.set_attribute("mean_strain_rate_per_s", s.mean_strain_rate_per_s);
    w.set_attribute("loading_start_s", s.loading_start_s);
    w.set_attribute("mean_abs_equilibrium", s.mean_abs_equilibrium);
    w.set_attribute("peak_brazilian_stress_Pa", s.peak_brazilian_stress_Pa);
    w.set_attribute("wave_speed_incident_m_s", s.wave_speed_incident_m_s);
    w.set_attribute("wave_speed_transmitted_m_s", s.wave_speed_transmitted_m_s);
    w.set_attribute("incident_start_s", s.incident_start_s);
    w.set_attribute("reflected_start_s", s.reflected_start_s);
    w.set_attribute("transmitted_start_s", s.transmitted_start_s);
    w.set_attribute("window_s", s.window_s);
    w.set_attribute("baseline_incident", s.baseline_incident);
    w.set_attribute("baseline_transmitted", s.baseline_transmitted);
    w.set_attribute("lowpass_cutoff_Hz", s.lowpass ? s.lowpass_cutoff_Hz : 0.0);
    w.set_attribute(
        "lowpass",
        std::string(s.lowpass ? "zero-phase Butterworth, 2nd order, run twice" : "none"));
    w.set_attribute("dispersion_correction",
                    std::string(!s.dispersion_corrected ? "none"
                                : s.dispersion_amplitude_corrected
                                    ? "Pochhammer-Chree first mode, phase and amplitude "
                                      "(mean/surface strain)"
                                    : "Pochhammer-Chree first mode, phase only"));
    w.set_attribute("specimen_cross_section_m2", specimen.cross_section_m2);
    w.set_attribute("specimen_length_m", specimen.length_m);
    w.set_attribute("gauges_group", gauges_group);
    w.write_strings("warnings", warning_lines(r.warnings));
  });
}

}  // namespace kolsky::bar
