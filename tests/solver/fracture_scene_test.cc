// A whole study scene with breaking and contact (issue 5): the energy account closes, and one
// and two threads give the same run.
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
// Frames where the work is still below this fraction of its final value are not judged (the
// relative error of a tiny work is meaningless; the absolute error is judged there instead).
constexpr double kSmallWorkFraction = 0.05;

TEST(FractureScene, SpecimenIIIWithBreakingAndContactBalancesItsEnergy) {
  const data::Scenario sc = data::load_scenario(
      std::string(KOLSKY_SOURCE_DIR) + "/data/scenarios/study/specimen-III.toml");  // springs
  data::MeshSettings ms = sc.mesh;
  ms.max_element_size_m = 3e-3;  // coarse: the test must be quick
  const Model model =
      build_model(mesh_specimen(sc.specimen, ms), sc.material, ms, sc.specimen.thickness_m);
  SimulationOptions opt = scenario_simulation_options(sc);
  opt.fracture = sc.material;  // with the scenario's fracture energies: linear softening
  // Broken pairs and face contact. With faces on, this scene blew up at 37.8 us before the
  // face-contact candidates excluded copies of a block's opposite vertex (energy off by 3e7 J).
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
  EXPECT_GT(last.friction_J, 0.0);
  double worst = 0.0;
  for (const Frame& f : r.frames) {
    const Energy& e = f.energy;
    const double err = std::abs(e.balance_J());
    if (e.work_bars_J < kSmallWorkFraction * last.work_bars_J) {
      EXPECT_LT(err, kEnergyTolerance * kSmallWorkFraction * last.work_bars_J)
          << "t = " << f.time_s;
      continue;
    }
    worst = std::max(worst, err / e.work_bars_J);
    EXPECT_LT(err, kEnergyTolerance * e.work_bars_J) << "t = " << f.time_s;
  }
  int broken = 0;
  for (const auto w : r.spring_weight) broken += w == 0.0f ? 1 : 0;
  std::printf(
      "%d blocks, %zu cracks (%d springs fully broken), work %.4g J, kinetic %.4g J, "
      "elastic %.4g J, contact %.4g J, fracture %.4g J, friction %.4g J, damping %.4g J; "
      "worst balance %.3f %% of the work; %d contact grid builds\n",
      model.num_blocks, r.cracks.size(), broken, last.work_bars_J, last.kinetic_J,
      last.block_strain_J + last.spring_J, last.contact_J, last.fracture_J, last.friction_J,
      last.damping_J, 100.0 * worst, r.contact_builds);

  // Two threads: the same cracks at the same steps, the same final state.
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
  EXPECT_LE(diff, 1e-12 * scale);
}

}  // namespace
}  // namespace kolsky::solver
