// Time step: computed limit, refusal above it, blow-up detection, the limit measured by running
// just below and above it, and energy conservation in free vibration.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

Model small_model(double length = 0.01, double height = 0.005, double h = 1e-3) {
  const data::Material mat = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(h);
  return build_model(mesh_specimen(testing::rectangle(length, height, 0.01), ms), mat, ms, 0.01);
}

// Free vibration: no platens, deterministic pseudo-random initial velocities (all modes).
SimulationOptions free_vibration(const Model& m, double amplitude_m_s) {
  SimulationOptions opt;
  opt.incident.mode = PlatenMode::none;
  opt.transmitted.mode = PlatenMode::none;
  opt.initial_vx.resize(m.num_nodes());
  opt.initial_vy.resize(m.num_nodes());
  std::uint64_t s = 12345;
  for (int i = 0; i < m.num_nodes(); ++i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    opt.initial_vx[i] = amplitude_m_s * (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5);
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    opt.initial_vy[i] = amplitude_m_s * (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5);
  }
  return opt;
}

TEST(Stability, EstimatesBracketTheLimit) {
  const Model m = small_model();
  const StableStep s = stable_time_step(m, 0.0, false);
  EXPECT_GT(s.limit_s, 0.0);
  // Gershgorin is a rigorous lower bound on the limit; the springs make it smaller than the
  // block estimate.
  EXPECT_LE(s.gershgorin_bound_s, s.limit_s * (1 + 1e-9));
  EXPECT_LT(s.limit_s, s.block_estimate_s);
}

TEST(Stability, RunsBelowTheMeasuredLimitAndBlowsUpJustAboveIt) {
  constexpr double kBelow = 0.98, kAbove = 1.03;
  const Model m = small_model();
  const StableStep s = stable_time_step(m, 0.0, false);
  SimulationOptions opt = free_vibration(m, 1.0);
  opt.allow_unstable_time_step = true;
  opt.end_time_s = 3000 * s.limit_s;
  opt.time_step_s = kBelow * s.limit_s;
  const SimulationResult below = simulate(m, {}, {}, opt);
  EXPECT_TRUE(below.ok()) << below.message;
  opt.time_step_s = kAbove * s.limit_s;
  const SimulationResult above = simulate(m, {}, {}, opt);
  EXPECT_EQ(above.termination, Termination::diverged);
}

TEST(Stability, AStepAboveTheLimitIsRefusedWithTheLimitInTheMessage) {
  const Model m = small_model();
  SimulationOptions opt = free_vibration(m, 1.0);
  opt.end_time_s = 1e-6;
  const StableStep s = stable_time_step(m, 0.0, false);
  opt.time_step_s = 1.2 * s.limit_s;
  const SimulationResult r = simulate(m, {}, {}, opt);
  EXPECT_EQ(r.termination, Termination::time_step_refused);
  EXPECT_TRUE(r.frames.empty());
  EXPECT_EQ(r.steps, 0);
  EXPECT_NE(r.message.find("stable limit"), std::string::npos) << r.message;
  char limit[64];
  std::snprintf(limit, sizeof limit, "%.6g s", s.limit_s);
  EXPECT_NE(r.message.find(limit), std::string::npos) << r.message << " vs " << limit;
}

TEST(Stability, ForcedPastTheLimitTheRunStopsWithAClearErrorAndNoNaN) {
  const Model m = small_model();
  SimulationOptions opt = free_vibration(m, 1.0);
  const StableStep s = stable_time_step(m, 0.0, false);
  opt.time_step_s = 1.2 * s.limit_s;
  opt.allow_unstable_time_step = true;
  opt.end_time_s = 5000 * opt.time_step_s;
  for (int k = 0; k <= 50; ++k) opt.output_times_s.push_back(k * 100 * opt.time_step_s);
  const SimulationResult r = simulate(m, {}, {}, opt);
  ASSERT_EQ(r.termination, Termination::diverged);
  EXPECT_NE(r.message.find("diverged"), std::string::npos);
  EXPECT_LT(r.steps, 5000);
  for (const auto& f : r.frames) {
    for (int i = 0; i < m.num_nodes(); ++i) {
      ASSERT_TRUE(std::isfinite(f.ux[i]) && std::isfinite(f.vx[i]));
    }
    ASSERT_TRUE(std::isfinite(f.energy.mechanical_J()));
  }
}

