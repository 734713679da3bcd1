#include "kolsky/pipelines/scenario_template.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "kolsky/data/error.h"

namespace kolsky::pipelines {
namespace {

// The study's granite (PAPER.md Table 1) and its Kirana-5M camera.
constexpr double kGraniteDensity = 3310, kGraniteModulus = 44.9, kGranitePoisson = 0.22,
                 kGraniteTensile = 12.8;
constexpr int kKiranaWidth = 924, kKiranaHeight = 768, kKiranaFrames = 180;
constexpr double kKiranaRate = 500000;
constexpr std::size_t kMaxTableRows = 200;

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

void require_positive(double v, const std::string& flag) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw data::InputError(flag + ": required, a positive number (got " + num(v) + ")");
  }
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) {
    if (!field.empty() && field.back() == '\r') field.pop_back();
    out.push_back(field);
  }
  return out;
}

struct Table {
  std::vector<double> time_us, stress_MPa;
  double shift_us = 0;  // added to the CSV's times (> 0 when its face clock starts below 0)
  std::size_t rows = 0;
};

// The incident pulse of a `kolsky pulses` CSV as a stress table on its face clock.
Table read_pulse_csv(const std::string& file, double bar_modulus_GPa) {
  std::ifstream in(file);
  if (!in) throw data::InputError(file + ": cannot open the pulses CSV");
  std::string line;
  if (!std::getline(in, line)) throw data::InputError(file + ": empty file");
  const auto header = split_csv(line);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw data::InputError(file + ":1: no column '" + name +
                             "' (a CSV written by `kolsky pulses --csv` has time_s and eps_i)");
    }
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ct = col("time_s"), ce = col("eps_i");
  std::vector<double> t, eps;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto f = split_csv(line);
    try {
      std::size_t used = 0;
      const double tv = std::stod(f.at(ct), &used);
      const double ev = std::stod(f.at(ce));
      if (!std::isfinite(tv) || !std::isfinite(ev)) throw std::invalid_argument("not finite");
      t.push_back(tv);
      eps.push_back(ev);
    } catch (const std::exception&) {
      throw data::InputError(file + ":" + std::to_string(line_no) +
                             ": time_s and eps_i must be numbers");
    }
    if (t.size() > 1 && !(t.back() > t[t.size() - 2])) {
      throw data::InputError(file + ":" + std::to_string(line_no) + ": time_s must increase");
    }
  }
  if (t.size() < 2) throw data::InputError(file + ": fewer than two samples");
  Table table;
  table.rows = t.size();
  const std::size_t stride = (t.size() + kMaxTableRows - 1) / kMaxTableRows;
  const double t0_us = t.front() * 1e6;
  table.shift_us = t0_us > 0.0 ? 0.0 : -t0_us;
  if (t0_us > 0.0) {  // zero stress from t = 0 to the window's start
    table.time_us.push_back(0.0);
    table.stress_MPa.push_back(0.0);
  }
  for (std::size_t i = 0; i < t.size(); i += stride) {
    table.time_us.push_back(t[i] * 1e6 + table.shift_us);
    table.stress_MPa.push_back(bar_modulus_GPa * 1e3 * eps[i]);
  }
  return table;
}

std::string list(const std::vector<double>& v) {
  std::ostringstream s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    s << (i == 0 ? "" : i % 10 == 0 ? ",\n  " : ", ") << std::setprecision(7) << v[i];
  }
  return s.str();
}

std::string assumed_line(const std::vector<std::string>& keys) {
  if (keys.empty()) return "";
  std::string s = "assumed = [";
  for (std::size_t i = 0; i < keys.size(); ++i) s += (i ? ", \"" : "\"") + keys[i] + "\"";
  return s + "]\n";
}

}  // namespace

