// Spring breaking criteria (PAPER.md Eqs. 3-6) on a pair of blocks joined along x = 0, and the
// linear softening law, against values computed here by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kolsky/solver/fracture.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

constexpr double kCriterionTolerance = 0.02;  // issue 5: within 2 % of Eqs. (4), (5)
constexpr double kRampStep = 2e-4;            // load increment, relative to the expected value
constexpr double kRoundOff = 1e-9;

// Block a: (-h, 0), (0, -h), (0, h); block b: (0, -h), (h, 0), (0, h). Shared edge x = 0,
// length 2 h, both altitudes onto it h.
struct Pair {
  double h = 1e-3, thickness = 0.01;
  data::Material material = testing::granite();
  data::MeshSettings settings;
  Model model;

  explicit Pair(data::PlaneModel plane = data::PlaneModel::plane_stress) {
    settings.plane = plane;
    Mesh mesh;
    mesh.vertices = {{-h, 0.0}, {0.0, -h}, {0.0, h}, {h, 0.0}};
    mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
    mesh.x_min = -h;
    mesh.x_max = h;
    model = build_model(mesh, material, settings, thickness);
  }
  bool in_b(int node) const { return node / 3 == model.edge_block_b[0]; }
  // Homogeneous in-plane strain eps (xx = yy) on both blocks plus a rigid translation of
  // block b by (dx, dy).
  void displacement(double eps, double dx, double dy, std::vector<double>* ux,
                    std::vector<double>* uy) const {
    ux->assign(model.num_nodes(), 0.0);
    uy->assign(model.num_nodes(), 0.0);
    for (int n = 0; n < model.num_nodes(); ++n) {
      (*ux)[n] = eps * model.x0[n] + (in_b(n) ? dx : 0.0);
      (*uy)[n] = eps * model.y0[n] + (in_b(n) ? dy : 0.0);
    }
  }
  // Plane stress: sigma_xx = sigma_yy = E eps / (1 - nu); P = -2 sigma / 3.
  double strain_for_pressure(double p) const {
    const double E = material.youngs_modulus_Pa, nu = material.poisson_ratio;
    return -1.5 * p * (1.0 - nu) / E;
  }
  // Hand value of the stiffness per area of the shared edge's semi-springs.
  double normal_stiffness_Pa_m() const {
    const double E = material.youngs_modulus_Pa, nu = material.poisson_ratio;
    return ModelOptions{}.penalty * E / (1.0 - nu * nu) / h;
  }
  double shear_stiffness_Pa_m() const {
    const double E = material.youngs_modulus_Pa, nu = material.poisson_ratio;
    return ModelOptions{}.penalty * E / (2.0 * (1.0 + nu)) / h;
  }
};

TEST(Fracture, PairSharesOneEdgeWithNormalAlongX) {
  const Pair pair;
  ASSERT_EQ(pair.model.num_edges, 1);
  EXPECT_NEAR(std::abs(pair.model.edge_nx[0]), 1.0, kRoundOff);
}

TEST(Fracture, BlockPressureIsEq6OfTheVolumeChange) {
  const double eps = -1e-4;  // in-plane isotropic strain
  const data::Material mat = testing::granite();
  const double E = mat.youngs_modulus_Pa, nu = mat.poisson_ratio;
  const double K = E / (3.0 * (1.0 - 2.0 * nu));
  // Plane strain: eps_vol = 2 eps; sigma_xx = sigma_yy = E eps / ((1 + nu)(1 - 2 nu)).
  const double s_strain = E * eps / ((1.0 + nu) * (1.0 - 2.0 * nu));
  EXPECT_NEAR(block_pressure_Pa(s_strain, s_strain, data::PlaneModel::plane_strain, nu),
              -K * 2.0 * eps, 1e-9 * K * std::abs(eps));
  // Plane stress: eps_zz = -2 nu eps / (1 - nu).
  const double s_stress = E * eps / (1.0 - nu);
  const double eps_vol = 2.0 * eps - 2.0 * nu * eps / (1.0 - nu);
  EXPECT_NEAR(block_pressure_Pa(s_stress, s_stress, data::PlaneModel::plane_stress, nu),
              -K * eps_vol, 1e-9 * K * std::abs(eps));
}

