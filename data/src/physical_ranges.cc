#include "kolsky/data/physical_ranges.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "kolsky/data/error.h"
#include "kolsky/data/units.h"

namespace kolsky::data {
namespace {

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Where `key` was read (file and line), from the scenario's resolved table.
InputError refusal(const Scenario& s, const std::string& source, const std::string& key,
                   const std::string& what) {
  for (const auto& r : s.resolved) {
    if (r.key == key) {
      const auto colon = r.source.rfind(':');
      if (colon != std::string::npos && r.source != "default") {
        int line = 0;
        try {
          line = std::stoi(r.source.substr(colon + 1));
        } catch (...) {
          line = 0;
        }
        return InputError(r.source.substr(0, colon), line, key, what);
      }
    }
  }
  return InputError(source, 0, key, what);
}

// The value as written in the file (1e308 GPa overflows to inf in SI).
std::string as_written(const Scenario& s, const std::string& key, double value_si,
                       double file_scale) {
  for (const auto& r : s.resolved) {
    if (r.key == key) return r.file_value;
  }
  return number(value_si / file_scale);
}

void in_range(const Scenario& s, const std::string& source, const std::string& key, double value_si,
              double lo, double hi, double file_scale, const std::string& unit) {
  if (!(value_si >= lo && value_si <= hi)) {
    throw refusal(s, source, key,
                  as_written(s, key, value_si, file_scale) + " " + unit +
                      " is outside the physical range " + number(lo / file_scale) + " to " +
                      number(hi / file_scale) + " " + unit);
  }
}

double outline_extent_m(const Outline& o) {
  return o.shape == OutlineShape::disc ? o.diameter_m : std::max(o.length_m, o.height_m);
}
double outline_smallest_m(const Outline& o) {
  return o.shape == OutlineShape::disc ? o.diameter_m : std::min(o.length_m, o.height_m);
}

double peak_pulse_Pa(const IncidentPulse& p) {
  if (p.shape != PulseShape::table) return std::abs(p.peak_Pa);
  double peak = 0.0;
  for (double v : p.table_stress_Pa) peak = std::max(peak, std::abs(v));
  return peak;
}

double flaw_perimeter_m(const Flaw& flaw) {
  if (const auto* slot = std::get_if<SlotFlaw>(&flaw))
    return 2.0 * (slot->length_m + slot->width_m);
  const auto& e = std::get<EllipseFlaw>(flaw);
  const double a = e.axis_1_m / 2.0, b = e.axis_2_m / 2.0;  // Ramanujan's approximation
  return units::pi * (3.0 * (a + b) - std::sqrt((3.0 * a + b) * (a + 3.0 * b)));
}

}  // namespace

void check_physical_ranges(const Scenario& s, const std::string& source) {
  const char* bar_names[] = {"incident", "transmitted"};
  const Bar* bars[] = {&s.bars.incident, &s.bars.transmitted};
  for (int k = 0; k < 2; ++k) {
    const std::string b = std::string("bars.") + bar_names[k] + ".";
    in_range(s, source, b + "youngs_modulus_GPa", bars[k]->youngs_modulus_Pa, kMinModulusPa,
             kMaxModulusPa, 1e9, "GPa");
    in_range(s, source, b + "density_kg_m3", bars[k]->density_kg_m3, kMinDensityKgM3,
             kMaxDensityKgM3, 1.0, "kg/m^3");
  }
  in_range(s, source, "material.youngs_modulus_GPa", s.material.youngs_modulus_Pa, kMinModulusPa,
           kMaxModulusPa, 1e9, "GPa");
  in_range(s, source, "material.density_kg_m3", s.material.density_kg_m3, kMinDensityKgM3,
           kMaxDensityKgM3, 1.0, "kg/m^3");
  const double strain = peak_pulse_Pa(s.loading) / s.bars.incident.youngs_modulus_Pa;
  if (!(strain <= kMaxBarStrain)) {
    const std::string key = s.loading.shape == PulseShape::table ? "loading" : "loading.peak_MPa";
    throw refusal(
        s, source, key,
        "a peak incident stress of " + number(peak_pulse_Pa(s.loading) * 1e-6) +
            " MPa is a bar strain of " + number(100.0 * strain) +
            " % in the incident bar (E = " + number(s.bars.incident.youngs_modulus_Pa * 1e-9) +
            " GPa), above " + number(100.0 * kMaxBarStrain) +
            " %: no bar stays elastic there and 1-D bar theory does not apply");
  }
  const double extent = outline_extent_m(s.specimen.outline);
  const double min_feature = kMinFlawFeatureFraction * extent;
  std::size_t slots = 0, ellipses = 0;
  for (const auto& f : s.specimen.flaws) {
    std::vector<std::pair<std::string, double>> sizes;
    std::string key;
    if (const auto* slot = std::get_if<SlotFlaw>(&f)) {
      key = "specimen.slot[" + std::to_string(slots++) + "].";
      sizes = {{"width_mm", slot->width_m}, {"length_mm", slot->length_m}};
    } else {
      const auto& e = std::get<EllipseFlaw>(f);
      key = "specimen.ellipse[" + std::to_string(ellipses++) + "].";
      sizes = {{"axis_1_mm", e.axis_1_m}, {"axis_2_mm", e.axis_2_m}};
    }
    for (const auto& [name, size] : sizes) {
      if (!(size >= min_feature)) {
        throw refusal(s, source, key + name,
                      "flaw '" + flaw_name(f) + "': " + number(size * 1e3) +
                          " mm is below the smallest feature gmsh can mesh in this specimen (" +
                          number(min_feature * 1e3) + " mm, " + number(kMinFlawFeatureFraction) +
                          " of its " + number(extent * 1e3) + " mm extent)");
      }
    }
  }
  if (const std::string problem = mesh_budget_problem(s.specimen, s.mesh); !problem.empty()) {
    throw refusal(s, source, "mesh.max_element_size_mm", problem);
  }
}

double estimated_block_count(const Specimen& specimen, const MeshSettings& mesh) {
  const double triangle = std::sqrt(3.0) / 4.0;  // area of an equilateral triangle of side 1
  const double h = mesh.max_element_size_m;
  double blocks = specimen.area_m2() / (triangle * h * h);
  const double hf = mesh.flaw_refinement_size_m;
  if (hf > 0.0 && hf < h) {
    for (const auto& f : specimen.flaws) {
      const double band = flaw_perimeter_m(f) * std::max(mesh.flaw_refinement_distance_m, hf);
      blocks += band / (triangle * hf * hf);
    }
  }
  return blocks;
}

std::string mesh_budget_problem(const Specimen& specimen, const MeshSettings& mesh) {
  const double h = mesh.max_element_size_m;
  const double smallest = outline_smallest_m(specimen.outline);
  if (!(h > 0.0) || !std::isfinite(h)) return "must be a positive size";
  if (h > smallest) {
    return number(h * 1e3) + " mm is larger than the specimen (" + number(smallest * 1e3) +
           " mm across)";
  }
  const double blocks = estimated_block_count(specimen, mesh);
  if (blocks <= static_cast<double>(kMaxEstimatedBlocks)) return "";
  std::ostringstream m;
  m << "element size " << h * 1e3 << " mm";
  if (mesh.flaw_refinement_size_m > 0.0) {
    m << " (" << mesh.flaw_refinement_size_m * 1e3 << " mm at the flaws)";
  }
  m << " would make about " << std::setprecision(3) << blocks << " blocks, above the budget of "
    << kMaxEstimatedBlocks << " (about 1.7 GB for mesh and model before any frame); use a "
    << "larger size";
  return m.str();
}

void check_mesh_budget(const Specimen& specimen, const MeshSettings& mesh,
                       const std::string& source) {
  if (const std::string problem = mesh_budget_problem(specimen, mesh); !problem.empty()) {
    throw InputError(source, 0, "mesh.max_element_size_mm", problem);
  }
}

std::vector<std::string> physical_warnings(const Scenario& s) {
  std::vector<std::string> out;
  const double strain = peak_pulse_Pa(s.loading) / s.bars.incident.youngs_modulus_Pa;
  if (strain > kBarYieldStrain) {
    out.push_back("loading: a peak incident stress of " + number(peak_pulse_Pa(s.loading) * 1e-6) +
                  " MPa is a bar strain of " + number(100.0 * strain) +
                  " %, above the yield strain of a high-strength bar steel (" +
                  number(100.0 * kBarYieldStrain) +
                  " %, 1.5 GPa / 200 GPa): a real bar would yield; the model keeps it elastic");
  }
  return out;
}

}  // namespace kolsky::data
