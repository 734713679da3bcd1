// OpenMP: the gather-style block loop writes each node from one thread only, so 1 and 2
// threads give the same frames (to round-off; here bit for bit in the state).
#include <gtest/gtest.h>

#include <cmath>

#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

TEST(Threads, OneAndTwoThreadsAgree) {
  constexpr double kRelativeTolerance = 1e-12;
  const data::Material mat = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(2e-3);
  data::Specimen s = testing::disc(0.03, 0.01);
  data::EllipseFlaw hole;
  hole.axis_1_m = 0.006;
  hole.axis_2_m = 0.004;
  s.flaws = {hole};
  const Model model = build_model(mesh_specimen(s, ms), mat, ms, 0.01);
  data::IncidentPulse pulse;
  pulse.shape = data::PulseShape::half_sine;
  pulse.peak_Pa = 50e6;
  pulse.duration_s = 40e-6;
  SimulationOptions opt;
  opt.end_time_s = 20e-6;
  opt.mass_damping_1_s = 1e4;
  opt.output_times_s = {5e-6, 10e-6, 20e-6};
  const data::BarSetup bars = testing::steel_bars(0.5);
  opt.num_threads = 1;
  const SimulationResult one = simulate(model, bars, pulse, opt);
  opt.num_threads = 2;
  const SimulationResult two = simulate(model, bars, pulse, opt);
  ASSERT_TRUE(one.ok()) << one.message;
  ASSERT_TRUE(two.ok()) << two.message;
  ASSERT_EQ(one.frames.size(), 3u);
  ASSERT_EQ(two.frames.size(), 3u);
  EXPECT_DOUBLE_EQ(one.time_step_s, two.time_step_s);
  for (std::size_t k = 0; k < 3; ++k) {
    const Frame& a = one.frames[k];
    const Frame& b = two.frames[k];
    double scale_u = 0, scale_v = 0;
    for (int i = 0; i < model.num_nodes(); ++i) {
      scale_u = std::max(scale_u, std::abs(a.ux[i]));
      scale_v = std::max(scale_v, std::abs(a.vx[i]));
    }
    ASSERT_GT(scale_u, 0.0);
    for (int i = 0; i < model.num_nodes(); ++i) {
      ASSERT_NEAR(a.ux[i], b.ux[i], kRelativeTolerance * scale_u);
      ASSERT_NEAR(a.uy[i], b.uy[i], kRelativeTolerance * scale_u);
      ASSERT_NEAR(a.vx[i], b.vx[i], kRelativeTolerance * scale_v);
    }
    EXPECT_NEAR(a.energy.damping_J, b.energy.damping_J,
                kRelativeTolerance * std::max(1e-30, std::abs(a.energy.damping_J)) + 1e-30);
  }
  for (std::size_t k = 0; k < one.gauges.transmitted_gauge.size(); ++k) {
    ASSERT_NEAR(one.gauges.transmitted_gauge[k], two.gauges.transmitted_gauge[k], 1e-18);
  }
}

}  // namespace
}  // namespace kolsky::solver