TEST(Fracture, SpringStressesOfARigidOpeningAndSlip) {
  const Pair pair;
  const double nx = pair.model.edge_nx[0];
  const double open = 1e-8, slip = 2e-8;
  std::vector<double> ux, uy;
  // Block b moves by `open` along the normal out of a and `slip` along the tangent (-ny, nx).
  pair.displacement(0.0, open * nx, slip * nx, &ux, &uy);
  SpringStresses st;
  spring_stresses(pair.model, ux.data(), uy.data(), &st);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(st.normal_Pa[k], pair.normal_stiffness_Pa_m() * open,
                1e-9 * pair.normal_stiffness_Pa_m() * open);
    EXPECT_NEAR(st.shear_Pa[k], pair.shear_stiffness_Pa_m() * slip,
                1e-9 * pair.shear_stiffness_Pa_m() * slip);
    EXPECT_NEAR(st.pressure_Pa[k], 0.0, 1e-6);
  }
}

// Opens block b until the springs break; returns the normal stress at the break.
double tension_break_stress(const Pair& pair, double* stress_before) {
  FractureState state(pair.model);
  SpringStresses scratch;
  std::vector<CrackEvent> events;
  std::vector<double> ux, uy;
  const double expected_open = pair.material.tensile_strength_Pa / pair.normal_stiffness_Pa_m();
  const double nx = pair.model.edge_nx[0];
  *stress_before = 0.0;
  for (int i = 1; i < 20000; ++i) {
    const double open = i * kRampStep * expected_open;
    pair.displacement(0.0, open * nx, 0.0, &ux, &uy);
    if (update_fracture(pair.model, pair.material, i, ux.data(), uy.data(), nullptr, nullptr, 0.0,
                        &state, &scratch, &events) > 0) {
      EXPECT_EQ(events.front().mode, FractureMode::tension);
      return events.front().normal_stress_Pa;
    }
    SpringStresses st;
    spring_stresses(pair.model, ux.data(), uy.data(), &st);
    *stress_before = st.normal_Pa[0];
  }
  return 0.0;
}

TEST(Fracture, TensionBreaksAtTheTensileStrengthAndNotBefore) {
  Pair pair;
  pair.material.strength = data::LinearPressureStrength{30e6, 0.5};
  double before = 0.0;
  const double at_break = tension_break_stress(pair, &before);
  const double ft = pair.material.tensile_strength_Pa;
  EXPECT_NEAR(at_break, ft, kCriterionTolerance * ft);
  EXPECT_LT(before, ft);
  EXPECT_GT(before, (1.0 - kCriterionTolerance) * ft);
}

// Compresses the pair to pressure p, then slides block b until a spring breaks; returns the
// shear stress at the break and checks the mode and the pressure seen.
double shear_break_stress(const Pair& pair, double p, double expected_tau) {
  FractureState state(pair.model);
  SpringStresses scratch;
  std::vector<CrackEvent> events;
  std::vector<double> ux, uy;
  const double eps = pair.strain_for_pressure(p);
  const double nx = pair.model.edge_nx[0];
  const double expected_slip = expected_tau / pair.shear_stiffness_Pa_m();
  for (int i = 1; i < 20000; ++i) {
    const double slip = i * kRampStep * expected_slip;
    pair.displacement(eps, 0.0, slip * nx, &ux, &uy);
    if (update_fracture(pair.model, pair.material, i, ux.data(), uy.data(), nullptr, nullptr, 0.0,
                        &state, &scratch, &events) > 0) {
      EXPECT_EQ(events.front().mode, FractureMode::shear);
      EXPECT_NEAR(events.front().pressure_Pa, p, 1e-6 * std::max(p, 1e6));
      return events.front().shear_stress_Pa;
    }
  }
  return 0.0;
}

TEST(Fracture, ConfinedShearFollowsExtendedMohrCoulombEq5) {
  Pair pair;
  const double hel = 4.5e9, a = 1.15, b = -1.06, k = 1.78;
  pair.material.strength = data::ExtendedMohrCoulombStrength{a, b, k, hel};
  const double nu = pair.material.poisson_ratio;
  const double p_hel = hel * (1.0 + nu) / (3.0 * (1.0 - nu));
  const double tau_hel = 0.5 * hel * (1.0 - 2.0 * nu) / (1.0 - nu);
  for (const double p_star : {0.0, 0.5, 1.0, 2.0}) {
    const double expected = tau_hel * (a + b * std::exp(-k * p_star));
    const double tau = shear_break_stress(pair, p_star * p_hel, expected);
    EXPECT_NEAR(tau, expected, kCriterionTolerance * expected) << "P* = " << p_star;
  }
}

