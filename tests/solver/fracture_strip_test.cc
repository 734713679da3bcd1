// A strip stretched at a uniform strain rate breaks when its stress reaches the tensile
// strength (issue 5): the explicit loop with brittle spring breaking, against
// sigma_xx = E eps_rate t of a free strip with the uniaxial-stress velocity field
// v = (eps_rate x, -nu eps_rate y), valid at the centre until the end unloading arrives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

constexpr double kStrengthTolerance = 0.02;  // issue 5: within 2 % of the tensile strength
constexpr double kEnergyTolerance = 0.02;    // kinetic + elastic + dissipated = initial kinetic
// Springs 4x the default stiffness: intact-mesh compliance 2 / (4 P) = 0.5 % (docs/solver.md).
constexpr double kStiffnessFactor = 4.0;

// Structured mesh of nx x ny squares of side h, each cut into two triangles, centred on 0.
Mesh grid(int nx, int ny, double h) {
  Mesh m;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) m.vertices.push_back({(i - 0.5 * nx) * h, (j - 0.5 * ny) * h});
  }
  auto v = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      m.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  }
  m.x_min = -0.5 * nx * h;
  m.x_max = 0.5 * nx * h;
  return m;
}

void check_strip(data::BreakingTraction traction) {
  const double h = 1e-3, thickness = 0.01;
  const int nx = 60, ny = 4;
  data::Material mat = testing::granite();
  mat.strength = data::LinearPressureStrength{1e9, 0.0};  // shear out of the way
  data::MeshSettings ms = testing::mesh_settings(h);
  ms.spring_normal_stiffness_factor = kStiffnessFactor;
  ms.spring_shear_stiffness_factor = kStiffnessFactor;
  const Model model = build_model(grid(nx, ny, h), mat, ms, thickness);

  const double E = mat.youngs_modulus_Pa, ft = mat.tensile_strength_Pa;
  const double c = std::sqrt(E / mat.density_kg_m3);
  const double t_break = 4e-6, rate = ft / (E * t_break);
  const double centre = 10e-3;  // |x| below this is sampled
  // Unloading from the free ends reaches |x| = centre after (L/2 - centre) / c.
  const double t_end = 1.2 * t_break;
  ASSERT_LT(t_end, (0.5 * nx * h - centre) / c);

  SimulationOptions opt;
  opt.end_time_s = t_end;
  opt.incident.mode = PlatenMode::none;
  opt.transmitted.mode = PlatenMode::none;
  opt.fracture = mat;
  opt.breaking_traction = traction;
  for (int k = 0; k <= 300; ++k) opt.output_times_s.push_back(t_end * k / 300);
  opt.initial_vx.resize(model.num_nodes());
  opt.initial_vy.resize(model.num_nodes());
  for (int n = 0; n < model.num_nodes(); ++n) {
    opt.initial_vx[n] = rate * model.x0[n];
    opt.initial_vy[n] = -mat.poisson_ratio * rate * model.y0[n];
  }
  const SimulationResult r = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_FALSE(r.cracks.empty());
  const CrackEvent& first = r.cracks.front();
  EXPECT_EQ(first.mode, FractureMode::tension);
  EXPECT_NEAR(first.time_s, t_break, kStrengthTolerance * t_break);

  // Mean sigma_xx of the central blocks in every frame before the first crack: below f_t, and
  // within 2 % of it in the last one.
  double last_before = 0.0;
  for (const Frame& f : r.frames) {
    if (f.time_s >= first.time_s) break;
    double sum = 0.0, count = 0.0;
    for (int b = 0; b < model.num_blocks; ++b) {
      const double xc = (model.x0[3 * b] + model.x0[3 * b + 1] + model.x0[3 * b + 2]) / 3.0;
      if (std::abs(xc) > centre) continue;
      sum += f.sxx[b];
      count += 1.0;
    }
    last_before = sum / count;
    EXPECT_LT(last_before, ft) << "t = " << f.time_s;
  }
  EXPECT_NEAR(last_before, ft, kStrengthTolerance * ft);
  std::printf("first crack %.4g s (predicted %.4g s), sigma_xx before it %.5g Pa (f_t %.5g Pa)\n",
              first.time_s, t_break, last_before, ft);

  // Free strip: kinetic + elastic + dissipated by breaking stays the initial kinetic energy.
  const Energy& e0 = r.frames.front().energy;
  const Energy& e1 = r.frames.back().energy;
  EXPECT_GT(e1.fracture_J, 0.0);
  const double initial = e0.mechanical_J();
  EXPECT_NEAR(e1.mechanical_J() + e1.fracture_J, initial, kEnergyTolerance * initial);
  int intact = 0;
  for (const auto f : r.spring_intact) intact += f;
  EXPECT_EQ(static_cast<int>(r.cracks.size()), model.num_springs() - intact);

  // Two threads break the same springs at the same steps.
  opt.num_threads = 2;
  const SimulationResult r2 = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r2.ok()) << r2.message;
  ASSERT_EQ(r2.cracks.size(), r.cracks.size());
  for (std::size_t i = 0; i < r.cracks.size(); ++i) {
    EXPECT_EQ(r2.cracks[i].spring, r.cracks[i].spring);
    EXPECT_EQ(r2.cracks[i].time_s, r.cracks[i].time_s);
  }
}

TEST(FractureStrip, UniaxialTensionBreaksAtTheTensileStrengthAndNotBefore) {
  check_strip(data::BreakingTraction::spring_force);
}

// The same with the blocks' traction compared (data::BreakingTraction).
TEST(FractureStrip, ByBlockTractionUniaxialTensionBreaksAtTheTensileStrengthAndNotBefore) {
  check_strip(data::BreakingTraction::block_stress);
}

}  // namespace
}  // namespace kolsky::solver
