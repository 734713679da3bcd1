// The shared-nodes treatment of intact interfaces (SimulationOptions::intact_interfaces =
// shared_nodes, docs/solver.md "Shared nodes"), verified by the same checks as the springs mode:
// an intact mesh equals the conventional shared-node FE model of the same mesh (explicit
// central differences assembled here, independently) to round-off; the bar wave in a strip;
// energy over 20,000 steps; the stable step (measured by running just below and above it,
// refused above it, at least 0.3 h / c); the SHPB modulus; 1 and 2 threads; brittle tension
// breaking at the tensile strength; the breaking check's strength bound (never above Eq. 5,
// and the check's verdicts equal to Eqs. 3-6 evaluated here by hand, also a hair either side
// of the strength where its per-block screen is tight).
#include <gtest/gtest.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <vector>

#include "kolsky/data/scenario.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/simulate.h"
#include "solver_detail.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

using data::IntactInterfaces;

SimulationOptions shared_options() {
  SimulationOptions opt;
  opt.intact_interfaces = IntactInterfaces::shared_nodes;
  return opt;
}

Model rectangle_model(double length, double height, double h, double thickness = 0.01) {
  const data::Material mat = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(h);
  return build_model(mesh_specimen(testing::rectangle(length, height, thickness), ms), mat, ms,
                     thickness);
}

// Conventional shared-node CST model of `mesh` (plane stress, lumped mass), assembled here:
// explicit central differences from rest at u = 0 with vertex velocities v0.
struct FeModel {
  Eigen::SparseMatrix<double> K;
  Eigen::VectorXd mass;  // per dof
};

FeModel assemble_fe(const Mesh& mesh, const data::Material& mat, double thickness) {
  const int nv = static_cast<int>(mesh.vertices.size());
  const double E = mat.youngs_modulus_Pa, nu = mat.poisson_ratio;
  const double d11 = E / (1 - nu * nu), d12 = nu * d11, d33 = E / (2 * (1 + nu));
  std::vector<Eigen::Triplet<double>> trip;
  FeModel fe;
  fe.mass = Eigen::VectorXd::Zero(2 * nv);
  for (const auto& t : mesh.triangles) {
    double x[3], y[3];
    for (int i = 0; i < 3; ++i) {
      x[i] = mesh.vertices[t[i]].x;
      y[i] = mesh.vertices[t[i]].y;
    }
    const double two_a = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    Eigen::Matrix<double, 3, 6> B = Eigen::Matrix<double, 3, 6>::Zero();
    for (int i = 0; i < 3; ++i) {
      const double bi = (y[(i + 1) % 3] - y[(i + 2) % 3]) / two_a;
      const double ci = (x[(i + 2) % 3] - x[(i + 1) % 3]) / two_a;
      B(0, 2 * i) = bi;
      B(1, 2 * i + 1) = ci;
      B(2, 2 * i) = ci;
      B(2, 2 * i + 1) = bi;
    }
    Eigen::Matrix3d D;
    D << d11, d12, 0, d12, d11, 0, 0, 0, d33;
    const Eigen::Matrix<double, 6, 6> Ke = 0.5 * two_a * thickness * B.transpose() * D * B;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j)
        trip.emplace_back(2 * t[i / 2] + i % 2, 2 * t[j / 2] + j % 2, Ke(i, j));
    }
    const double m = mat.density_kg_m3 * 0.5 * two_a * thickness / 3.0;
    for (int i = 0; i < 3; ++i) {
      fe.mass[2 * t[i]] += m;
      fe.mass[2 * t[i] + 1] += m;
    }
  }
  fe.K.resize(2 * nv, 2 * nv);
  fe.K.setFromTriplets(trip.begin(), trip.end());
  return fe;
}

Eigen::VectorXd smooth_velocity(const Mesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices.size());
  Eigen::VectorXd v(2 * nv);
  for (int i = 0; i < nv; ++i) {
    const double x = mesh.vertices[i].x, y = mesh.vertices[i].y;
    v[2 * i] = std::sin(300.0 * x) + 0.3 * std::cos(500.0 * y);
    v[2 * i + 1] = 0.5 * std::cos(400.0 * x) + 0.2 * std::sin(700.0 * y);
  }
  return v;
}