TEST(Fracture, ConfinedShearFollowsLinearPressureModelEq4) {
  Pair pair;
  const double tau0 = 20e6, alpha = 0.8;
  pair.material.strength = data::LinearPressureStrength{tau0, alpha};
  for (const double p : {0.0, 50e6, 100e6, 200e6}) {
    const double expected = tau0 + alpha * p;
    const double tau = shear_break_stress(pair, p, expected);
    EXPECT_NEAR(tau, expected, kCriterionTolerance * expected) << "P = " << p;
  }
}

// BreakingTraction::block_stress: both blocks under one homogeneous stress (no relative
// motion, the springs unstretched), ramped until the check fires. Plane stress, by hand:
// uniaxial eps_xx = eps (eps_yy = -nu eps) gives sigma_xx = E eps; eps_xx = eps_yy = e and
// gamma_xy = g give sigma_xx = sigma_yy = E e / (1 - nu), sigma_xy = G g, so the shared edge
// (normal along x) sees sigma_xx in tension and sigma_xy in shear at P = -2 sigma_xx / 3.
struct BlockTractionBreak {
  CrackEvent event;
  double hand_before_Pa = 0.0, hand_at_Pa = 0.0;  // the ramped stress by hand
};
BlockTractionBreak block_traction_break(const Pair& pair, double e, double expected, bool shear) {
  const double E = pair.material.youngs_modulus_Pa, nu = pair.material.poisson_ratio;
  const double G = E / (2.0 * (1.0 + nu));
  FractureState state(pair.model);
  SpringStresses scratch;
  std::vector<CrackEvent> events;
  std::vector<double> ux(pair.model.num_nodes()), uy(pair.model.num_nodes());
  BlockTractionBreak out;
  for (int i = 1; i < 20000; ++i) {
    // sigma_xx, or sigma_xy in shear; half a step off, so that no step lands on the strength
    // itself (the check fires when it is exceeded).
    const double load = (i - 0.5) * kRampStep * expected;
    const double eps = shear ? e : load / E, g = shear ? load / G : 0.0;
    for (int n = 0; n < pair.model.num_nodes(); ++n) {
      const double x = pair.model.x0[n], y = pair.model.y0[n];
      ux[n] = eps * x + 0.5 * g * y;
      uy[n] = (shear ? eps : -nu * eps) * y + 0.5 * g * x;
    }
    if (update_fracture(pair.model, pair.material, i, ux.data(), uy.data(), nullptr, nullptr, 0.0,
                        &state, &scratch, &events, 1, data::BreakingTraction::block_stress) > 0) {
      out.event = events.front();
      out.hand_at_Pa = load;
      return out;
    }
    out.hand_before_Pa = load;
  }
  ADD_FAILURE() << "no break";
  return out;
}

TEST(Fracture, BlockTractionTensionBreaksAtTheTensileStrengthAndNotBefore) {
  Pair pair;
  pair.material.strength = data::LinearPressureStrength{30e6, 0.5};
  const double ft = pair.material.tensile_strength_Pa;
  const BlockTractionBreak r = block_traction_break(pair, 0.0, ft, false);
  EXPECT_EQ(r.event.mode, FractureMode::tension);
  EXPECT_NEAR(r.event.normal_stress_Pa, ft, kCriterionTolerance * ft);
  EXPECT_NEAR(r.hand_at_Pa, ft, kCriterionTolerance * ft);
  EXPECT_LT(r.hand_before_Pa, ft);
  // The traction compared is the blocks', not the unstretched springs' (0); the energy of the
  // break is what the spring held: none.
  EXPECT_NEAR(r.event.normal_stress_Pa, r.hand_at_Pa, kRoundOff * ft);
  EXPECT_EQ(r.event.energy_J, 0.0);
}