TEST(Stability, FreeVibrationConservesEnergyOver20000Steps) {
  constexpr double kDriftTolerance = 1e-3;
  constexpr int kSteps = 20000;
  const Model m = small_model(0.006, 0.003, 1e-3);
  // A smooth initial velocity field (a bending-and-stretching shape), no damping.
  SimulationOptions opt;
  opt.incident.mode = PlatenMode::none;
  opt.transmitted.mode = PlatenMode::none;
  opt.initial_vx.resize(m.num_nodes());
  opt.initial_vy.resize(m.num_nodes());
  for (int i = 0; i < m.num_nodes(); ++i) {
    opt.initial_vx[i] = std::sin(300.0 * m.x0[i]) + 0.3 * std::cos(500.0 * m.y0[i]);
    opt.initial_vy[i] = 0.5 * std::cos(400.0 * m.x0[i]);
  }
  const StableStep s = stable_time_step(m, 0.0, false);
  opt.time_step_s = 0.9 * s.limit_s;
  opt.end_time_s = kSteps * opt.time_step_s;
  for (int k = 0; k <= 20; ++k) opt.output_times_s.push_back(k * (kSteps / 20) * opt.time_step_s);
  const SimulationResult r = simulate(m, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.frames.size(), 21u);
  EXPECT_EQ(r.frames.back().step, kSteps);
  const double e0 = r.frames.front().energy.mechanical_J();
  ASSERT_GT(e0, 0.0);
  double strain_seen = 0.0;
  for (const auto& f : r.frames) {
    EXPECT_NEAR(f.energy.mechanical_J() / e0, 1.0, kDriftTolerance) << "t = " << f.time_s;
    strain_seen = std::max(strain_seen, f.energy.block_strain_J + f.energy.spring_J);
  }
  EXPECT_GT(strain_seen, 0.1 * e0);  // energy really moved between kinetic and strain
}

TEST(Stability, ANonFiniteStateIsCaughtAtOnce) {
  const Model m = small_model();
  SimulationOptions opt = free_vibration(m, 1.0);
  opt.initial_vx[7] = std::numeric_limits<double>::quiet_NaN();
  opt.end_time_s = 1e-6;
  opt.output_times_s = {0.0, 0.5e-6};
  const SimulationResult r = simulate(m, {}, {}, opt);
  EXPECT_EQ(r.termination, Termination::diverged);
  EXPECT_EQ(r.steps, 0);
  EXPECT_TRUE(r.frames.empty());
}

TEST(Stability, AnInterruptStopsTheRunWithTheFramesSoFar) {
  const Model m = small_model();
  SimulationOptions opt = free_vibration(m, 1.0);
  const StableStep s = stable_time_step(m, 0.0, false);
  opt.time_step_s = 0.5 * s.limit_s;
  opt.end_time_s = 4000 * opt.time_step_s;
  for (int k = 0; k <= 40; ++k) opt.output_times_s.push_back(k * 100 * opt.time_step_s);
  std::atomic<bool> stop{false};
  opt.interrupt = &stop;
  opt.progress_interval_steps = 1000;
  opt.progress = [&](double, double) { stop = true; };  // set after step 1000
  const SimulationResult r = simulate(m, {}, {}, opt);
  ASSERT_EQ(r.termination, Termination::interrupted) << r.message;
  EXPECT_STREQ(termination_name(r.termination), "interrupted");
  EXPECT_EQ(r.steps, 1000);
  EXPECT_NEAR(r.end_time_s, 1000 * opt.time_step_s, 1e-3 * opt.time_step_s);
  ASSERT_EQ(r.frames.size(), 11u);  // steps 0, 100, ..., 1000
  EXPECT_EQ(r.frames.back().step, 1000);
  for (const auto& f : r.frames) ASSERT_TRUE(std::isfinite(f.energy.mechanical_J()));
}

TEST(Stability, InvalidOptionsAreAResultNotACrash) {
  const Model m = small_model();
  SimulationOptions opt;
  opt.end_time_s = -1.0;
  const SimulationResult r = simulate(m, {}, {}, opt);
  EXPECT_EQ(r.termination, Termination::invalid_options);
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace kolsky::solver