TEST(SharedNodes, IntactMeshEqualsTheSharedNodeFiniteElementModelToRoundOff) {
  constexpr double kRoundOff = 1e-10;  // relative to the largest displacement
  constexpr int kSteps = 400;
  const double thickness = 0.01;
  const data::Material mat = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(1e-3);
  const Mesh mesh = mesh_specimen(testing::rectangle(0.012, 0.006, thickness), ms);
  const Model model = build_model(mesh, mat, ms, thickness);
  const FeModel fe = assemble_fe(mesh, mat, thickness);
  const Eigen::VectorXd v0 = smooth_velocity(mesh);

  SimulationOptions opt = shared_options();
  opt.incident.mode = PlatenMode::none;
  opt.transmitted.mode = PlatenMode::none;
  opt.initial_vx.resize(model.num_nodes());
  opt.initial_vy.resize(model.num_nodes());
  for (int n = 0; n < model.num_nodes(); ++n) {
    opt.initial_vx[n] = v0[2 * model.vertex[n]];
    opt.initial_vy[n] = v0[2 * model.vertex[n] + 1];
  }
  const StableStep s = stable_time_step(model, opt);
  const double dt = 0.9 * s.limit_s;
  opt.time_step_s = dt;
  opt.end_time_s = kSteps * dt;
  opt.output_times_s = {kSteps * dt};
  const SimulationResult r = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.frames.size(), 1u);
  ASSERT_EQ(r.frames[0].step, kSteps);

  // The same central differences on the assembled FE model.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(v0.size()), v = v0;
  for (int k = 0; k < kSteps; ++k) {
    v += dt * (-(fe.K * u)).cwiseQuotient(fe.mass);
    u += dt * v;
  }
  const double scale = u.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  double worst = 0.0;
  std::map<int, std::pair<double, double>> first_copy;  // vertex -> displacement of a copy
  for (int n = 0; n < model.num_nodes(); ++n) {
    const int vtx = model.vertex[n];
    worst = std::max(worst, std::abs(r.frames[0].ux[n] - u[2 * vtx]) / scale);
    worst = std::max(worst, std::abs(r.frames[0].uy[n] - u[2 * vtx + 1]) / scale);
    // Copies of one vertex move as one node: bit-identical displacements.
    const auto [it, fresh] =
        first_copy.emplace(vtx, std::pair{r.frames[0].ux[n], r.frames[0].uy[n]});
    if (!fresh) {
      ASSERT_EQ(it->second.first, r.frames[0].ux[n]) << "node " << n;
      ASSERT_EQ(it->second.second, r.frames[0].uy[n]) << "node " << n;
    }
  }
  EXPECT_LT(worst, kRoundOff);
  std::printf("shared nodes vs FE: largest difference %.3g of the largest displacement\n", worst);
}

// Mean x-velocity of the nodes in 1 mm bins along the strip.
std::vector<double> velocity_profile(const Model& model, const Frame& frame, double x_min, int bins,
                                     double bin_m) {
  std::vector<double> sum(bins, 0.0), count(bins, 0.0);
  for (int i = 0; i < model.num_nodes(); ++i) {
    const int k = static_cast<int>((model.x0[i] - x_min) / bin_m);
    if (k < 0 || k >= bins) continue;
    sum[k] += frame.vx[i];
    count[k] += 1.0;
  }
  for (int k = 0; k < bins; ++k) sum[k] = count[k] > 0 ? sum[k] / count[k] : 0.0;
  return sum;
}

double front_position(const std::vector<double>& profile, double x_min, double bin_m,
                      double level) {
  for (int k = static_cast<int>(profile.size()) - 2; k >= 0; --k) {
    if (profile[k] >= level && profile[k + 1] < level) {
      const double w = (profile[k] - level) / (profile[k] - profile[k + 1]);
      return x_min + (k + 0.5 + w) * bin_m;
    }
  }
  return x_min;
}

