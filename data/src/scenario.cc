// Scenario files (docs/scenario-format.md): TOML with the unit in every key name, an optional
// `base` file whose tables this file overrides key by key.
#include "kolsky/data/scenario.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "kolsky/data/error.h"
#include "kolsky/data/geometry.h"
#include "kolsky/data/physical_ranges.h"
#include "kolsky/data/units.h"
#include "toml_reader.h"

namespace kolsky::data {
namespace {
using detail::Bound;
using detail::TomlReader;
using detail::Unit;

const Unit kMm{"mm", units::mm, "m"};
const Unit kUs{"us", units::us, "s"};
const Unit kMPa{"MPa", units::MPa, "Pa"};
const Unit kGPa{"GPa", units::GPa, "Pa"};
const Unit kDeg{"deg", units::deg, "rad"};
const Unit kKgM3{"kg/m^3", 1.0, "kg/m^3"};
const Unit kJm2{"J/m^2", 1.0, "J/m^2"};
const Unit kOne{"1", 1.0, "1"};
const Unit kVolt{"V", 1.0, "V"};
const Unit kPerVolt{"1/V", 1.0, "1/V"};
const Unit kFps{"1/s", 1.0, "1/s"};
const Unit kPx{"px", 1.0, "px"};
const Unit kPercent{"%", 0.01, "1"};

toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source, static_cast<int>(e.source().begin.line), "",
                     "TOML syntax error: " + std::string(e.description()));
  }
}

// Why `path` cannot be a scenario file (a folder, a device such as /dev/zero, a pipe), or empty.
std::string not_a_scenario_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return "is a folder, not a scenario file";
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    return "is not a regular file (a device or a pipe); a scenario is a TOML file";
  }
  return "";
}

