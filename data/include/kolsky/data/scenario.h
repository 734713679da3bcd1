#pragma once
// One SHPB test: bars, specimen, material, loading, mesh, camera, output. Read from a TOML
// scenario file whose keys carry their units (docs/scenario-format.md).
#include <filesystem>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "kolsky/data/bars.h"
#include "kolsky/data/loading.h"
#include "kolsky/data/material.h"
#include "kolsky/data/settings.h"
#include "kolsky/data/specimen.h"

namespace kolsky::data {

// A value as read from the file and as resolved to SI; for `kolsky scenario show` and /setup.
struct ResolvedValue {
  std::string key;         // dotted path, e.g. specimen.slot[1].length_mm
  std::string file_value;  // as written, in file_unit
  std::string file_unit;
  double value_si = 0.0;  // NaN for text values
  std::string si_unit;
  bool assumed = false;  // marked assumed in the file (values not from the study)
  std::string source;    // file:line
};

// How the solver treats interfaces between blocks while they are intact (docs/solver.md):
// penalty semi-springs (the CDEM default), or the node copies of each vertex moving as one node
// until an interface breaks (extrinsic treatment). Scenario key [mesh] intact_interfaces.
enum class IntactInterfaces { springs, shared_nodes };

// The traction the springs mode's breaking check (PAPER.md Eqs. 3-5) compares with the
// strengths: each semi-spring's own force over its area (the paper's rule, the default), or the
// traction on the edge of the mean stress of its two blocks (as the shared-nodes mode always
// does). Penalty springs' own tractions carry the stiff interface's oscillations, and a brittle
// crack then runs faster than the Rayleigh wave (docs/fracture.md "Crack-tip speed"). Scenario
// key [mesh] breaking_traction.
enum class BreakingTraction { spring_force, block_stress };

// Blocks as linear small-strain triangles, or co-rotational (docs/solver.md "Co-rotation":
// rotating fragments hold no spurious strain; shared-nodes mode only). Scenario key [mesh]
// block_kinematics.
enum class BlockKinematics { linear, corotational };

struct Scenario {
  std::string name;
  std::string description;
  BarSetup bars;
  Specimen specimen;
  Material material;
  IncidentPulse loading;
  MeshSettings mesh;
  IntactInterfaces intact_interfaces = IntactInterfaces::springs;       // [mesh] intact_interfaces
  BreakingTraction breaking_traction = BreakingTraction::spring_force;  // [mesh] breaking_traction
  BlockKinematics block_kinematics = BlockKinematics::linear;           // [mesh] block_kinematics
  Camera camera;
  OutputSettings output;
  std::vector<StressPathSpec> stress_paths;  // [[stress_path]], in file order

  std::vector<ResolvedValue> resolved;  // every value read, in reading order
  std::string resolved_toml;            // the merged scenario (bases applied) as TOML text
};

// Reads and validates a scenario file; throws InputError naming file, line and key.
Scenario load_scenario(const std::filesystem::path& path);
// Same from text; `source_name` stands for the file in messages. Relative `base` and table
// paths are resolved against base_dir.
Scenario parse_scenario(const std::string& toml_text, const std::string& source_name,
                        const std::filesystem::path& base_dir = {});

// Geometry checks: every flaw inside the outline, no two flaws overlapping. Throws InputError.
void validate_geometry(const Scenario& scenario, const std::string& source_name);

// A number set on top of a scenario, by its dotted file key (e.g. "mesh.max_element_size_mm",
// in the key's own unit): command-line overrides, calibrated values.
struct ScenarioOverride {
  ScenarioOverride(std::string key_, double number) : key(std::move(key_)), value(number) {}
  ScenarioOverride(std::string key_, std::string text) : key(std::move(key_)), value(text) {}
  std::string key;                          // dotted, e.g. "mesh.max_element_size_mm"
  std::variant<double, std::string> value;  // a number or a string ("shared_nodes")
};
// The scenario with the overrides applied to its merged TOML and validated again, so that
// /setup stores what was really run. Throws InputError for an unknown table or a bad value.
Scenario override_scenario(const Scenario& scenario,
                           const std::vector<ScenarioOverride>& overrides);

// Camera frame times, then extra output times, sorted, within [0, end_time].
std::vector<double> output_times_s(const Scenario& scenario);

}  // namespace kolsky::data