TEST(SharedNodes, StrikingAStripSendsABarWaveAtTheBarSpeedWithAmplitudeRhoCV) {
  constexpr double kSpeedTolerance = 0.01;
  constexpr double kAmplitudeTolerance = 0.02;
  const double length = 0.2, height = 0.005, h = 1e-3, v0 = 1.0;
  const data::Material mat = testing::granite();
  const Model model = rectangle_model(length, height, h);
  const double c = std::sqrt(mat.youngs_modulus_Pa / mat.density_kg_m3);

  SimulationOptions opt = shared_options();
  const double t1 = 0.06 / c, t2 = 0.16 / c;
  opt.end_time_s = t2;
  opt.output_times_s = {t1, t2};
  opt.incident.mode = PlatenMode::prescribed_velocity;
  opt.incident.velocity_m_s = [&](double) { return v0; };
  opt.transmitted.mode = PlatenMode::none;
  const SimulationResult r = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.frames.size(), 2u);

  const double bin = 1e-3, x_min = -0.5 * length;
  const int bins = static_cast<int>(length / bin);
  const auto p1 = velocity_profile(model, r.frames[0], x_min, bins, bin);
  const auto p2 = velocity_profile(model, r.frames[1], x_min, bins, bin);
  const double x1 = front_position(p1, x_min, bin, 0.5 * v0);
  const double x2 = front_position(p2, x_min, bin, 0.5 * v0);
  const double speed = (x2 - x1) / (r.frames[1].time_s - r.frames[0].time_s);
  EXPECT_NEAR(speed / c, 1.0, kSpeedTolerance) << "front at " << x1 << " and " << x2;

  double sum = 0.0, area = 0.0;
  for (int b = 0; b < model.num_blocks; ++b) {
    const double xc = (model.x0[3 * b] + model.x0[3 * b + 1] + model.x0[3 * b + 2]) / 3.0;
    if (xc < x_min + 0.03 || xc > x2 - 0.03) continue;
    sum += r.frames[1].sxx[b] * model.volume[b];
    area += model.volume[b];
  }
  ASSERT_GT(area, 0.0);
  const double expected = -mat.density_kg_m3 * c * v0;
  EXPECT_NEAR(sum / area / expected, 1.0, kAmplitudeTolerance);
  std::printf("front speed %.5g c, amplitude %.5g rho c v, dt %.4g h / c\n", speed / c,
              sum / area / expected, r.time_step_s / (h / c));
}

SimulationOptions free_vibration(const Model& m, double amplitude_m_s) {
  SimulationOptions opt = shared_options();
  opt.incident.mode = PlatenMode::none;
  opt.transmitted.mode = PlatenMode::none;
  opt.initial_vx.resize(m.num_nodes());
  opt.initial_vy.resize(m.num_nodes());
  // Pseudo-random per vertex (all modes), equal on the copies of a vertex.
  std::vector<double> vx, vy;
  std::uint64_t s = 12345;
  for (int i = 0; i < m.num_nodes(); ++i) {
    const int v = m.vertex[i];
    while (static_cast<int>(vx.size()) <= v) {
      s = s * 6364136223846793005ull + 1442695040888963407ull;
      vx.push_back(amplitude_m_s * (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5));
      s = s * 6364136223846793005ull + 1442695040888963407ull;
      vy.push_back(amplitude_m_s * (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5));
    }
    opt.initial_vx[i] = vx[v];
    opt.initial_vy[i] = vy[v];
  }
  return opt;
}

TEST(SharedNodes, RunsBelowTheComputedLimitAndBlowsUpJustAboveIt) {
  constexpr double kBelow = 0.98, kAbove = 1.03;
  const Model m = rectangle_model(0.01, 0.005, 1e-3);
  SimulationOptions opt = free_vibration(m, 1.0);
  const StableStep s = stable_time_step(m, opt);
  opt.allow_unstable_time_step = true;
  opt.end_time_s = 3000 * s.limit_s;
  opt.time_step_s = kBelow * s.limit_s;
  const SimulationResult below = simulate(m, {}, {}, opt);
  EXPECT_TRUE(below.ok()) << below.message;
  opt.time_step_s = kAbove * s.limit_s;
  const SimulationResult above = simulate(m, {}, {}, opt);
  EXPECT_EQ(above.termination, Termination::diverged);
  EXPECT_LE(s.gershgorin_bound_s, s.limit_s * (1 + 1e-9));
}

TEST(SharedNodes, AStepOf1Point2TimesTheLimitIsRefused) {
  const Model m = rectangle_model(0.01, 0.005, 1e-3);
  SimulationOptions opt = free_vibration(m, 1.0);
  opt.end_time_s = 1e-6;
  const StableStep s = stable_time_step(m, opt);
  opt.time_step_s = 1.2 * s.limit_s;
  const SimulationResult r = simulate(m, {}, {}, opt);
  EXPECT_EQ(r.termination, Termination::time_step_refused);
  EXPECT_EQ(r.steps, 0);
  char limit[64];
  std::snprintf(limit, sizeof limit, "%.6g s", s.limit_s);
  EXPECT_NE(r.message.find(limit), std::string::npos) << r.message << " vs " << limit;
}