std::string read_file(const std::filesystem::path& path) {
  if (const std::string why = not_a_scenario_file(path); !why.empty()) {
    throw InputError(path.string(), 0, "", why);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Overrides `base` with `top`, key by key; tables merge, everything else replaces.
// Nodes are moved, not copied: toml++ keeps source positions (file, line) only on moves.
void merge_into(toml::table& base, toml::table& top) {
  for (auto&& [key, node] : top) {
    toml::node* existing = base.get(key.str());
    if (existing != nullptr && existing->is_table() && node.is_table()) {
      merge_into(*existing->as_table(), *node.as_table());
    } else {
      base.insert_or_assign(key, std::move(node));
    }
  }
}

toml::table resolve_bases(toml::table table, const std::string& source,
                          const std::filesystem::path& base_dir, std::set<std::string>& chain) {
  const toml::node* base_node = table.get("base");
  if (base_node == nullptr) return table;
  const auto base_name = base_node->value<std::string>();
  if (!base_name) {
    throw InputError(source, static_cast<int>(base_node->source().begin.line), "base",
                     "expected the path of a base scenario file");
  }
  const std::filesystem::path base_path = base_dir / *base_name;
  const std::string key = std::filesystem::weakly_canonical(base_path).string();
  if (!std::filesystem::exists(base_path)) {
    throw InputError(source, static_cast<int>(base_node->source().begin.line), "base",
                     "base scenario '" + base_path.string() + "' does not exist");
  }
  if (const std::string why = not_a_scenario_file(base_path); !why.empty()) {
    throw InputError(source, static_cast<int>(base_node->source().begin.line), "base",
                     "base scenario '" + base_path.string() + "' " + why);
  }
  if (!chain.insert(key).second) {
    throw InputError(source, static_cast<int>(base_node->source().begin.line), "base",
                     "base files form a cycle through '" + base_path.string() + "'");
  }
  toml::table base = resolve_bases(parse_toml(read_file(base_path), base_path.string()),
                                   base_path.string(), base_path.parent_path(), chain);
  table.erase("base");
  base.erase("base");
  merge_into(base, table);
  return base;
}

Bar read_bar(TomlReader t) {
  Bar bar;
  bar.material = t.text("material", "steel");
  bar.length_m = t.number("length_mm", kMm, Bound::positive);
  bar.diameter_m = t.number("diameter_mm", kMm, Bound::positive);
  bar.youngs_modulus_Pa = t.number("youngs_modulus_GPa", kGPa, Bound::positive);
  bar.poisson_ratio = t.number_in("poisson_ratio", kOne, 0.0, 0.5, true);
  bar.density_kg_m3 = t.number("density_kg_m3", kKgM3, Bound::positive);
  bar.gauge_distance_m = t.number("gauge_distance_mm", kMm, Bound::positive);
  if (bar.gauge_distance_m >= bar.length_m) {
    t.fail("gauge_distance_mm", "the gauge must lie on the bar (distance below length_mm)");
  }
  if (auto g = t.optional_table("gauge")) {
    bar.gauge.strain_per_volt = g->number("strain_per_volt", kPerVolt, Bound::non_negative, 0.0);
    bar.gauge.gauge_factor = g->number("gauge_factor", kOne, Bound::positive, 2.0);
    const std::string bridge = g->choice("bridge", {"quarter", "half", "full"}, "quarter");
    bar.gauge.bridge = bridge == "quarter" ? BridgeType::quarter
                       : bridge == "half"  ? BridgeType::half
                                           : BridgeType::full;
    bar.gauge.excitation_V = g->number("excitation_V", kVolt, Bound::non_negative, 0.0);
    bar.gauge.amplifier_gain = g->number("amplifier_gain", kOne, Bound::positive, 1.0);
    g->finish();
  }
  t.finish();
  return bar;
}

Specimen read_specimen(TomlReader t) {
  Specimen s;
  const std::string outline = t.choice("outline", {"disc", "rectangle"});
  if (outline == "disc") {
    s.outline.shape = OutlineShape::disc;
    s.outline.diameter_m = t.number("diameter_mm", kMm, Bound::positive);
  } else {
    s.outline.shape = OutlineShape::rectangle;
    s.outline.length_m = t.number("length_mm", kMm, Bound::positive);
    s.outline.height_m = t.number("height_mm", kMm, Bound::positive);
  }
  s.thickness_m = t.number("thickness_mm", kMm, Bound::positive);
  for (auto& f : t.table_array("slot")) {
    SlotFlaw slot;
    slot.name = f.text("name");
    slot.centre_m = f.pair("centre_mm", kMm);
    slot.length_m = f.number("length_mm", kMm, Bound::positive);
    slot.width_m = f.number("width_mm", kMm, Bound::positive);
    slot.angle_rad = f.number("angle_deg", kDeg, Bound::any, 0.0);
    slot.ends = f.choice("ends", {"rounded", "square"}, "rounded") == "rounded" ? SlotEnds::rounded
                                                                                : SlotEnds::square;
    if (slot.width_m >= slot.length_m) f.fail("width_mm", "a slot must be longer than it is wide");
    f.finish();
    s.flaws.emplace_back(slot);
  }
  for (auto& f : t.table_array("ellipse")) {
    EllipseFlaw e;
    e.name = f.text("name");
    e.centre_m = f.pair("centre_mm", kMm);
    e.axis_1_m = f.number("axis_1_mm", kMm, Bound::positive);
    e.axis_2_m = f.number("axis_2_mm", kMm, Bound::positive);
    e.angle_rad = f.number("angle_deg", kDeg, Bound::any, 0.0);
    f.finish();
    s.flaws.emplace_back(e);
  }
  t.finish();
  return s;
}

Material read_material(TomlReader t) {
  Material m;
  m.name = t.text("name");
  m.density_kg_m3 = t.number("density_kg_m3", kKgM3, Bound::positive);
  m.youngs_modulus_Pa = t.number("youngs_modulus_GPa", kGPa, Bound::positive);
  m.poisson_ratio = t.number_in("poisson_ratio", kOne, 0.0, 0.5, true);
  m.tensile_strength_Pa = t.number("tensile_strength_MPa", kMPa, Bound::positive);
  m.friction_coefficient = t.number("friction_coefficient", kOne, Bound::non_negative);
  if (auto g = t.optional_number("fracture_energy_I_J_m2", kJm2, Bound::positive)) {
    m.fracture_energy_I_J_m2 = *g;
  }
  if (auto g = t.optional_number("fracture_energy_II_J_m2", kJm2, Bound::positive)) {
    m.fracture_energy_II_J_m2 = *g;
  }
  TomlReader s = t.table("strength");
  const std::string model = s.choice("model", {"linear_pressure", "extended_mohr_coulomb"});
  if (model == "linear_pressure") {
    LinearPressureStrength lin;
    lin.tau0_Pa = s.number("tau0_MPa", kMPa, Bound::positive);
    lin.alpha = s.number("alpha", kOne, Bound::non_negative);
    m.strength = lin;
  } else {
    ExtendedMohrCoulombStrength emc;
    emc.a = s.number("a", kOne, Bound::any);
    emc.b = s.number("b", kOne, Bound::any);
    emc.k = s.number("k", kOne, Bound::positive);
    emc.hel_Pa = s.number("hel_GPa", kGPa, Bound::positive);
    if (emc.a + emc.b <= 0.0) {
      s.fail("b",
             "a + b must be positive: Eq. (5) gives the shear strength tau_HEL (a + b) at P = 0");
    }
    m.strength = emc;
  }
  s.finish();
  t.finish();
  return m;
}

IncidentPulse read_loading(TomlReader t) {
  IncidentPulse p;
  const std::string shape = t.choice("shape", {"half_sine", "trapezoid", "table"});
  if (shape == "table") {
    p.shape = PulseShape::table;
    p.table_time_s = t.numbers("time_us", kUs, true);
    p.table_stress_Pa = t.numbers("stress_MPa", kMPa, true);
    if (p.table_time_s.size() < 2) t.fail("time_us", "a pulse table needs at least two samples");
    if (p.table_time_s.size() != p.table_stress_Pa.size()) {
      t.fail("stress_MPa",
             "must have as many values as time_us (" + std::to_string(p.table_time_s.size()) + ")");
    }
    if (!std::is_sorted(p.table_time_s.begin(), p.table_time_s.end(), std::less_equal<>())) {
      t.fail("time_us", "times must increase strictly");
    }
    p.peak_Pa = *std::max_element(p.table_stress_Pa.begin(), p.table_stress_Pa.end());
    p.duration_s = p.table_time_s.back();
  } else {
    p.shape = shape == "half_sine" ? PulseShape::half_sine : PulseShape::trapezoid;
    p.peak_Pa = t.number("peak_MPa", kMPa, Bound::positive);
    p.duration_s = t.number("duration_us", kUs, Bound::positive);
    if (p.shape == PulseShape::trapezoid) {
      p.rise_s = t.number("rise_us", kUs, Bound::positive);
      if (2.0 * p.rise_s > p.duration_s) t.fail("rise_us", "rise and fall exceed duration_us");
    }
  }
  t.finish();
  return p;
}

MeshSettings read_mesh(TomlReader t, IntactInterfaces* intact_interfaces,
                       BreakingTraction* breaking_traction, BlockKinematics* block_kinematics) {
  MeshSettings m;
  m.max_element_size_m = t.number("max_element_size_mm", kMm, Bound::positive);
  m.flaw_refinement_size_m = t.number("flaw_refinement_size_mm", kMm, Bound::non_negative, 0.0);
  m.flaw_refinement_distance_m =
      t.number("flaw_refinement_distance_mm", kMm, Bound::non_negative, 0.0);
  if (m.flaw_refinement_size_m > m.max_element_size_m) {
    t.fail("flaw_refinement_size_mm", "must not exceed max_element_size_mm");
  }
  m.plane = t.choice("plane", {"stress", "strain"}, "stress") == "stress"
                ? PlaneModel::plane_stress
                : PlaneModel::plane_strain;
  m.spring_normal_stiffness_factor =
      t.number("spring_normal_stiffness_factor", kOne, Bound::positive, 1.0);
  m.spring_shear_stiffness_factor =
      t.number("spring_shear_stiffness_factor", kOne, Bound::positive, 1.0);
  m.semi_spring_fraction = t.number_in("semi_spring_fraction", kOne, 0.0, 0.5, true, 0.05);
  *intact_interfaces =
      t.choice("intact_interfaces", {"springs", "shared_nodes"}, "springs") == "springs"
          ? IntactInterfaces::springs
          : IntactInterfaces::shared_nodes;
  *breaking_traction = t.choice("breaking_traction", {"spring_force", "block_stress"},
                                "spring_force") == "spring_force"
                           ? BreakingTraction::spring_force
                           : BreakingTraction::block_stress;
  *block_kinematics = t.choice("block_kinematics", {"linear", "corotational"}, "linear") == "linear"
                          ? BlockKinematics::linear
                          : BlockKinematics::corotational;
  if (*block_kinematics == BlockKinematics::corotational &&
      *intact_interfaces != IntactInterfaces::shared_nodes) {
    t.fail("block_kinematics",
           "\"corotational\" needs intact_interfaces = \"shared_nodes\" (the springs mode's "
           "blocks are linear)");
  }
  t.finish();
  return m;
}

Camera read_camera(TomlReader t) {
  Camera c;
  c.frame_rate_Hz = t.number("frame_rate_fps", kFps, Bound::positive);
  c.frame_count = t.integer("frame_count", 1, 100000);
  c.first_frame_time_s = t.number("first_frame_us", kUs, Bound::any, 0.0);
  c.pixel_size_m = t.number("pixel_size_mm", kMm, Bound::positive);
  c.width_px = t.integer("width_px", 8, 100000);
  c.height_px = t.integer("height_px", 8, 100000);
  c.specimen_centre_px = t.pair("specimen_centre_px", kPx);
  c.bit_depth = t.integer("bit_depth", 8, 16, 10);
  c.noise_fraction = t.number_in("noise_percent", kPercent, 0.0, 100.0, false, 1.0);
  t.finish();
  return c;
}

OutputSettings read_output(TomlReader t) {
  OutputSettings o;
  o.end_time_s = t.number("end_time_us", kUs, Bound::positive);
  o.extra_times_s = t.numbers("extra_times_us", kUs, false);
  o.gauge_sample_interval_s = t.number("gauge_sample_interval_us", kUs, Bound::positive, 0.1);
  for (double time : o.extra_times_s) {
    if (time < 0.0 || time > o.end_time_s) {
      t.fail("extra_times_us", "every time must lie in [0, end_time_us]");
    }
  }
  t.finish();
  return o;
}

StressPathSpec read_stress_path(TomlReader t, const Specimen& specimen) {
  StressPathSpec p;
  p.name = t.text("name");
  // The name becomes an HDF5 group and a CSV file name.
  if (p.name.empty() ||
      p.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                               "0123456789_-") != std::string::npos) {
    t.fail("name",
           "must be a non-empty word of letters, digits, '_' and '-' (got '" + p.name + "')");
  }
  p.polyline_m = t.pairs("points_mm", kMm);
  p.from_flaw = t.text("from_flaw", "");
  const bool has_offset = t.has("offset_mm");
  p.offset_m = t.number("offset_mm", kMm, Bound::any, 0.0);
  p.count = t.integer("count", 2, 100000, 11);
  if (p.polyline_m.empty() == p.from_flaw.empty()) {
    t.fail_here("give either points_mm (a polyline) or from_flaw (a slot's name), not both");
  }
  if (!p.from_flaw.empty()) {
    bool found = false;
    for (const auto& f : specimen.flaws) {
      found = found || (std::holds_alternative<SlotFlaw>(f) && flaw_name(f) == p.from_flaw);
    }
    if (!found) t.fail("from_flaw", "no slot named '" + p.from_flaw + "' in [[specimen.slot]]");
  } else {
    if (has_offset) t.fail("offset_mm", "applies to from_flaw paths only");
    if (p.polyline_m.size() < 2) t.fail("points_mm", "a polyline needs at least two points");
    double length = 0.0;
    for (std::size_t i = 1; i < p.polyline_m.size(); ++i) {
      length += std::hypot(p.polyline_m[i].x - p.polyline_m[i - 1].x,
                           p.polyline_m[i].y - p.polyline_m[i - 1].y);
    }
    if (!(length > 0.0)) t.fail("points_mm", "the polyline has zero length");
    for (const Point2& q : p.polyline_m) {
      if (!inside_outline(specimen.outline, q)) {
        t.fail("points_mm", "a point lies outside the specimen outline");
      }
    }
  }
  t.finish();
  return p;
}

void check_camera_view(const Scenario& s, const std::string& source) {
  // The specimen must lie in the camera's field of view.
  const auto& c = s.camera;
  const double half_x =
      0.5 * (s.specimen.outline.shape == OutlineShape::disc ? s.specimen.outline.diameter_m
                                                            : s.specimen.outline.length_m);
  const double half_y =
      0.5 * (s.specimen.outline.shape == OutlineShape::disc ? s.specimen.outline.diameter_m
                                                            : s.specimen.outline.height_m);
  const double left = c.specimen_centre_px.x - half_x / c.pixel_size_m;
  const double right = c.specimen_centre_px.x + half_x / c.pixel_size_m;
  const double top = c.specimen_centre_px.y - half_y / c.pixel_size_m;
  const double bottom = c.specimen_centre_px.y + half_y / c.pixel_size_m;
  if (left < 0 || top < 0 || right > c.width_px || bottom > c.height_px) {
    throw InputError(source, 0, "camera.specimen_centre_px",
                     "the specimen does not fit in the camera's field of view (it spans x " +
                         std::to_string(left) + " to " + std::to_string(right) + " px, y " +
                         std::to_string(top) + " to " + std::to_string(bottom) + " px)");
  }
}

}  // namespace