std::string scenario_template_toml(const ScenarioTemplate& t) {
  require_positive(t.bar_length_mm, "--bar-length-mm");
  require_positive(t.bar_diameter_mm, "--bar-diameter-mm");
  require_positive(t.bar_modulus_GPa, "--bar-modulus-GPa");
  require_positive(t.bar_density_kg_m3, "--bar-density-kg_m3");
  require_positive(t.gauge_incident_mm, "--gauge-incident-mm");
  require_positive(t.gauge_transmitted_mm, "--gauge-transmitted-mm");
  require_positive(t.thickness_mm, "--specimen-thickness-mm");
  double size_mm = 0;  // the specimen's largest extent
  if (t.outline == "disc") {
    require_positive(t.diameter_mm, "--specimen-diameter-mm");
    size_mm = t.diameter_mm;
  } else if (t.outline == "rectangle") {
    require_positive(t.length_mm, "--specimen-length-mm");
    require_positive(t.height_mm, "--specimen-height-mm");
    size_mm = std::max(t.length_mm, t.height_mm);
  } else {
    throw data::InputError("--specimen: disc or rectangle (got '" + t.outline + "')");
  }
  if (!t.loading_csv.empty() && (t.peak_MPa || t.duration_us)) {
    throw data::InputError("--loading-csv excludes --peak-MPa and --duration-us");
  }

  std::ostringstream o;
  o << "# Scenario written by `kolsky scenario new` (docs/scenario-format.md, docs/guide.md).\n"
    << "# Every number carries its unit in its key. Values you did not give are the study's\n"
    << "# (PAPER.md) and listed in their table's `assumed` array: replace them with yours.\n"
    << "# Check with `kolsky scenario check FILE`; `kolsky scenario show FILE` prints every\n"
    << "# value in SI with its line.\n"
    << "name = \"" << t.name << "\"\n\n";

  const std::string poisson = num(t.bar_poisson.value_or(0.3));
  for (const char* side : {"incident", "transmitted"}) {
    const bool inc = std::string(side) == "incident";
    o << "[bars." << side << "]\n"
      << "material = \"" << t.bar_material << "\"\n"
      << "length_mm = " << num(t.bar_length_mm) << "\n"
      << "diameter_mm = " << num(t.bar_diameter_mm) << "\n"
      << "youngs_modulus_GPa = " << num(t.bar_modulus_GPa) << "\n"
      << "poisson_ratio = " << poisson << "\n"
      << "density_kg_m3 = " << num(t.bar_density_kg_m3) << "\n"
      << "# strain gauge to the specimen face\n"
      << "gauge_distance_mm = " << num(inc ? t.gauge_incident_mm : t.gauge_transmitted_mm) << "\n"
      << assumed_line(t.bar_poisson ? std::vector<std::string>{}
                                    : std::vector<std::string>{"poisson_ratio"})
      << "# With gauge records in volts, add [bars." << side
      << ".gauge]: strain_per_volt, or gauge_factor,\n# bridge, excitation_V, amplifier_gain.\n\n";
  }

  o << "[specimen]\n"
    << "# x along the load (incident -> transmitted bar), y across it, origin at the centre.\n"
    << "outline = \"" << t.outline << "\"\n";
  if (t.outline == "disc") {
    o << "diameter_mm = " << num(t.diameter_mm) << "\n";
  } else {
    o << "length_mm = " << num(t.length_mm) << "  # along the load\n"
      << "height_mm = " << num(t.height_mm) << "  # across it\n";
  }
  o << "thickness_mm = " << num(t.thickness_mm) << "\n"
    << "# Flaws: add [[specimen.slot]] (name, centre_mm = [x, y], length_mm, width_mm, angle_deg)\n"
    << "# or [[specimen.ellipse]] (name, centre_mm, axis_1_mm, axis_2_mm, angle_deg) tables.\n\n";

  std::vector<std::string> m_assumed;
  const auto mat = [&](const std::optional<double>& v, double study, const char* key) {
    if (!v) m_assumed.push_back(key);
    return num(v.value_or(study));
  };
  o << "[material]\n"
    << "name = \"" << t.material_name.value_or("granite (the study's)") << "\"\n"
    << "density_kg_m3 = " << mat(t.material_density_kg_m3, kGraniteDensity, "density_kg_m3") << "\n"
    << "youngs_modulus_GPa = " << mat(t.material_modulus_GPa, kGraniteModulus, "youngs_modulus_GPa")
    << "\n"
    << "poisson_ratio = " << mat(t.material_poisson, kGranitePoisson, "poisson_ratio") << "\n"
    << "tensile_strength_MPa = "
    << mat(t.tensile_strength_MPa, kGraniteTensile, "tensile_strength_MPa") << "\n"
    << "friction_coefficient = 0.6\n";
  m_assumed.push_back("friction_coefficient");
  o << assumed_line(m_assumed) << "\n"
    << "[material.strength]\n"
    << "# Extended Mohr-Coulomb, Eq. (5) of PAPER.md, with the study's granite constants;\n"
    << "# or model = \"linear_pressure\" with tau0_MPa and alpha (Eq. 4).\n"
    << "model = \"extended_mohr_coulomb\"\n"
    << "a = 1.15\nb = -1.06\nk = 1.78\nhel_GPa = 4.5\n"
    << "assumed = [\"a\", \"b\", \"k\", \"hel_GPa\"]\n\n";

  double pulse_end_us = 0;
  o << "[loading]\n";
  if (!t.loading_csv.empty()) {
    const Table table = read_pulse_csv(t.loading_csv, t.bar_modulus_GPa);
    pulse_end_us = table.time_us.back();
    o << "# The incident pulse measured by `kolsky pulses` (" << t.loading_csv << ", one row in "
      << (table.rows + kMaxTableRows - 1) / kMaxTableRows << " of " << table.rows
      << "):\n# bar modulus x eps_i at the incident face, on the CSV's face clock"
      << (table.shift_us > 0 ? " shifted by " + num(table.shift_us) + " us" : "")
      << ",\n# so that the simulation's gauges line up with the measured ones in "
         "`kolsky calibrate`.\n"
      << "shape = \"table\"\n"
      << "time_us = [" << list(table.time_us) << "]\n"
      << "stress_MPa = [" << list(table.stress_MPa) << "]\n\n";
  } else {
    const double peak = t.peak_MPa.value_or(100), duration = t.duration_us.value_or(400);
    require_positive(peak, "--peak-MPa");
    require_positive(duration, "--duration-us");
    pulse_end_us = duration;
    std::vector<std::string> a;
    if (!t.peak_MPa) a.push_back("peak_MPa");
    if (!t.duration_us) a.push_back("duration_us");
    o << "# Incident-bar stress, compression positive. For your shot's own pulse, write the\n"
      << "# scenario with --loading-csv PULSES.csv (a `kolsky pulses --csv` file).\n"
      << "shape = \"half_sine\"\n"
      << "peak_MPa = " << num(peak) << "\n"
      << "duration_us = " << num(duration) << "\n"
      << assumed_line(a) << "\n";
  }

  const double h = t.element_size_mm > 0 ? t.element_size_mm : size_mm / 20.0;
  o << "[mesh]\n"
    << "# The stable time step scales with this size (docs/guide.md, \"Simulate\").\n"
    << "max_element_size_mm = " << num(h) << "\n"
    << "plane = \"stress\"\n\n";

  const int w = t.camera_width_px.value_or(kKiranaWidth);
  const int hh = t.camera_height_px.value_or(kKiranaHeight);
  if (w < 8 || hh < 8) throw data::InputError("--camera-width-px, --camera-height-px: at least 8");
  const double fov_px = 0.8 * std::min(w, hh);
  const double pixel = t.pixel_size_mm.value_or(size_mm / fov_px);
  require_positive(pixel, "--pixel-size-mm");
  std::vector<std::string> c_assumed;
  if (!t.frame_rate_fps) c_assumed.push_back("frame_rate_fps");
  if (!t.frame_count) c_assumed.push_back("frame_count");
  if (!t.pixel_size_mm) c_assumed.push_back("pixel_size_mm");
  if (!t.camera_width_px) c_assumed.push_back("width_px");
  if (!t.camera_height_px) c_assumed.push_back("height_px");
  c_assumed.push_back("specimen_centre_px");
  o << "[camera]\n"
    << "frame_rate_fps = " << num(t.frame_rate_fps.value_or(kKiranaRate)) << "\n"
    << "frame_count = " << t.frame_count.value_or(kKiranaFrames) << "\n"
    << "first_frame_us = 0\n"
    << "pixel_size_mm = " << num(pixel) << "\n"
    << "width_px = " << w << "\n"
    << "height_px = " << hh << "\n"
    << "# where the specimen's centre is in the frame (x right, y down)\n"
    << "specimen_centre_px = [" << num(0.5 * w) << ", " << num(0.5 * hh) << "]\n"
    << "bit_depth = 10\n"
    << "noise_percent = 1.0\n"
    << assumed_line(c_assumed) << "\n";

  o << "[output]\n"
    << "end_time_us = " << num(t.end_time_us > 0 ? t.end_time_us : pulse_end_us) << "\n";
  return o.str();
}

}  // namespace kolsky::pipelines