TEST(SharedNodes, TheStableStepIsAtLeast0Point3HOverCWithPlatens) {
  constexpr double kBar = 0.3;  // issue 4: stable steps no smaller than 0.3 h / c
  const double h = 1e-3;
  const Model m = rectangle_model(0.04, 0.01, h);
  const double c = std::sqrt(m.youngs_modulus_Pa / m.density_kg_m3);
  SimulationOptions opt = shared_options();
  opt.incident.mode = PlatenMode::prescribed_velocity;
  opt.incident.velocity_m_s = [](double) { return 1.0; };
  opt.transmitted.mode = PlatenMode::none;
  const StableStep shared = stable_time_step(m, opt);
  const StableStep springs = stable_time_step(m, 0.0, true);
  std::printf("stable step: shared nodes %.4g h / c, springs %.4g h / c (%d Lanczos iterations)\n",
              shared.limit_s / (h / c), springs.limit_s / (h / c), shared.lanczos_iterations);
  EXPECT_GE(shared.limit_s / (h / c), kBar);
  EXPECT_GT(shared.limit_s, springs.limit_s);
}

TEST(SharedNodes, FreeVibrationConservesEnergyOver20000Steps) {
  constexpr double kDriftTolerance = 1e-3;
  constexpr int kSteps = 20000;
  const Model m = rectangle_model(0.006, 0.003, 1e-3);
  SimulationOptions opt = shared_options();
  opt.incident.mode = PlatenMode::none;
  opt.transmitted.mode = PlatenMode::none;
  opt.initial_vx.resize(m.num_nodes());
  opt.initial_vy.resize(m.num_nodes());
  for (int i = 0; i < m.num_nodes(); ++i) {
    opt.initial_vx[i] = std::sin(300.0 * m.x0[i]) + 0.3 * std::cos(500.0 * m.y0[i]);
    opt.initial_vy[i] = 0.5 * std::cos(400.0 * m.x0[i]);
  }
  const StableStep s = stable_time_step(m, opt);
  opt.time_step_s = 0.9 * s.limit_s;
  opt.end_time_s = kSteps * opt.time_step_s;
  for (int k = 0; k <= 20; ++k) opt.output_times_s.push_back(k * (kSteps / 20) * opt.time_step_s);
  const SimulationResult r = simulate(m, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.frames.size(), 21u);
  const double e0 = r.frames.front().energy.mechanical_J();
  ASSERT_GT(e0, 0.0);
  double strain_seen = 0.0, worst = 0.0;
  for (const auto& f : r.frames) {
    EXPECT_NEAR(f.energy.mechanical_J() / e0, 1.0, kDriftTolerance) << "t = " << f.time_s;
    worst = std::max(worst, std::abs(f.energy.mechanical_J() / e0 - 1.0));
    strain_seen = std::max(strain_seen, f.energy.block_strain_J);
    EXPECT_EQ(f.energy.spring_J, 0.0);  // intact interfaces have no gap
  }
  EXPECT_GT(strain_seen, 0.1 * e0);
  std::printf("energy drift over %d steps: %.3g\n", kSteps, worst);
}

TEST(SharedNodes, TheScenarioKeyReachesTheSimulationOptions) {
  data::Scenario sc = data::load_scenario(std::string(KOLSKY_SOURCE_DIR) +
                                          "/data/scenarios/study/specimen-III.toml");
  EXPECT_EQ(scenario_simulation_options(sc).intact_interfaces, data::IntactInterfaces::springs);
  sc.intact_interfaces = data::IntactInterfaces::shared_nodes;
  EXPECT_EQ(scenario_simulation_options(sc).intact_interfaces,
            data::IntactInterfaces::shared_nodes);
}