void validate_geometry(const Scenario& scenario, const std::string& source) {
  const auto& s = scenario.specimen;
  const double err = 1e-5;
  // Flaw lines for messages: the first resolved key of each flaw table.
  auto flaw_location = [&](std::size_t index, std::string* key) {
    std::size_t slot_count = 0;
    for (const auto& f : s.flaws) slot_count += std::holds_alternative<SlotFlaw>(f) ? 1 : 0;
    const bool is_slot = std::holds_alternative<SlotFlaw>(s.flaws[index]);
    *key = is_slot ? "specimen.slot[" + std::to_string(index) + "]"
                   : "specimen.ellipse[" + std::to_string(index - slot_count) + "]";
    for (const auto& r : scenario.resolved) {
      if (r.key.rfind(*key + ".", 0) == 0) {
        const auto colon = r.source.rfind(':');
        return std::make_pair(r.source.substr(0, colon), std::stoi(r.source.substr(colon + 1)));
      }
    }
    return std::make_pair(source, 0);
  };
  const auto outline = outline_polygon(s.outline, err);
  std::vector<std::vector<Point2>> polys;
  for (std::size_t i = 0; i < s.flaws.size(); ++i) {
    polys.push_back(flaw_polygon(s.flaws[i], err));
    for (const Point2& p : polys.back()) {
      if (!inside_outline(s.outline, p)) {
        std::string key;
        auto [file, line] = flaw_location(i, &key);
        throw InputError(
            file, line, key,
            "flaw '" + flaw_name(s.flaws[i]) + "' reaches outside the specimen outline");
      }
    }
  }
  for (std::size_t i = 0; i < polys.size(); ++i) {
    for (std::size_t j = i + 1; j < polys.size(); ++j) {
      if (polygons_intersect(polys[i], polys[j])) {
        std::string key;
        auto [file, line] = flaw_location(j, &key);
        throw InputError(
            file, line, key,
            "flaw '" + flaw_name(s.flaws[j]) + "' overlaps flaw '" + flaw_name(s.flaws[i]) + "'");
      }
    }
  }
}

