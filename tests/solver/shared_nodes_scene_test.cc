// The shared-nodes mode (docs/solver.md "Shared nodes") in whole scenes: the SHPB modulus from
// the simulated gauges (Eqs. 11-13 on the records alone), 1 and 2 threads, and brittle tension
// breaking of a strip at the tensile strength (the traction from the two blocks' stresses).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

using data::IntactInterfaces;

double sample(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const double dt = t[1] - t[0];
  const auto k = static_cast<std::size_t>((x - t.front()) / dt);
  const double w = (x - t[k]) / dt;
  return (1 - w) * v[k] + w * v[std::min(k + 1, v.size() - 1)];
}

TEST(SharedNodesScene, ElasticRectangleGaugesGiveBackTheModulusAndEquilibrium) {
  constexpr double kModulusTolerance = 0.05;
  constexpr double kEquilibriumTolerance = 0.05;
  constexpr double kEnergyBalanceTolerance = 0.01;  // of the work done by the bars
  const double length = 0.01, height = 0.02, thickness = 0.02, gauge = 0.5;
  const data::Material mat = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(2e-3);
  const Model model = build_model(mesh_specimen(testing::rectangle(length, height, thickness), ms),
                                  mat, ms, thickness);
  const data::BarSetup bars = testing::steel_bars(gauge);
  data::IncidentPulse pulse;
  pulse.shape = data::PulseShape::trapezoid;
  pulse.peak_Pa = 20e6;
  pulse.duration_s = 100e-6;
  pulse.rise_s = 40e-6;
  SimulationOptions opt;
  opt.intact_interfaces = IntactInterfaces::shared_nodes;
  const double end_time = 150e-6;
  opt.end_time_s = end_time;
  for (int k = 0; k <= 15; ++k) opt.output_times_s.push_back(k * 10e-6);
  const SimulationResult r = simulate(model, bars, pulse, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto& g = r.gauges;
  ASSERT_GT(g.time_s.size(), 100u);

  const double cb = std::sqrt(bars.incident.youngs_modulus_Pa / bars.incident.density_kg_m3);
  const double lag = gauge / cb;
  const double ab = bars.incident.area_m2(), eb = bars.incident.youngs_modulus_Pa;
  const double as = height * thickness;
  const double step = 1e-7;
  std::vector<double> stress, strain, f1, f2;
  double eps_s = 0.0;
  for (double t = 0.0; t <= end_time; t += step) {
    const double ei = sample(g.time_s, g.incident_gauge, t - lag);
    const double er = sample(g.time_s, g.incident_gauge, t + lag);
    const double et = sample(g.time_s, g.transmitted_gauge, t + lag);
    stress.push_back(ab / (2 * as) * eb * (ei + er + et));
    eps_s += cb / length * (ei - er - et) * step;
    strain.push_back(eps_s);
    f1.push_back(eb * ab * (ei + er));
    f2.push_back(eb * ab * et);
  }
  const std::size_t peak = std::max_element(stress.begin(), stress.end()) - stress.begin();
  ASSERT_GT(stress[peak], 1e6);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t k = 0; k < peak; ++k) {
    if (stress[k] < 0.2 * stress[peak] || stress[k] > 0.8 * stress[peak]) continue;
    sx += strain[k];
    sy += stress[k];
    sxx += strain[k] * strain[k];
    sxy += strain[k] * stress[k];
    ++n;
  }
  ASSERT_GT(n, 20);
  const double modulus = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(modulus / mat.youngs_modulus_Pa, 1.0, kModulusTolerance);

  const double fmax = 0.5 * (f1[peak] + f2[peak]);
  double worst = 0.0;
  for (std::size_t k = 0; k < f1.size(); ++k) {
    const double avg = 0.5 * (f1[k] + f2[k]);
    if (avg > 0.5 * fmax) worst = std::max(worst, std::abs(f1[k] - f2[k]) / avg);
  }
  EXPECT_LT(worst, kEquilibriumTolerance);

  double work = 0.0;
  for (const auto& f : r.frames) {
    work = std::max(work, f.energy.work_bars_J);
    EXPECT_NEAR(f.energy.balance_J(), 0.0, kEnergyBalanceTolerance * std::max(work, 1e-30))
        << "t = " << f.time_s;
  }
  EXPECT_GT(work, 0.0);
  const double c = std::sqrt(mat.youngs_modulus_Pa / mat.density_kg_m3);
  std::printf(
      "shared nodes SHPB: modulus %.4g GPa (E %.4g GPa), worst equilibrium %.3g, "
      "dt %.4g h / c, steps %d\n",
      modulus / 1e9, mat.youngs_modulus_Pa / 1e9, worst, r.time_step_s / (2e-3 / c), r.steps);
}

TEST(SharedNodesScene, OneAndTwoThreadsAgree) {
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
  pulse.peak_Pa = 150e6;
  pulse.duration_s = 40e-6;
  SimulationOptions opt;
  opt.intact_interfaces = IntactInterfaces::shared_nodes;
  opt.end_time_s = 20e-6;
  opt.mass_damping_1_s = 1e4;
  opt.fracture = mat;  // breaking and broken-pair contact on, so groups change during the run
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
  ASSERT_EQ(one.cracks.size(), two.cracks.size());
  EXPECT_GT(one.cracks.size(), 0u);
  for (std::size_t i = 0; i < one.cracks.size(); ++i) {
    EXPECT_EQ(one.cracks[i].spring, two.cracks[i].spring);
    EXPECT_EQ(one.cracks[i].time_s, two.cracks[i].time_s);
  }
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
  std::printf("1 vs 2 threads: %zu cracked semi-springs\n", one.cracks.size());
}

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

