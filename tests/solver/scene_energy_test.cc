// The energy balance of a whole fractured scene (issue 5): the 100 MPa Specimen III scene of the
// study at 2 mm, 400 us, in the shared-nodes mode with the scenario's softening, broken pairs and
// face contact, through the fragmentation after ~120 us where sliding fragments make Coulomb
// friction the largest dissipation. Before the friction work was counted in the product form of
// the loop (contact.h, D_step) this scene lost 3.9 % of the bars' work by 340 us. Linear and
// co-rotational blocks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "kolsky/data/scenario.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/simulate.h"

namespace kolsky::solver {
namespace {

// Issue 5: input work = kinetic + elastic + dissipated within 2 % through a whole scene.
constexpr double kEnergyTolerance = 0.02;
// Frames where the work is still below this fraction of its final value are judged by the
// absolute error at that fraction (the relative error of a tiny work is meaningless).
constexpr double kSmallWorkFraction = 0.05;
// The scene must fragment: friction at the end at least this fraction of the bars' work, so
// that the test exercises what it is about (measured: 16 %).
constexpr double kMinFrictionFraction = 0.05;
constexpr int kFrames = 200;

void check_fragmenting_scene(bool corotational) {
  const data::Scenario sc = data::load_scenario(std::string(KOLSKY_SOURCE_DIR) +
                                                "/data/scenarios/study/specimen-III-100MPa.toml");
  ASSERT_TRUE(sc.material.fracture_energy_I_J_m2 && sc.material.fracture_energy_II_J_m2);
  data::MeshSettings ms = sc.mesh;
  ms.max_element_size_m = 2e-3;
  const Model model =
      build_model(mesh_specimen(sc.specimen, ms), sc.material, ms, sc.specimen.thickness_m);
  SimulationOptions opt = scenario_simulation_options(sc);
  opt.intact_interfaces = data::IntactInterfaces::shared_nodes;
  opt.fracture = sc.material;  // the scenario's softening: cohesive springs
  opt.contact.broken_pairs = true;
  opt.contact.faces = true;
  opt.corotational_blocks = corotational;
  opt.end_time_s = 400e-6;
  opt.output_times_s.clear();
  for (int k = 0; k <= kFrames; ++k) opt.output_times_s.push_back(opt.end_time_s * k / kFrames);
  const SimulationResult r = simulate(model, sc.bars, sc.loading, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_FALSE(r.cracks.empty());
  const Energy& last = r.frames.back().energy;
  ASSERT_GT(last.work_bars_J, 0.0);
  EXPECT_GT(last.friction_J, kMinFrictionFraction * last.work_bars_J)
      << "the scene no longer fragments: the test does not check what it is about";

  double worst = 0.0;
  const Frame* worst_frame = &r.frames.front();
  for (const Frame& f : r.frames) {
    const Energy& e = f.energy;
    const double err = e.balance_J();
    if (e.work_bars_J < kSmallWorkFraction * last.work_bars_J) {
      EXPECT_LT(std::abs(err), kEnergyTolerance * kSmallWorkFraction * last.work_bars_J)
          << "t = " << f.time_s;
      continue;
    }
    if (std::abs(err) / e.work_bars_J > std::abs(worst)) {
      worst = err / e.work_bars_J;
      worst_frame = &f;
    }
    EXPECT_LT(std::abs(err), kEnergyTolerance * e.work_bars_J) << "t = " << f.time_s;
  }
  auto print = [](const char* what, const Frame& f) {
    const Energy& e = f.energy;
    std::printf(
        "%s t = %.1f us: work %.4f J = kinetic %.4f + block strain %.4f + cohesive %.4f + "
        "contact %.4f + fracture %.4f + friction %.4f + damping %.4f J %+.5f J (%+.3f %%)\n",
        what, 1e6 * f.time_s, e.work_bars_J, e.kinetic_J, e.block_strain_J, e.spring_J, e.contact_J,
        e.fracture_J, e.friction_J, e.damping_J, e.balance_J(),
        e.work_bars_J > 0.0 ? 100.0 * e.balance_J() / e.work_bars_J : 0.0);
  };
  std::printf("%d blocks, %d steps of %.4g s, %zu cracks, %d contact grid builds\n",
              model.num_blocks, r.steps, r.time_step_s, r.cracks.size(), r.contact_builds);
  print("worst", *worst_frame);
  print("last ", r.frames.back());
  std::printf("worst balance %+.3f %% of the work (tolerance %.1f %%)\n", 100.0 * worst,
              100.0 * kEnergyTolerance);
}

TEST(SceneEnergy, FragmentingSpecimenIIISharedNodesBalancesAtEveryFrame) {
  check_fragmenting_scene(false);
}

// The same with co-rotational blocks (docs/solver.md "Co-rotation"): the crack interfaces'
// forces join the one-block-at-a-time pass, and the energy is the Biot strain's.
TEST(SceneEnergy, FragmentingSpecimenIIICorotationalBalancesAtEveryFrame) {
  check_fragmenting_scene(true);
}

}  // namespace
}  // namespace kolsky::solver