Scenario parse_scenario(const std::string& toml_text, const std::string& source_name,
                        const std::filesystem::path& base_dir) {
  std::set<std::string> chain;
  const toml::table merged =
      resolve_bases(parse_toml(toml_text, source_name), source_name, base_dir, chain);
  Scenario s;
  TomlReader root(merged, "", source_name, &s.resolved);
  s.name = root.text("name");
  s.description = root.text("description", "");
  {
    TomlReader bars = root.table("bars");
    s.bars.incident = read_bar(bars.table("incident"));
    s.bars.transmitted = read_bar(bars.table("transmitted"));
    bars.finish();
  }
  s.specimen = read_specimen(root.table("specimen"));
  s.material = read_material(root.table("material"));
  s.loading = read_loading(root.table("loading"));
  s.mesh = read_mesh(root.table("mesh"), &s.intact_interfaces, &s.breaking_traction,
                     &s.block_kinematics);
  s.camera = read_camera(root.table("camera"));
  s.output = read_output(root.table("output"));
  for (auto& t : root.table_array("stress_path")) {
    s.stress_paths.push_back(read_stress_path(t, s.specimen));
    for (std::size_t i = 0; i + 1 < s.stress_paths.size(); ++i) {
      if (s.stress_paths[i].name == s.stress_paths.back().name) {
        t.fail("name", "two stress paths are named '" + s.stress_paths.back().name + "'");
      }
    }
  }
  root.finish();
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.specimen.flaws.size(); ++i) {
    if (!names.insert(flaw_name(s.specimen.flaws[i])).second) {
      throw InputError(source_name, 0, "specimen",
                       "two flaws are named '" + flaw_name(s.specimen.flaws[i]) + "'");
    }
  }
  validate_geometry(s, source_name);
  check_camera_view(s, source_name);
  check_physical_ranges(s, source_name);
  std::ostringstream out;
  out << merged;
  s.resolved_toml = out.str();
  return s;
}

