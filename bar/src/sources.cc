#include "kolsky/bar/sources.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "kolsky/data/error.h"
#include "kolsky/data/units.h"

namespace kolsky::bar {
namespace {
constexpr double kInch = 0.0254;
constexpr double kPsi = 6894.757293168;
constexpr double kLbPerCubicInch = 27679.9047;

// Lower case without blanks: "Initial Sample Diameter (mm)" == "Initial Sample Diameter(mm)".
std::string normal(const std::string& key) {
  std::string out;
  for (unsigned char c : key)
    if (c != ' ' && c != '\t') out.push_back(static_cast<char>(std::tolower(c)));
  return out;
}

class Sheet {
 public:
  Sheet(const std::map<std::string, std::string>& kv, std::string source)
      : source_(std::move(source)) {
    for (const auto& [k, v] : kv) values_.emplace(normal(k), v);
  }
  bool has(const std::string& key) const { return values_.count(normal(key)) > 0; }
  std::string text(const std::string& key) const {
    const auto it = values_.find(normal(key));
    if (it == values_.end())
      throw data::InputError(source_, 0, key, source_ + ": parameter '" + key + "' not found");
    return it->second;
  }
  double number(const std::string& key) const {
    const std::string t = text(key);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || !std::isfinite(v))
      throw data::InputError(source_, 0, key,
                             source_ + ": parameter '" + key + "' is not a number: '" + t + "'");
    return v;
  }
  // First of several spellings present.
  double number_any(std::initializer_list<const char*> keys) const {
    for (const char* k : keys)
      if (has(k)) return number(k);
    return number(*keys.begin());
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::map<std::string, std::string> values_;
};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}
}  // namespace

