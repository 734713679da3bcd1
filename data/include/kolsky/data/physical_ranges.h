#pragma once
// Physical ranges of a scenario's values and the size of its mesh, checked when a scenario is
// read (parse_scenario, so `kolsky scenario check` and every command) and before meshing
// (docs/scenario-format.md "Physical ranges and the mesh budget").
#include <cstdint>
#include <string>
#include <vector>

#include "kolsky/data/scenario.h"

namespace kolsky::data {

// Moduli (bars, specimen): 1 MPa (soft polymers) to 2 TPa (above diamond's 1.2 TPa).
inline constexpr double kMinModulusPa = 1e6;
inline constexpr double kMaxModulusPa = 2e12;
// Densities: 10 kg/m^3 (foams) to 30000 kg/m^3 (above osmium's 22590).
inline constexpr double kMinDensityKgM3 = 10.0;
inline constexpr double kMaxDensityKgM3 = 3e4;
// Bar strain of the incident pulse, peak / E_bar: a warning above the yield strain of a
// high-strength bar steel (1.5 GPa / 200 GPa = 0.75 %; the scenario has no bar yield key), a
// refusal above 5 %, where no bar metal is elastic and 1-D bar theory does not hold.
inline constexpr double kBarYieldStrain = 0.0075;
inline constexpr double kMaxBarStrain = 0.05;
// A flaw's width, length or axis below this fraction of the outline's largest dimension is
// below gmsh's geometry tolerance (a 0.1 um slot in the 75 mm disc: "Could not create circle
// arc"; 1 um meshes).
inline constexpr double kMinFlawFeatureFraction = 1e-5;
// Blocks the mesh may have, estimated before meshing: 1,000,000 (about 1.7 GB for mesh and model
// alone; 112k blocks measured 190 MB at 0.3 mm). The estimate is area / (sqrt(3) / 4 h^2), plus
// the refined band around each flaw (111,380 estimated against 111,894 meshed for Specimen I at
// 0.3 mm).
inline constexpr std::int64_t kMaxEstimatedBlocks = 1000000;

// Throws InputError naming the key (with file and line) of the first value outside its range.
void check_physical_ranges(const Scenario& scenario, const std::string& source);

// The blocks gmsh would make for this specimen and mesh settings (an estimate).
double estimated_block_count(const Specimen& specimen, const MeshSettings& mesh);
// Throws InputError when the estimate exceeds kMaxEstimatedBlocks, or when the element size is
// larger than the specimen.
void check_mesh_budget(const Specimen& specimen, const MeshSettings& mesh,
                       const std::string& source);
// The same as text: empty when the mesh is within the budget.
std::string mesh_budget_problem(const Specimen& specimen, const MeshSettings& mesh);

// Warnings for values inside the ranges but past what the model assumes (a bar past yield),
// one line each, naming the key.
std::vector<std::string> physical_warnings(const Scenario& scenario);

}  // namespace kolsky::data
