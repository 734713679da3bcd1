// `kolsky scenario check FILE`, `kolsky scenario show FILE` and `kolsky scenario new --out FILE`.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "kolsky/data/error.h"
#include "kolsky/data/physical_ranges.h"
#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/scenario_template.h"

namespace kolsky::pipelines {
namespace {

void check(const std::string& file) {
  const data::Scenario s = data::load_scenario(file);
  for (const auto& w : data::physical_warnings(s)) std::cerr << file << ": warning: " << w << "\n";
  std::size_t assumed = 0;
  for (const auto& r : s.resolved) assumed += r.assumed ? 1 : 0;
  std::cout << file << ": ok (" << s.name << "; " << s.specimen.flaws.size() << " flaws, "
            << s.resolved.size() << " values, " << assumed << " marked assumed)\n";
}

void show(const std::string& file) {
  const data::Scenario s = data::load_scenario(file);
  std::cout << "# " << s.name << "\n";
  if (!s.description.empty()) std::cout << "# " << s.description << "\n";
  std::cout << std::left << std::setw(46) << "key" << std::setw(26) << "value (file unit)"
            << std::setw(24) << "value (SI)"
            << "source\n";
  for (const auto& r : s.resolved) {
    std::ostringstream file_value, si;
    file_value << r.file_value
               << (r.file_unit.empty() || r.file_unit == "1" ? "" : " " + r.file_unit);
    if (std::isnan(r.value_si)) {
      si << "-";
    } else {
      si << std::setprecision(6) << r.value_si << (r.si_unit == "1" ? "" : " " + r.si_unit);
    }
    std::cout << std::setw(46) << r.key << std::setw(26) << file_value.str() << std::setw(24)
              << si.str() << r.source << (r.assumed ? "  [assumed]" : "") << "\n";
  }
}

// Writes the template, then loads it back: a file `scenario check` would refuse is not left.
void write_new(const ScenarioTemplate& t, const std::string& out, bool force) {
  if (out.empty()) throw data::InputError("--out: required (the scenario file to write)");
  if (std::filesystem::exists(out) && !force) {
    throw data::InputError(out + ": exists; choose another --out or add --force");
  }
  const std::string text = scenario_template_toml(t);
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp);
    if (!(f << text)) throw data::InputError(out + ": cannot write");
  }
  try {
    const data::Scenario s = data::load_scenario(tmp);
    std::filesystem::rename(tmp, out);
    std::size_t assumed = 0;
    for (const auto& r : s.resolved) assumed += r.assumed ? 1 : 0;
    std::cout << "wrote " << out << " (" << s.name << "; " << s.resolved.size() << " values, "
              << assumed << " marked assumed: replace them with your own)\n";
  } catch (...) {
    std::filesystem::remove(tmp);
    throw;
  }
}

}  // namespace

void add_scenario_command(CLI::App& app) {
  auto* scenario = app.add_subcommand("scenario", "Check or show a scenario file (TOML)");
  scenario->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  auto* check_cmd = scenario->add_subcommand(
      "check", "Validate a scenario; exits non-zero with file, line and key on the first error");
  check_cmd->add_option("FILE", *file, "Scenario file")->required();
  check_cmd->callback([file] { check(*file); });
  auto* show_cmd = scenario->add_subcommand(
      "show", "Print every resolved value in the file's units and in SI, with its source line");
  show_cmd->add_option("FILE", *file, "Scenario file")->required();
  show_cmd->callback([file] { show(*file); });

  auto t = std::make_shared<ScenarioTemplate>();
  auto out = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  auto* n = scenario->add_subcommand(
      "new", "Write a commented scenario for your bar, specimen and camera (docs/guide.md)");
  n->add_option("--out", *out, "Scenario file to write")->required();
  n->add_flag("--force", *force, "Overwrite --out if it exists");
  n->add_option("--name", t->name, "Name of the test")->capture_default_str();
  n->add_option("--bar-material", t->bar_material, "Bar material")->capture_default_str();
  n->add_option("--bar-length-mm", t->bar_length_mm, "Length of each bar (mm)")->required();
  n->add_option("--bar-diameter-mm", t->bar_diameter_mm, "Bar diameter (mm)")->required();
  n->add_option("--bar-modulus-GPa", t->bar_modulus_GPa, "Bar Young's modulus (GPa)")->required();
  n->add_option("--bar-density-kg_m3", t->bar_density_kg_m3, "Bar density (kg/m^3)")->required();
  n->add_option("--bar-poisson", t->bar_poisson, "Bar Poisson ratio (default 0.3, assumed)");
  n->add_option("--gauge-incident-mm", t->gauge_incident_mm, "Incident gauge to specimen face (mm)")
      ->required();
  n->add_option("--gauge-transmitted-mm", t->gauge_transmitted_mm,
                "Transmitted gauge to specimen face (mm)")
      ->required();
  n->add_option("--specimen", t->outline, "Outline: disc or rectangle")->required();
  n->add_option("--specimen-diameter-mm", t->diameter_mm, "Disc diameter (mm)");
  n->add_option("--specimen-length-mm", t->length_mm, "Rectangle length along the load (mm)");
  n->add_option("--specimen-height-mm", t->height_mm, "Rectangle height across the load (mm)");
  n->add_option("--specimen-thickness-mm", t->thickness_mm, "Specimen thickness (mm)")->required();
  n->add_option("--material-name", t->material_name, "Specimen material's name");
  n->add_option("--material-density-kg_m3", t->material_density_kg_m3,
                "Specimen density (default: the study's granite, assumed)");
  n->add_option("--material-modulus-GPa", t->material_modulus_GPa, "Specimen Young's modulus");
  n->add_option("--material-poisson", t->material_poisson, "Specimen Poisson ratio");
  n->add_option("--tensile-strength-MPa", t->tensile_strength_MPa, "Specimen tensile strength");
  n->add_option("--loading-csv", t->loading_csv,
                "The incident pulse from a `kolsky pulses --csv` file (time_s, eps_i)");
  n->add_option("--peak-MPa", t->peak_MPa, "Half-sine incident stress peak (default 100)");
  n->add_option("--duration-us", t->duration_us, "Half-sine duration (default 400)");
  n->add_option("--element-size-mm", t->element_size_mm,
                "Largest element (default: specimen size / 20)");
  n->add_option("--end-time-us", t->end_time_us, "Simulated time (default: the pulse's end)");
  n->add_option("--camera-width-px", t->camera_width_px, "Frame width (default 924)");
  n->add_option("--camera-height-px", t->camera_height_px, "Frame height (default 768)");
  n->add_option("--pixel-size-mm", t->pixel_size_mm,
                "Pixel size on the specimen (default: specimen over 80 % of the frame)");
  n->add_option("--frame-rate-fps", t->frame_rate_fps, "Frames per second (default 500000)");
  n->add_option("--frame-count", t->frame_count, "Frames recorded (default 180)");
  n->callback([t, out, force] { write_new(*t, *out, *force); });
}

}  // namespace kolsky::pipelines