// A free strip with the uniaxial-stress velocity field v = (eps' x, -nu eps' y): sigma_xx =
// E eps' t at the centre until the unloading from the ends arrives; eps' is chosen so that it
// reaches f_t at t_break.
TEST(SharedNodesScene, UniaxialTensionBreaksAtTheTensileStrengthAndNotBefore) {
  constexpr double kStrengthTolerance = 0.02;
  constexpr double kSplitEnergyTolerance = 1e-9;  // relative, round-off over the run
  const double h = 1e-3, thickness = 0.01;
  const int nx = 200, ny = 4;
  data::Material mat = testing::granite();
  mat.strength = data::LinearPressureStrength{1e9, 0.0};  // shear out of the way
  const data::MeshSettings ms = testing::mesh_settings(h);
  const Model model = build_model(grid(nx, ny, h), mat, ms, thickness);

  const double E = mat.youngs_modulus_Pa, ft = mat.tensile_strength_Pa;
  const double c = std::sqrt(E / mat.density_kg_m3);
  // The break is seen at a step: at the shared-nodes step (about 0.6 h / c = 0.16 us here)
  // t_break = 20 us keeps that quantisation below 1 % of it.
  const double t_break = 20e-6, rate = ft / (E * t_break);
  const double centre = 10e-3;
  const double t_end = 1.2 * t_break;
  ASSERT_LT(t_end, (0.5 * nx * h - centre) / c);

  SimulationOptions opt;
  opt.intact_interfaces = IntactInterfaces::shared_nodes;
  opt.end_time_s = t_end;
  opt.incident.mode = PlatenMode::none;
  opt.transmitted.mode = PlatenMode::none;
  opt.fracture = mat;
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
  EXPECT_NEAR(first.normal_stress_Pa, ft, kStrengthTolerance * ft);
  EXPECT_GT(first.normal_stress_Pa, ft);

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

  // Both semi-springs of a broken edge break together, and every crack is recorded.
  int intact = 0;
  for (const auto f : r.spring_intact) intact += f;
  EXPECT_EQ(static_cast<int>(r.cracks.size()), model.num_springs() - intact);
  for (int e = 0; e < model.num_edges; ++e) {
    EXPECT_EQ(r.spring_intact[2 * e], r.spring_intact[2 * e + 1]) << "edge " << e;
  }
  // Splitting a node releases nothing and changes no velocity: without contact (the columns
  // recoiling against each other are what contact adds) the energy central differences
  // conserve stays the initial kinetic energy to round-off through every split.
  {
    SimulationOptions no_contact = opt;
    no_contact.contact.broken_pairs = false;
    const SimulationResult rc = simulate(model, {}, {}, no_contact);
    ASSERT_TRUE(rc.ok()) << rc.message;
    ASSERT_EQ(rc.cracks.size(), r.cracks.size());
    const double initial = rc.frames.front().energy.mechanical_J();
    double worst = 0.0;
    for (const Frame& f : rc.frames) {
      worst = std::max(worst, std::abs(f.energy.mechanical_J() / initial - 1.0));
    }
    EXPECT_LT(worst, kSplitEnergyTolerance);
    double worst_pairs = 0.0;  // reported, not asserted: docs/solver.md "Shared nodes"
    for (const Frame& f : r.frames) {
      worst_pairs = std::max(worst_pairs, std::abs(f.energy.mechanical_J() / initial - 1.0));
    }
    std::printf("energy through the splits: %.3g without contact, %.3g with broken pairs\n", worst,
                worst_pairs);
  }
  // The node copies split at the first broken edge: across it the copies now differ.
  const Frame& last = r.frames.back();
  {
    const int e = first.spring / 2;
    const int a0 = 3 * model.edge_block_a[e] + model.edge_local_a[e];
    const int b0 = 3 * model.edge_block_b[e] + (model.edge_local_b[e] + 1) % 3;  // same vertex
    ASSERT_EQ(model.vertex[a0], model.vertex[b0]);
    EXPECT_NE(last.ux[a0], last.ux[b0]);
  }
  std::printf(
      "shared nodes: first crack %.4g s (predicted %.4g s) at sigma_n %.5g Pa; "
      "sigma_xx before it %.5g Pa (f_t %.5g Pa); %zu cracked semi-springs\n",
      first.time_s, t_break, first.normal_stress_Pa, last_before, ft, r.cracks.size());

  opt.num_threads = 2;
  const SimulationResult r2 = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r2.ok()) << r2.message;
  ASSERT_EQ(r2.cracks.size(), r.cracks.size());
  for (std::size_t i = 0; i < r.cracks.size(); ++i) {
    EXPECT_EQ(r2.cracks[i].spring, r.cracks[i].spring);
    EXPECT_EQ(r2.cracks[i].time_s, r.cracks[i].time_s);
  }
}

}  // namespace
}  // namespace kolsky::solver
