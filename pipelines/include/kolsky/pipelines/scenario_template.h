#pragma once
// `kolsky scenario new`: a commented scenario file (docs/scenario-format.md) for a new lab's
// bar, specimen and camera, written from a few values. Values the user did not give are filled
// from the study's setup (PAPER.md) and listed in each table's `assumed` array, so that
// `kolsky scenario show` marks them.
#include <optional>
#include <string>
#include <vector>

namespace kolsky::pipelines {

struct ScenarioTemplate {
  std::string name = "my lab";
  // Bars (both the same), mm, GPa, kg/m^3.
  std::string bar_material = "steel";
  double bar_length_mm = 0, bar_diameter_mm = 0, bar_modulus_GPa = 0, bar_density_kg_m3 = 0;
  std::optional<double> bar_poisson;
  double gauge_incident_mm = 0, gauge_transmitted_mm = 0;
  // Specimen: "disc" (diameter) or "rectangle" (length along the load, height across it).
  std::string outline;
  double diameter_mm = 0, length_mm = 0, height_mm = 0, thickness_mm = 0;
  // Specimen material; unset values come from the study's granite, marked assumed.
  std::optional<std::string> material_name;
  std::optional<double> material_density_kg_m3, material_modulus_GPa, material_poisson,
      tensile_strength_MPa;
  // Loading: the incident pulse measured by `kolsky pulses` (its CSV: time_s, eps_i at the
  // incident face, compression positive; stress = bar modulus x eps_i, on the CSV's face clock,
  // from t = 0 with zero stress before the window), else a half-sine.
  std::string loading_csv;
  std::optional<double> peak_MPa, duration_us;
  // Mesh and output; 0 = derived (specimen size / 20; the pulse's end).
  double element_size_mm = 0, end_time_us = 0;
  // Camera; unset values: the study's Kirana-5M (924 x 768 px, 500 kfps, 180 frames) with the
  // pixel size that puts the specimen across 80 % of the frame, marked assumed.
  std::optional<int> camera_width_px, camera_height_px, frame_count;
  std::optional<double> pixel_size_mm, frame_rate_fps;
};

// The TOML text. Throws data::InputError for a missing or impossible value (naming the flag),
// and for an unreadable or malformed loading CSV (naming the file and line).
std::string scenario_template_toml(const ScenarioTemplate& t);

}  // namespace kolsky::pipelines
