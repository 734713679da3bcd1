// Mesh dependence of the crack regions (issue 5, "Mesh dependence"; docs/study.md): three meshes
// of one study scene (element sizes 3.0, 2.6 and 2.2 mm, coarse enough for a test) run with
// fracture; they must crack in the same regions T1-T5 and first crack within a stated spread.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "kolsky/data/scenario.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/crack_regions.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"
#include "test_support.h"

namespace kolsky::solver {
namespace {

// A region "has cracks" when it holds at least this fraction of the cracked length (crack_regions.h
// crack_region_lengths: unlike a count of springs it does not grow where the mesh is finer): a
// few isolated breaks are not a crack of the study's Fig. 9.
constexpr double kRegionShare = 0.05;
// Spread of the time of first crack over the three meshes, (max - min) / mean.
constexpr double kFirstCrackSpread = 0.15;
constexpr double kEndTimeUs = 80.0;

struct MeshRun {
  double size_mm = 0.0;
  int blocks = 0;
  double first_crack_us = 0.0;
  CrackRegionCounts regions;
  CrackRegionLengths lengths;
  std::set<int> cracked;
};

MeshRun run(const data::Scenario& base, double size_mm) {
  const data::Scenario s = data::override_scenario(
      base, {{"mesh.max_element_size_mm", size_mm},
             {"output.end_time_us", kEndTimeUs},
             {"mesh.intact_interfaces", std::string("springs")}});  // as measured in docs/study.md
  const Mesh mesh = mesh_specimen(s.specimen, s.mesh);
  const Model model = build_model(mesh, s.material, s.mesh, s.specimen.thickness_m);
  SimulationOptions opt = scenario_simulation_options(s);
  opt.output_times_s = {s.output.end_time_s};
  opt.fracture = s.material;
  const SimulationResult r = simulate(model, s.bars, s.loading, opt);
  EXPECT_TRUE(r.ok()) << r.message;
  MeshRun m;
  m.size_mm = size_mm;
  m.blocks = model.num_blocks;
  if (r.cracks.empty()) return m;
  m.first_crack_us = r.cracks.front().time_s * 1e6;
  const CrackRegionGeometry geometry = crack_region_geometry(s.specimen);
  m.regions = count_crack_regions(geometry, r.cracks);
  m.lengths = crack_region_lengths(geometry, model, r.cracks, r.spring_weight);
  double total_m = 0.0;
  for (const double l : m.lengths.broken_m) total_m += l;
  for (int k = 0; k < kNumCrackRegions; ++k) {
    if (m.lengths.broken_m[k] >= kRegionShare * total_m) m.cracked.insert(k);
  }
  return m;
}

std::vector<MeshRun> run_three_meshes() {
  const data::Scenario scene =
      data::load_scenario(kolsky::testing::scenario_dir() / "study" / "specimen-III-150MPa.toml");
  std::vector<MeshRun> runs;
  for (const double size : {3.0, 2.6, 2.2}) runs.push_back(run(scene, size));
  for (const auto& m : runs) {
    std::printf("mesh %.1f mm (%d blocks): first crack %.2f us; broken T1-T5", m.size_mm, m.blocks,
                m.first_crack_us);
    for (int k = 0; k < kNumCrackRegions; ++k) std::printf(" %d", m.regions.total(k));
    std::printf(" (");
    for (int k = 0; k < kNumCrackRegions; ++k) std::printf(" %.1f", m.lengths.broken_m[k] * 1e3);
    std::printf(" mm)");
    std::printf("; regions with >= %.0f %%:", 100 * kRegionShare);
    for (int k : m.cracked) std::printf(" %s", crack_region_name(k).c_str());
    std::printf("\n");
  }
  return runs;
}

TEST(MeshDependence, ThreeMeshesFirstCrackWithinTheStatedSpread) {
  const std::vector<MeshRun> runs = run_three_meshes();
  double lo = 1e300, hi = -1e300, mean = 0.0;
  for (const auto& m : runs) {
    ASSERT_GT(m.first_crack_us, 0.0) << "no crack at " << m.size_mm << " mm";
    lo = std::min(lo, m.first_crack_us);
    hi = std::max(hi, m.first_crack_us);
    mean += m.first_crack_us / runs.size();
  }
  std::printf("first-crack spread (max - min) / mean = %.3f (allowed %.2f)\n", (hi - lo) / mean,
              kFirstCrackSpread);
  EXPECT_LE((hi - lo) / mean, kFirstCrackSpread);
}

// Failed (disabled) while brittle breaking cracked everything (2.2 mm: 4.1 % in T5); passes since
// the study scenarios carry fracture energies (docs/study.md "Mesh dependence").
TEST(MeshDependence, ThreeMeshesCrackInTheSameRegions) {
  const std::vector<MeshRun> runs = run_three_meshes();
  for (std::size_t i = 1; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].cracked, runs[0].cracked) << runs[i].size_mm << " mm against 3.0 mm";
  }
}

}  // namespace
}  // namespace kolsky::solver