TEST(Fracture, BlockTractionConfinedShearFollowsEq5AndEq4) {
  for (const bool eq5 : {true, false}) {
    Pair pair;
    const double hel = 4.5e9, a = 1.15, b = -1.06, k = 1.78, tau0 = 20e6, alpha = 0.8;
    const double nu = pair.material.poisson_ratio;
    const double p_hel = hel * (1.0 + nu) / (3.0 * (1.0 - nu));
    const double tau_hel = 0.5 * hel * (1.0 - 2.0 * nu) / (1.0 - nu);
    if (eq5) {
      pair.material.strength = data::ExtendedMohrCoulombStrength{a, b, k, hel};
    } else {
      pair.material.strength = data::LinearPressureStrength{tau0, alpha};
    }
    for (const double p_star : {0.0, 0.5, 1.0, 2.0}) {
      const double p = p_star * p_hel;
      const double expected = eq5 ? tau_hel * (a + b * std::exp(-k * p_star)) : tau0 + alpha * p;
      const BlockTractionBreak r =
          block_traction_break(pair, pair.strain_for_pressure(p), expected, true);
      EXPECT_EQ(r.event.mode, FractureMode::shear) << "P* = " << p_star;
      EXPECT_NEAR(r.event.pressure_Pa, p, 1e-6 * std::max(p, 1e6)) << "P* = " << p_star;
      EXPECT_NEAR(std::abs(r.event.shear_stress_Pa), expected, kCriterionTolerance * expected)
          << (eq5 ? "Eq. 5" : "Eq. 4") << ", P* = " << p_star;
      EXPECT_NEAR(r.hand_at_Pa, expected, kCriterionTolerance * expected);
      EXPECT_LT(r.hand_before_Pa, expected);
      EXPECT_EQ(r.event.energy_J, 0.0) << "the unstretched spring held no energy";
    }
  }
}

TEST(Fracture, ShearStrengthIsNeverNegative) {
  data::Material mat = testing::granite();
  mat.strength = data::LinearPressureStrength{1e6, 1.0};
  EXPECT_EQ(spring_shear_strength_Pa(mat, -5e6), 0.0);
  EXPECT_EQ(breaking_mode(mat, -1e6, 1.0, -5e6), FractureMode::shear);
  EXPECT_EQ(breaking_mode(mat, -1e6, 0.0, -5e6), FractureMode::none);
}

TEST(Fracture, BrittleEnergyIsTheSpringEnergyAtTheBreak) {
  Pair pair;
  pair.material.strength = data::LinearPressureStrength{30e6, 0.5};
  FractureState state(pair.model);
  SpringStresses scratch;
  std::vector<CrackEvent> events;
  std::vector<double> ux, uy;
  const double open = 1.5 * pair.material.tensile_strength_Pa / pair.normal_stiffness_Pa_m();
  pair.displacement(0.0, open * pair.model.edge_nx[0], 0.0, &ux, &uy);
  ASSERT_EQ(update_fracture(pair.model, pair.material, 0.0, ux.data(), uy.data(), nullptr, nullptr,
                            0.0, &state, &scratch, &events),
            2);
  // Each semi-spring: area t L / 2 = t h, energy k A open^2 / 2.
  const double area = pair.thickness * pair.h;
  const double expected = 2.0 * 0.5 * pair.normal_stiffness_Pa_m() * area * open * open;
  EXPECT_NEAR(state.dissipated_J, expected, 1e-9 * expected);
  EXPECT_EQ(state.num_broken(), 2);
  double x = 0, y = 0;
  spring_position(pair.model, events[0].spring, &x, &y);
  EXPECT_NEAR(x, 0.0, kRoundOff);
  EXPECT_NEAR(std::abs(y), 0.9 * pair.h, kRoundOff);  // 5 % in from a vertex at |y| = h
}

TEST(Fracture, SofteningLawDissipatesTheFractureEnergy) {
  const SofteningLaw law{12.8e6, 4.0e15, 100.0};
  const double d0 = 12.8e6 / 4.0e15, df = 2.0 * 100.0 / 12.8e6;
  EXPECT_FALSE(law.brittle());
  EXPECT_NEAR(law.onset_separation_m(), d0, 1e-12 * d0);
  EXPECT_NEAR(law.full_separation_m(), df, 1e-12 * df);
  EXPECT_EQ(law.damage(0.5 * d0), 0.0);
  EXPECT_EQ(law.damage(df), 1.0);
  // Halfway down the softening branch the traction is half the strength.
  const double mid = 0.5 * (d0 + df);
  EXPECT_NEAR(law.traction_Pa(mid, mid), 0.5 * 12.8e6, 1e-9 * 12.8e6);
  // Monotonic opening: the work of the traction (trapezoid rule) is G.
  const int n = 200000;
  double work = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x0 = df * i / n, x1 = df * (i + 1) / n;
    work += 0.5 * (law.traction_Pa(x0, x0) + law.traction_Pa(x1, x1)) * (x1 - x0);
  }
  EXPECT_NEAR(work, 100.0, 1e-3 * 100.0);
  EXPECT_NEAR(law.dissipated_J_m2(df), 100.0, 1e-9 * 100.0);
  // Unloading from the middle keeps the secant energy; dissipated = area between.
  const double held = 0.5 * law.traction_Pa(mid, mid) * mid;
  const double to_mid = 0.5 * 12.8e6 * d0 + 0.5 * (12.8e6 + 0.5 * 12.8e6) * (mid - d0);
  EXPECT_NEAR(law.dissipated_J_m2(mid), to_mid - held, 1e-9 * 100.0);
}