// Eq. (5) by hand (PAPER.md): tau = tau_HEL (a + b exp(-k P / P_HEL)), floored at 0, with
// P_HEL = HEL (1 + nu) / (3 (1 - nu)) and tau_HEL = HEL (1 - 2 nu) / (2 (1 - nu)).
double eq5_by_hand(const data::ExtendedMohrCoulombStrength& s, double nu, double p) {
  const double p_hel = s.hel_Pa * (1.0 + nu) / (3.0 * (1.0 - nu));
  const double tau_hel = s.hel_Pa * (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
  return std::max(0.0, tau_hel * (s.a + s.b * std::exp(-s.k * p / p_hel)));
}

TEST(SharedNodes, TheShearStrengthBoundNeverExceedsEq5AndIsTightUnderCompression) {
  // Relative agreement of the by-hand Eq. 5 with the library's (different operation order).
  constexpr double kByHandTolerance = 1e-12;
  // Useful: from P = 0 to P_HEL / 2 the bound is within 3 % of the strength (the study's law
  // rises by 21 % per P_HEL / 10 at P = 0; the table has steps of P_HEL / 1024).
  constexpr double kTightness = 0.03;
  data::Material mat = testing::granite();
  for (const data::ExtendedMohrCoulombStrength law :
       {data::ExtendedMohrCoulombStrength{1.15, -1.06, 1.78, 4.5e9},  // study: rising with P
        data::ExtendedMohrCoulombStrength{0.3, 0.9, 2.5, 3.0e9}}) {   // falling with P
    mat.strength = law;
    const detail::ShearStrengthBound bound(mat);
    const double p_hel = law.hel_Pa * (1.0 + mat.poisson_ratio) / (3.0 * (1.0 - mat.poisson_ratio));
    int tight = 0, compressive = 0;
    for (int i = 0; i <= 200000; ++i) {
      const double p = p_hel * (-2.0 + 8.0 * i / 200000.0);  // -2 P_HEL .. 6 P_HEL
      const double exact = eq5_by_hand(law, mat.poisson_ratio, p);
      const double b = bound.at(p);
      ASSERT_LE(b, exact * (1.0 - kByHandTolerance) + 1e-300) << "P = " << p;
      ASSERT_LE(b, spring_shear_strength_Pa(mat, p)) << "P = " << p;
      ASSERT_GE(b, 0.0);
      if (p >= 0.0 && p <= 0.5 * p_hel) {
        ++compressive;
        tight += b >= (1.0 - kTightness) * exact ? 1 : 0;
      }
    }
    EXPECT_EQ(tight, compressive);
  }
  // Eq. (4): no bound (its check has no exp()).
  mat.strength = data::LinearPressureStrength{30e6, 0.6};
  EXPECT_EQ(detail::ShearStrengthBound(mat).at(10e6), 0.0);
}

TEST(SharedNodes, TheBreakingCheckFindsTheEdgesThatEqs3To6FindByHand) {
  data::Material mat = testing::granite();
  const data::ExtendedMohrCoulombStrength law{1.15, -1.06, 1.78, 4.5e9};
  mat.strength = law;
  const Model m = rectangle_model(0.02, 0.01, 0.002);
  // Block stresses pseudo-random around states near failure: a compressive mean of 0 to
  // 400 MPa (Eq. 5 gives 146 to 590 MPa there), normal deviations up to +-3.9 f_t and shear up
  // to +-600 MPa, so that edges fail in tension, in shear, and many do not (with +-300 MPa one
  // edge of 177 failed in shear, and none once the mesh was renumbered).
  std::vector<double> stress(3 * static_cast<std::size_t>(m.num_blocks));
  std::uint64_t seed = 12345;
  auto uniform = [&]() {  // in [0, 1)
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) / 9007199254740992.0;
  };
  for (int b = 0; b < m.num_blocks; ++b) {
    const double mean = -400e6 * uniform();
    stress[3 * b + 0] = mean + 1.3 * mat.tensile_strength_Pa * (2.0 * uniform() - 1.0) * 3.0;
    stress[3 * b + 1] = mean + 1.3 * mat.tensile_strength_Pa * (2.0 * uniform() - 1.0) * 3.0;
    stress[3 * b + 2] = 600e6 * (2.0 * uniform() - 1.0);
  }
  std::vector<int> expected;
  int tension = 0, shear = 0;
  for (int e = 0; e < m.num_edges; ++e) {
    const int a = m.edge_block_a[e], b = m.edge_block_b[e];
    double s[3];
    for (int c = 0; c < 3; ++c) s[c] = 0.5 * (stress[3 * a + c] + stress[3 * b + c]);
    const double nx = m.edge_nx[e], ny = m.edge_ny[e];
    const double tx = s[0] * nx + s[2] * ny, ty = s[2] * nx + s[1] * ny;
    const double sigma_n = tx * nx + ty * ny, tau = -tx * ny + ty * nx;
    // Eq. (6) pressure of each block, -(s_xx + s_yy + s_zz) / 3 with s_zz = nu (s_xx + s_yy) in
    // plane strain and 0 in plane stress, averaged over the two blocks.
    const double zz = m.plane == data::PlaneModel::plane_strain ? m.poisson_ratio : 0.0;
    const double p = 0.5 * (-(1.0 + zz) * (stress[3 * a] + stress[3 * a + 1]) / 3.0 -
                            (1.0 + zz) * (stress[3 * b] + stress[3 * b + 1]) / 3.0);
    if (sigma_n > mat.tensile_strength_Pa) {
      expected.push_back(e);
      ++tension;
    } else if (std::abs(tau) > eq5_by_hand(law, mat.poisson_ratio, p)) {
      expected.push_back(e);
      ++shear;
    }
  }
  ASSERT_GT(tension, 0);
  ASSERT_GT(shear, 0);
  ASSERT_LT(static_cast<int>(expected.size()), m.num_edges);
  std::printf("breaking check: %d edges, %d fail in tension, %d in shear (by hand)\n", m.num_edges,
              tension, shear);
  for (const int threads : {1, 2}) {
    FractureState state(m);
    detail::BreakScratch scratch;
    std::vector<CrackEvent> events;
    const std::vector<int> broken =
        detail::break_shared_edges(m, mat, detail::ShearStrengthBound(mat), 0.0, stress.data(),
                                   &state, &scratch, &events, threads);
    EXPECT_EQ(broken, expected) << threads << " threads";
    EXPECT_EQ(events.size(), 2 * expected.size());
  }
}