std::map<std::string, std::string> parse_key_values(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  std::string line;
  auto trim = [](std::string s) {
    const auto a = s.find_first_not_of(" \t\r\"");
    const auto b = s.find_last_not_of(" \t\r\"");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  while (std::getline(in, line)) {
    const auto tab = line.find('\t');
    std::string key, value;
    if (tab != std::string::npos) {
      key = trim(line.substr(0, tab));
      const auto next = line.find('\t', tab + 1);
      value = trim(
          line.substr(tab + 1, next == std::string::npos ? std::string::npos : next - tab - 1));
      if (!value.empty() && value.front() == ':')
        value = trim(value.substr(1));  // "key<TAB>:value"
    }
    if (value.empty()) {
      const auto colon = line.find(':');
      if (colon == std::string::npos) continue;
      key = trim(line.substr(0, colon));
      value = trim(line.substr(colon + 1));
    }
    if (!key.empty() && !value.empty()) out.emplace(key, value);
  }
  return out;
}

std::map<std::string, std::string> read_key_values(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw data::InputError(path.string(), 0, "", "cannot open parameter sheet " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return parse_key_values(s.str());
}

SourceSetup lanl_setup(const std::map<std::string, std::string>& kv, const std::string& source) {
  const Sheet sheet(kv, source);
  SourceSetup out;
  auto bar = [&](const std::string& p, const std::string& gain_key, data::Bar* b) {
    b->material = sheet.has(p + " Bar ID") ? sheet.text(p + " Bar ID") : p;
    b->youngs_modulus_Pa = sheet.number(p + " Bar Young's Modulus(GPa)") * data::units::GPa;
    b->poisson_ratio = sheet.number(p + " Bar Poisson Ratio");
    b->diameter_m = sheet.number(p + " Bar Diameter(mm)") * data::units::mm;
    b->gauge_distance_m = sheet.number(p + " Bar Strain Gage Location(mm)") * data::units::mm;
    if (sheet.has(p + " Bar Density(g/cm^3)")) {
      b->density_kg_m3 = 1000.0 * sheet.number(p + " Bar Density(g/cm^3)");
    } else {
      const double rho = sheet.number(p + " Bar Density(kg/m^3)");
      b->density_kg_m3 = rho;
      if (rho < 100.0) {
        b->density_kg_m3 = 1000.0 * rho;
        out.warnings.push_back({"density_units", source + ": '" + p +
                                                     " Bar Density(kg/m^3)' = " + fmt(rho) +
                                                     " is in g/cm^3 (no bar is that light); used " +
                                                     fmt(b->density_kg_m3) + " kg/m^3"});
      }
    }
    if (sheet.has(p + " Bar Rod Sound Speed(m/s)")) {
      const double c = sheet.number(p + " Bar Rod Sound Speed(m/s)");
      const double c_e = b->wave_speed_m_s();
      if (std::abs(c / c_e - 1.0) > 0.01)
        out.warnings.push_back(
            {"wave_speed_sheet", source + ": " + p + " bar rod sound speed " + fmt(c) +
                                     " m/s differs from sqrt(E/rho) = " + fmt(c_e) + " m/s"});
    }
    b->gauge.strain_per_volt = 0.0;
    b->gauge.bridge = data::BridgeType::half;
    b->gauge.gauge_factor = sheet.number(p + " Bar Calibrated Gage Factor");
    b->gauge.excitation_V = sheet.number(p + " Bar Excitation Voltage(V)");
    const double gain = sheet.number(gain_key);
    b->gauge.amplifier_gain = gain;
    if (sheet.has(p + " Bar Calibrated Gain")) {
      const double cal = sheet.number(p + " Bar Calibrated Gain");
      if (cal != gain)
        out.warnings.push_back(
            {"gain_mismatch", source + ": '" + gain_key + "' = " + fmt(gain) + " but '" + p +
                                  " Bar Calibrated Gain' = " + fmt(cal) + "; used " + fmt(gain) +
                                  " (override with the gain options)"});
    }
  };
  bar("Incident", "Incident/Reflected Bar Gain", &out.bars.incident);
  bar("Transmitted", "Transmitted Bar Gain", &out.bars.transmitted);
  if (sheet.has("Initial Sample Diameter(mm)") && sheet.has("Initial Sample Length(mm)"))
    out.specimen = cylinder_section(sheet.number("Initial Sample Diameter(mm)") * data::units::mm,
                                    sheet.number("Initial Sample Length(mm)") * data::units::mm);
  if (sheet.has("Test Loading")) {
    std::string mode = sheet.text("Test Loading");
    for (char& c : mode) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (mode.find("compression") != std::string::npos) out.polarity = Polarity::compression;
    if (mode.find("tension") != std::string::npos) out.polarity = Polarity::tension;
  }
  out.warnings.push_back(
      {"lanl_bridge",
       source + ": strain = 2 V / (GF * excitation * gain) (HopPyBar's 2/GF; half bridge)"});
  return out;
}

SourceSetup surepulse_setup(const std::map<std::string, std::string>& kv,
                            const std::string& source) {
  const Sheet sheet(kv, source);
  SourceSetup out;
  auto bar = [&](const std::string& side, const std::string& gauge, data::Bar* b) {
    b->material = "SURE-Pulse " + side + " bar";
    b->diameter_m = sheet.number(side + " Bar Diameter(in)") * kInch;
    b->density_kg_m3 = sheet.number(side + " Bar Density(lb/in^3)") * kLbPerCubicInch;
    const double e = sheet.number("Young's Modulus " + side + "(psi)");
    b->youngs_modulus_Pa = e * kPsi;
    if (e < 1000.0) {
      b->youngs_modulus_Pa = e * 1e6 * kPsi;
      out.warnings.push_back(
          {"modulus_units", source + ": 'Young's Modulus " + side + "(psi)' = " + fmt(e) +
                                " is in Msi (psi * 10^6, as the sample's key says); used " +
                                fmt(b->youngs_modulus_Pa / 1e9) + " GPa"});
    }
    b->poisson_ratio = 0.29;
    b->gauge_distance_m = sheet.number("Distance to " + gauge + " Strain Gauge(in)") * kInch;
    const double r_gauge = sheet.number("Gauge Resistance of " + gauge + " Gauge");
    const double r_shunt = 1e3 * sheet.number("Calibration of " + gauge + " Gauge*10^3");
    const double gf = sheet.number("Gauge Factor of " + gauge + " Gauge");
    const double v_cal = sheet.number(std::string("Voltage Calibrated of ") + side + " Bar");
    b->gauge.strain_per_volt = r_gauge / (r_gauge + r_shunt) / gf / v_cal;
  };
  bar("Incident", "Incident", &out.bars.incident);
  bar("Transmission", "Transmission", &out.bars.transmitted);
  out.warnings.push_back(
      {"poisson_assumed", source + ": the sheet gives no bar Poisson ratio; 0.29 (steel) assumed "
                                   "for dispersion correction"});
  const double length = sheet.number("Sample Length(in)") * kInch;
  const double height = sheet.number("Sample Height(in)") * kInch;
  const double width = sheet.number("Sample Width(in)") * kInch;
  SpecimenSection s;
  s.cross_section_m2 = height * width;
  s.length_m = length;
  out.specimen = s;
  if (sheet.has("Sample Type")) {
    std::string mode = sheet.text("Sample Type");
    for (char& c : mode) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (mode.find("tension") != std::string::npos) out.polarity = Polarity::tension;
    if (mode.find("compression") != std::string::npos) out.polarity = Polarity::compression;
  }
  return out;
}

}  // namespace kolsky::bar