TEST(Fracture, SofteningWithTooLittleEnergyIsBrittle) {
  const SofteningLaw law{12.8e6, 4.0e15, 1e-6};
  EXPECT_TRUE(law.brittle());
  EXPECT_EQ(law.damage(law.onset_separation_m() * 1.0001), 1.0);
}

// Block b moved along the edge normal by `open` from the last step's `open_before` over dt:
// its displacement and the velocity v_{n-1/2} that took it there.
struct Opening {
  std::vector<double> ux, uy, vx, vy;
};
Opening opening_step(const Pair& pair, double open_before, double open, double dt) {
  Opening o;
  const double nx = pair.model.edge_nx[0];
  pair.displacement(0.0, open * nx, 0.0, &o.ux, &o.uy);
  pair.displacement(0.0, (open - open_before) / dt * nx, 0.0, &o.vx, &o.vy);
  return o;
}

// The springs mode's softening dissipation (fracture.h): a jump from below the onset to the
// middle of the softening branch in one step releases (1 - w) K A d' d / 2 per semi-spring with
// d' the opening before the step (from the velocities), not the one-point (1 - w) K A d^2 / 2;
// a monotonic opening in fine steps sums to G A.
TEST(Fracture, SofteningDissipatesByTheTrapezoidFormAndGTimesTheAreaOverAFullOpening) {
  Pair pair;
  pair.material.strength = data::LinearPressureStrength{1e9, 0.0};  // tension only
  pair.material.fracture_energy_I_J_m2 = 50.0;
  const double K = pair.normal_stiffness_Pa_m(), f = pair.material.tensile_strength_Pa;
  const double G = *pair.material.fracture_energy_I_J_m2, d0 = f / K, df = 2.0 * G / f;
  const double area = pair.thickness * pair.h;  // per semi-spring: t L / 2, L = 2 h
  const double dt = 1e-8;
  {
    FractureState state(pair.model);
    SpringStresses scratch;
    std::vector<CrackEvent> events;
    const double before = 0.5 * d0, after = 0.5 * (d0 + df);
    Opening o = opening_step(pair, 0.0, before, dt);
    ASSERT_EQ(update_fracture(pair.model, pair.material, 0.0, o.ux.data(), o.uy.data(), o.vx.data(),
                              o.vy.data(), dt, &state, &scratch, &events),
              0);
    o = opening_step(pair, before, after, dt);
    ASSERT_EQ(update_fracture(pair.model, pair.material, dt, o.ux.data(), o.uy.data(), o.vx.data(),
                              o.vy.data(), dt, &state, &scratch, &events),
              2);
    const double traction = f * (df - after) / (df - d0);  // the law at `after`
    const double w = traction / (K * after);
    const double expected = 0.5 * (1.0 - w) * K * area * before * after;
    for (const CrackEvent& ev : events) {
      EXPECT_NEAR(state.weight[ev.spring], w, 1e-6);
      EXPECT_NEAR(ev.energy_J, expected, 1e-6 * expected);
    }
  }
  FractureState state(pair.model);
  SpringStresses scratch;
  std::vector<CrackEvent> events;
  const int steps = 20000;
  double open_before = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double open = 1.1 * df * i / steps;
    const Opening o = opening_step(pair, open_before, open, dt);
    update_fracture(pair.model, pair.material, i * dt, o.ux.data(), o.uy.data(), o.vx.data(),
                    o.vy.data(), dt, &state, &scratch, &events);
    open_before = open;
  }
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(state.weight[0], 0.0f);
  EXPECT_EQ(state.weight[1], 0.0f);
  EXPECT_NEAR(state.dissipated_J, 2.0 * G * area, 1e-3 * 2.0 * G * area);
}

}  // namespace
}  // namespace kolsky::solver