// The per-block screen of the breaking check (shared_nodes.h BlockScreen) may skip only edges
// that cannot fail. With every block at uniaxial stress s along an edge's normal n (sigma =
// s n n^T), that edge sees sigma_n = s, the screen's sigma_1 bound is tight; in pure shear
// tau (n t^T + t n^T) it sees tau at P = 0, the screen's R bound is tight. So a state 1e-12
// above the strength must break the edge and one 1e-12 below must not.
TEST(SharedNodes, TheBreakingScreenSkipsNoEdgeAHairAboveTheStrength) {
  data::Material mat = testing::granite();
  const data::ExtendedMohrCoulombStrength law{1.15, -1.06, 1.78, 4.5e9};
  mat.strength = law;
  const Model m = rectangle_model(0.02, 0.01, 0.002);
  const double f_t = mat.tensile_strength_Pa;
  const double tau_0 = eq5_by_hand(law, mat.poisson_ratio, 0.0);
  struct Case {
    double normal_Pa, shear_Pa;
    bool breaks;
  };
  const Case cases[] = {{f_t * (1.0 + 1e-12), 0.0, true},
                        {f_t * (1.0 - 1e-12), 0.0, false},
                        {0.0, tau_0 * (1.0 + 1e-12), true},
                        {0.0, tau_0 * (1.0 - 1e-12), false}};
  int checked = 0;
  for (int e = 0; e < m.num_edges; e += 7) {
    const double nx = m.edge_nx[e], ny = m.edge_ny[e], tx = -ny, ty = nx;
    for (const Case& c : cases) {
      const double sxx = c.normal_Pa * nx * nx + 2.0 * c.shear_Pa * nx * tx;
      const double syy = c.normal_Pa * ny * ny + 2.0 * c.shear_Pa * ny * ty;
      const double sxy = c.normal_Pa * nx * ny + c.shear_Pa * (nx * ty + ny * tx);
      std::vector<double> stress(3 * static_cast<std::size_t>(m.num_blocks));
      for (int b = 0; b < m.num_blocks; ++b) {
        stress[3 * b] = sxx;
        stress[3 * b + 1] = syy;
        stress[3 * b + 2] = sxy;
      }
      FractureState state(m);
      detail::BreakScratch scratch;
      std::vector<CrackEvent> events;
      const std::vector<int> broken =
          detail::break_shared_edges(m, mat, detail::ShearStrengthBound(mat), 0.0, stress.data(),
                                     &state, &scratch, &events, 1);
      EXPECT_EQ(std::binary_search(broken.begin(), broken.end(), e), c.breaks)
          << "edge " << e << ", normal " << c.normal_Pa << " Pa, shear " << c.shear_Pa << " Pa";
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

}  // namespace
}  // namespace kolsky::solver
