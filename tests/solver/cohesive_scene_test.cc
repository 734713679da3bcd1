// The study scene in the shared-nodes mode with the scenario's softening (issue 5): extrinsic
// cohesive springs (solver/src/crack_interfaces.h), broken pairs and face contact; the energy
// account closes at every frame, and one and two threads give the same run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "kolsky/data/scenario.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

// Issue 5: input work = kinetic + elastic + dissipated within 2 % through a whole scene.
constexpr double kEnergyTolerance = 0.02;
// Frames where the work is still below this fraction of its final value are judged by the
// absolute error at that fraction (the relative error of a tiny work is meaningless).
constexpr double kSmallWorkFraction = 0.05;
// 1 and 2 threads: same cracks at the same steps, final displacements to round-off.
constexpr double kThreadTolerance = 1e-12;

TEST(CohesiveScene, SpecimenIIISharedNodesWithSofteningAndContactBalancesItsEnergy) {
  const data::Scenario sc = data::load_scenario(std::string(KOLSKY_SOURCE_DIR) +
                                                "/data/scenarios/study/specimen-III-100MPa.toml");
  ASSERT_TRUE(sc.material.fracture_energy_I_J_m2 && sc.material.fracture_energy_II_J_m2);
  data::MeshSettings ms = sc.mesh;
  ms.max_element_size_m = 3e-3;  // coarse: the test must be quick
  const Model model =
      build_model(mesh_specimen(sc.specimen, ms), sc.material, ms, sc.specimen.thickness_m);
  SimulationOptions opt = scenario_simulation_options(sc);
  opt.intact_interfaces = data::IntactInterfaces::shared_nodes;
  opt.fracture = sc.material;  // G_I = 50, G_II = 500 J/m^2: cohesive springs
  opt.contact.faces = true;
  opt.end_time_s = 80e-6;
  opt.output_times_s.clear();
  for (int k = 0; k <= 60; ++k) opt.output_times_s.push_back(opt.end_time_s * k / 60);
  const SimulationResult r = simulate(model, sc.bars, sc.loading, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_FALSE(r.cracks.empty());
  testing::expect_open_times_match_the_weights(r);
  const Energy& last = r.frames.back().energy;
  EXPECT_GT(last.fracture_J, 0.0);
  double worst = 0.0;
  double max_spring = 0.0;
  for (const Frame& f : r.frames) {
    const Energy& e = f.energy;
    max_spring = std::max(max_spring, e.spring_J);
    const double err = std::abs(e.balance_J());
    if (e.work_bars_J < kSmallWorkFraction * last.work_bars_J) {
      EXPECT_LT(err, kEnergyTolerance * kSmallWorkFraction * last.work_bars_J)
          << "t = " << f.time_s;
      continue;
    }
    worst = std::max(worst, err / e.work_bars_J);
    EXPECT_LT(err, kEnergyTolerance * e.work_bars_J) << "t = " << f.time_s;
  }
  EXPECT_GT(max_spring, 0.0) << "cohesive springs must hold energy at some frame";
  int broken = 0, softening = 0, tension = 0, shear = 0;
  for (const auto w : r.spring_weight) {
    broken += w == 0.0f ? 1 : 0;
    softening += w > 0.0f && w < 1.0f ? 1 : 0;
  }
  for (const CrackEvent& ev : r.cracks) (ev.mode == FractureMode::tension ? tension : shear)++;
  std::printf(
      "%d blocks, dt %.4g s, %zu cracks (%d tension, %d shear; first at %.4g s; %d fully open, "
      "%d softening), work %.4g J, kinetic %.4g J, elastic %.4g J (cohesive %.4g J, largest "
      "%.4g J), contact %.4g J, fracture %.4g J, friction %.4g J, damping %.4g J; worst balance "
      "%.3f %% of the work; %d contact grid builds\n",
      model.num_blocks, r.time_step_s, r.cracks.size(), tension, shear, r.cracks.front().time_s,
      broken, softening, last.work_bars_J, last.kinetic_J, last.block_strain_J + last.spring_J,
      last.spring_J, max_spring, last.contact_J, last.fracture_J, last.friction_J, last.damping_J,
      100.0 * worst, r.contact_builds);

  SimulationOptions opt2 = opt;
  opt2.num_threads = 2;
  opt2.stable_step = r.stable;
  const SimulationResult r2 = simulate(model, sc.bars, sc.loading, opt2);
  ASSERT_TRUE(r2.ok()) << r2.message;
  ASSERT_EQ(r2.cracks.size(), r.cracks.size());
  for (std::size_t i = 0; i < r.cracks.size(); ++i) {
    EXPECT_EQ(r2.cracks[i].spring, r.cracks[i].spring);
    EXPECT_EQ(r2.cracks[i].time_s, r.cracks[i].time_s);
  }
  const Frame& a = r.frames.back();
  const Frame& b = r2.frames.back();
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.ux.size(); ++i) {
    diff = std::max(diff, std::abs(a.ux[i] - b.ux[i]) + std::abs(a.uy[i] - b.uy[i]));
    scale = std::max(scale, std::abs(a.ux[i]) + std::abs(a.uy[i]));
  }
  EXPECT_LE(diff, kThreadTolerance * scale);
  EXPECT_EQ(r2.frames.back().energy.fracture_J, last.fracture_J);
}

}  // namespace
}  // namespace kolsky::solver