Scenario load_scenario(const std::filesystem::path& path) {
  return parse_scenario(read_file(path), path.string(), path.parent_path());
}

Scenario override_scenario(const Scenario& scenario,
                           const std::vector<ScenarioOverride>& overrides) {
  const std::string source = scenario.name + " (resolved, with overrides)";
  toml::table table = parse_toml(scenario.resolved_toml, source);
  for (const auto& o : overrides) {
    toml::table* parent = &table;
    std::string rest = o.key;
    for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
      toml::node* child = parent->get(rest.substr(0, dot));
      if (child == nullptr || !child->is_table()) {
        throw InputError(source, 0, o.key, "no table '" + rest.substr(0, dot) + "' to override in");
      }
      parent = child->as_table();
      rest = rest.substr(dot + 1);
    }
    std::visit([&](const auto& value) { parent->insert_or_assign(rest, value); }, o.value);
  }
  std::ostringstream text;
  text << table;
  return parse_scenario(text.str(), source);
}

std::vector<double> output_times_s(const Scenario& scenario) {
  std::vector<double> times;
  for (int k = 0; k < scenario.camera.frame_count; ++k) {
    const double t = scenario.camera.frame_time_s(k);
    // A frame on the end time itself belongs to the run despite rounding in frame_time_s.
    const double slack = 1e-9 * scenario.output.end_time_s;
    if (t >= -slack && t <= scenario.output.end_time_s + slack) {
      times.push_back(std::clamp(t, 0.0, scenario.output.end_time_s));
    }
  }
  for (double t : scenario.output.extra_times_s) times.push_back(t);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(),
                          [](double a, double b) { return std::abs(a - b) < 1e-12; }),
              times.end());
  return times;
}

}  // namespace kolsky::data
