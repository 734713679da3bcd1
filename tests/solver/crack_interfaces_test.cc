// The crack interfaces of the shared-nodes mode (solver/src/crack_interfaces.h, issue 5): the
// extrinsic cohesive law's traction, damage and dissipated energy of one semi-spring against the
// bilinear law written out by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "solver_detail.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

// The weight is stored as a float: traction to this fraction of the strength.
constexpr double kTractionTolerance = 1e-6;
// Dissipation summed over kIncrements damage increments against the integral (first order in
// the increment).
constexpr double kDissipationTolerance = 1e-3;
constexpr int kIncrements = 20000;
// Friction work over a slide of 4000 steps against mu N slip (the first steps' trapezoid).
constexpr double kFrictionTolerance = 1e-3;

constexpr double kH = 1e-3, kThickness = 0.01;
constexpr double kContactPenalty = 0.25;  // P_c of SharedNodesOptions

// Two 1 mm squares side by side (x in [-h, h]), two triangles each: one vertical edge at x = 0.
Mesh two_squares() {
  Mesh m;
  for (int j = 0; j <= 1; ++j) {
    for (int i = 0; i <= 2; ++i) m.vertices.push_back({(i - 1) * kH, j * kH});
  }
  auto v = [](int i, int j) { return j * 3 + i; };
  for (int i = 0; i < 2; ++i) {
    m.triangles.push_back({v(i, 0), v(i + 1, 0), v(i + 1, 1)});
    m.triangles.push_back({v(i, 0), v(i + 1, 1), v(i, 1)});
  }
  m.x_min = -kH;
  m.x_max = kH;
  return m;
}

struct TwoSquares {
  Model model;
  int edge = -1;
};

TwoSquares two_squares_model(const data::Material& mat) {
  TwoSquares s;
  s.model = build_model(two_squares(), mat, testing::mesh_settings(kH), kThickness);
  for (int e = 0; e < s.model.num_edges; ++e) {
    const int a = s.model.edge_block_a[e], ja = s.model.edge_local_a[e];
    if (std::abs(s.model.edge_nx[e]) > 0.99 && std::abs(s.model.x0[3 * a + ja]) < 1e-12) s.edge = e;
  }
  return s;
}

// Block b's copies displaced rigidly by `normal` along the edge normal and `slip` along the
// tangent t = (-n_y, n_x), block a's at rest: every semi-spring of the edge separates so.
void separate(const Model& m, int e, double normal, double slip, std::vector<double>* ux,
              std::vector<double>* uy) {
  ux->assign(m.num_nodes(), 0.0);
  uy->assign(m.num_nodes(), 0.0);
  const double nx = m.edge_nx[e], ny = m.edge_ny[e];
  const int b = m.edge_block_b[e];
  for (int i = 0; i < 3; ++i) {
    (*ux)[3 * b + i] = normal * nx - slip * ny;
    (*uy)[3 * b + i] = normal * ny + slip * nx;
  }
}

struct Traction {
  double normal_Pa, shear_Pa;
};

// One add_forces call at the given separation (at time_s); the traction on block b's side
// (force / area, tension positive).
Traction step(detail::CrackInterfaces& coh, const Model& m, int e, double normal, double slip,
              FractureState* st, double time_s = 0.0) {
  std::vector<double> ux, uy;
  separate(m, e, normal, slip, &ux, &uy);
  std::vector<double> fx(m.num_nodes(), 0.0), fy(m.num_nodes(), 0.0);
  coh.add_forces(time_s, ux.data(), uy.data(), nullptr, nullptr, 0.0, st, fx.data(), fy.data());
  double Fx = 0.0, Fy = 0.0;
  const int b = m.edge_block_b[e];
  for (int i = 0; i < 3; ++i) {
    Fx += fx[3 * b + i];
    Fy += fy[3 * b + i];
  }
  const double area = 0.5 * m.thickness_m * m.edge_length[e];
  const double nx = m.edge_nx[e], ny = m.edge_ny[e];
  // The force on b pulls it back: traction = -F / A.
  return {-(Fx * nx + Fy * ny) / area, -(-Fx * ny + Fy * nx) / area};
}

// The cohesive springs alone (no contact pairs) at the shared mode's stiffness.
detail::CrackInterfaceSettings cohesive_only(const Model& m) {
  detail::CrackInterfaceSettings s;
  s.stiffness_scale = kContactPenalty / m.spring_penalty;
  s.contact = false;
  return s;
}

// Granite that fails in tension only (shear strength 1 GPa) and softens with G_I = 50 J/m^2.
data::Material opening_softens() {
  data::Material mat = testing::granite();
  mat.strength = data::LinearPressureStrength{1e9, 0.0};
  mat.fracture_energy_I_J_m2 = 50.0;
  return mat;
}

CrackEvent onset(int spring, FractureMode mode) {
  CrackEvent ev;
  ev.spring = spring;
  ev.mode = mode;
  ev.pressure_Pa = 0.0;
  return ev;
}

TEST(Cohesive, OpeningFollowsTheBilinearLawAndDissipatesGByHand) {
  const data::Material mat = opening_softens();
  const TwoSquares s = two_squares_model(mat);
  ASSERT_GE(s.edge, 0);
  const Model& m = s.model;
  const int e = s.edge, sp = 2 * e;
  detail::CrackInterfaces coh(m, mat, cohesive_only(m));
  FractureState st(m);
  st.intact[sp] = 0;
  coh.start(onset(sp, FractureMode::tension), &st);
  ASSERT_EQ(st.weight[sp], 1.0f);
  ASSERT_EQ(st.softening, std::vector<int>{sp});

  // By hand: k_c = P_c M / h (the springs' stiffness per area with P_c for P; plane stress
  // M = E / (1 - nu^2), h = 1 mm the altitude of both blocks onto the edge).
  const double M = mat.youngs_modulus_Pa / (1.0 - mat.poisson_ratio * mat.poisson_ratio);
  const double k = kContactPenalty * M / kH;
  const double f = mat.tensile_strength_Pa, G = *mat.fracture_energy_I_J_m2;
  const double d0 = f / k, df = 2.0 * G / f;
  ASSERT_LT(d0, df);
  auto law = [&](double delta) {  // traction on the monotonic envelope
    if (delta <= d0) return k * delta;
    if (delta >= df) return 0.0;
    return f * (df - delta) / (df - d0);
  };
  auto dissipated = [&](double delta) {  // area under the law minus the secant energy, per area
    if (delta <= d0) return 0.0;
    if (delta >= df) return G;
    const double T = law(delta);
    return 0.5 * f * d0 + 0.5 * (f + T) * (delta - d0) - 0.5 * T * delta;
  };
  const double area = 0.5 * m.thickness_m * m.edge_length[e];

  // Elastic branch: T = k delta, no damage, no dissipation.
  Traction t = step(coh, m, e, 0.5 * d0, 0.0, &st);
  EXPECT_NEAR(t.normal_Pa, 0.5 * f, kTractionTolerance * f);
  EXPECT_EQ(st.weight[sp], 1.0f);
  EXPECT_EQ(st.dissipated_J, 0.0);

  // Monotonic opening to the middle of the softening branch.
  const double mid = 0.5 * (d0 + df);
  for (int i = 1; i <= kIncrements; ++i) t = step(coh, m, e, mid * i / kIncrements, 0.0, &st);
  EXPECT_NEAR(t.normal_Pa, law(mid), kTractionTolerance * f);
  EXPECT_NEAR(t.shear_Pa, 0.0, kTractionTolerance * f);
  const double w_mid = law(mid) / (k * mid);
  EXPECT_NEAR(st.weight[sp], w_mid, 1e-6);
  EXPECT_NEAR(st.dissipated_J, dissipated(mid) * area, kDissipationTolerance * G * area);

  // Unloading follows the secant and dissipates nothing; compression: the cohesive spring
  // keeps w k delta (its contact pair adds the rest: CrackInterfaces tests below).
  const double before = st.dissipated_J;
  t = step(coh, m, e, 0.5 * mid, 0.0, &st);
  EXPECT_NEAR(t.normal_Pa, w_mid * k * 0.5 * mid, kTractionTolerance * f);
  t = step(coh, m, e, -0.5 * mid, 0.0, &st);
  EXPECT_NEAR(t.normal_Pa, -w_mid * k * 0.5 * mid, kTractionTolerance * f);
  EXPECT_EQ(st.dissipated_J, before);

  // On to full separation: traction 0, weight 0, the spring leaves the list, G A dissipated;
  // its open time is that of the first increment at or past df.
  EXPECT_EQ(st.open_time_s[sp], std::numeric_limits<double>::infinity());
  double first_open_s = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= kIncrements; ++i) {
    const double delta = mid + (1.1 * df - mid) * i / kIncrements, time_s = 1e-6 * i;
    if (delta >= df && !std::isfinite(first_open_s)) first_open_s = time_s;
    t = step(coh, m, e, delta, 0.0, &st, time_s);
  }
  EXPECT_EQ(t.normal_Pa, 0.0);
  EXPECT_EQ(st.weight[sp], 0.0f);
  EXPECT_TRUE(st.softening.empty());
  EXPECT_EQ(st.open_time_s[sp], first_open_s);
  EXPECT_NEAR(st.dissipated_J, G * area, kDissipationTolerance * G * area);
}

TEST(Cohesive, SlipFollowsTheModeTwoLawAtTheOnsetStrengthAndStoresItsEnergy) {
  data::Material mat = testing::granite();
  const double tau0 = 5e6;
  mat.strength = data::LinearPressureStrength{tau0, 0.0};
  mat.fracture_energy_I_J_m2 = 50.0;
  mat.fracture_energy_II_J_m2 = 50.0;
  const TwoSquares s = two_squares_model(mat);
  ASSERT_GE(s.edge, 0);
  const Model& m = s.model;
  const int e = s.edge, sp = 2 * e + 1;
  detail::CrackInterfaces coh(m, mat, cohesive_only(m));
  FractureState st(m);
  coh.start(onset(sp, FractureMode::shear), &st);
  ASSERT_EQ(st.weight[sp], 1.0f);
  // By hand: k_s = P_c G_shear / h, strength tau0 (Eq. 4 at P = 0).
  const double Gs = mat.youngs_modulus_Pa / (2.0 * (1.0 + mat.poisson_ratio));
  const double k = kContactPenalty * Gs / kH;
  const double d0 = tau0 / k, df = 2.0 * *mat.fracture_energy_II_J_m2 / tau0;
  ASSERT_LT(d0, df);
  const double slip = d0 + 0.25 * (df - d0);
  Traction t{};
  for (int i = 1; i <= kIncrements; ++i) t = step(coh, m, e, 0.0, slip * i / kIncrements, &st);
  const double T = tau0 * (df - slip) / (df - d0);
  EXPECT_NEAR(t.shear_Pa, T, kTractionTolerance * tau0);
  EXPECT_NEAR(t.normal_Pa, 0.0, kTractionTolerance * tau0);
  const double area = 0.5 * m.thickness_m * m.edge_length[e];
  const double expected = 0.5 * tau0 * d0 + 0.5 * (tau0 + T) * (slip - d0) - 0.5 * T * slip;
  EXPECT_NEAR(st.dissipated_J, expected * area, kDissipationTolerance * expected * area);
  // Stored: the secant energy w k A slip^2 / 2 = T slip A / 2.
  std::vector<double> ux, uy;
  separate(m, e, 0.0, slip, &ux, &uy);
  EXPECT_NEAR(coh.stored_J(ux.data(), uy.data(), st), 0.5 * T * slip * area,
              kTractionTolerance * tau0 * slip * area);
}

TEST(Cohesive, AnOnsetModeWithoutEnoughEnergyBreaksAtOnce) {
  data::Material mat = testing::granite();
  mat.strength = data::LinearPressureStrength{5e6, 0.0};
  mat.fracture_energy_I_J_m2 = 50.0;  // no G_II: shear onsets are brittle
  const TwoSquares s = two_squares_model(mat);
  ASSERT_GE(s.edge, 0);
  const Model& m = s.model;
  const int sp = 2 * s.edge;
  {
    detail::CrackInterfaces coh(m, mat, cohesive_only(m));
    FractureState st(m);
    CrackEvent ev = onset(sp, FractureMode::shear);
    ev.time_s = 3e-6;
    coh.start(ev, &st);
    EXPECT_EQ(st.weight[sp], 0.0f);
    EXPECT_TRUE(st.softening.empty());
    EXPECT_EQ(st.open_time_s[sp], 3e-6);  // open at its onset
  }
  // G_II below the law's elastic energy at the onset (2 G / f <= f / k): brittle too.
  const double Gs = mat.youngs_modulus_Pa / (2.0 * (1.0 + mat.poisson_ratio));
  const double k = kContactPenalty * Gs / kH, f = 5e6;
  mat.fracture_energy_II_J_m2 = 0.4 * f * f / k;  // 2 G / f = 0.8 f / k
  detail::CrackInterfaces coh(m, mat, cohesive_only(m));
  FractureState st(m);
  coh.start(onset(sp, FractureMode::shear), &st);
  EXPECT_EQ(st.weight[sp], 0.0f);
  // A tension onset of the same material softens.
  coh.start(onset(sp ^ 1, FractureMode::tension), &st);
  EXPECT_EQ(st.weight[sp ^ 1], 1.0f);
}

// Block b's copies at a rigid separation (normal, slip) moving at (normal_rate, slip_rate) along
// (n, t); one add_forces call with contact on. Returns the force on block b along n and t and
// adds the frictional work to *friction.
struct Force {
  double normal_N, tangential_N;
};
Force contact_step(detail::CrackInterfaces& ci, const Model& m, int e, double normal, double slip,
                   double slip_rate, double dt, FractureState* st, double* friction) {
  std::vector<double> ux, uy, vx, vy;
  separate(m, e, normal, slip, &ux, &uy);
  separate(m, e, 0.0, slip_rate, &vx, &vy);
  std::vector<double> fx(m.num_nodes(), 0.0), fy(m.num_nodes(), 0.0);
  *friction +=
      ci.add_forces(0.0, ux.data(), uy.data(), vx.data(), vy.data(), dt, st, fx.data(), fy.data());
  double Fx = 0.0, Fy = 0.0;
  const int b = m.edge_block_b[e];
  for (int i = 0; i < 3; ++i) {
    Fx += fx[3 * b + i];
    Fy += fy[3 * b + i];
  }
  const double nx = m.edge_nx[e], ny = m.edge_ny[e];
  return {Fx * nx + Fy * ny, -Fx * ny + Fy * nx};
}

detail::CrackInterfaceSettings with_contact(const Model& m, double friction_coefficient) {
  detail::CrackInterfaceSettings s = cohesive_only(m);
  s.contact = true;
  s.friction_coefficient = friction_coefficient;
  return s;
}

TEST(CrackInterfaces, InCompressionTheInterfaceKeepsTheContactStiffnessAtAnyDamage) {
  const data::Material mat = opening_softens();
  const TwoSquares s = two_squares_model(mat);
  ASSERT_GE(s.edge, 0);
  const Model& m = s.model;
  const int e = s.edge;
  detail::CrackInterfaces ci(m, mat, with_contact(m, 0.0));
  FractureState st(m);
  for (int k = 0; k < 2; ++k) {
    st.intact[2 * e + k] = 0;
    ci.start(onset(2 * e + k, FractureMode::tension), &st);
  }
  const double M = mat.youngs_modulus_Pa / (1.0 - mat.poisson_ratio * mat.poisson_ratio);
  const double k = kContactPenalty * M / kH;             // per area, each semi-spring
  const double area = m.thickness_m * m.edge_length[e];  // both semi-springs
  const double f = mat.tensile_strength_Pa, df = 2.0 * *mat.fracture_energy_I_J_m2 / f;
  const double delta = 0.2 * f / k;  // a compression
  double friction = 0.0;
  // Undamaged, then part-way and all the way along the softening branch: pushed together by
  // delta, the interface resists with k A delta whatever its weight (w k from the cohesive
  // spring, (1 - w) k from the pair).
  for (const double reached : {0.0, 0.5 * (f / k + df), 1.2 * df}) {
    for (int i = 1; i <= 200 && reached > 0.0; ++i) {
      contact_step(ci, m, e, reached * i / 200, 0.0, 0.0, 1e-8, &st, &friction);
    }
    const float w = st.weight[2 * e];
    const Force push = contact_step(ci, m, e, -delta, 0.0, 0.0, 1e-8, &st, &friction);
    EXPECT_NEAR(push.normal_N, k * area * delta, kTractionTolerance * k * area * delta)
        << "weight " << w;
    EXPECT_EQ(ci.active_pairs(), w < 1.0f ? 2 : 0) << "weight " << w;
  }
  EXPECT_EQ(st.weight[2 * e], 0.0f);
  EXPECT_TRUE(st.softening.empty());
  EXPECT_EQ(friction, 0.0);  // no slip
}

TEST(CrackInterfaces, ABrittleCrackUnderCompressionSlidesAtTheCoulombLimitAndDissipatesMuNSlip) {
  data::Material mat = testing::granite();
  mat.strength = data::LinearPressureStrength{5e6, 0.0};  // no fracture energy: brittle
  const TwoSquares s = two_squares_model(mat);
  ASSERT_GE(s.edge, 0);
  const Model& m = s.model;
  const int e = s.edge;
  const double mu = 0.6;
  detail::CrackInterfaces ci(m, mat, with_contact(m, mu));
  FractureState st(m);
  for (int k = 0; k < 2; ++k) {
    st.intact[2 * e + k] = 0;
    ci.start(onset(2 * e + k, FractureMode::shear), &st);
    ASSERT_EQ(st.weight[2 * e + k], 0.0f);
  }
  const double M = mat.youngs_modulus_Pa / (1.0 - mat.poisson_ratio * mat.poisson_ratio);
  const double Gs = mat.youngs_modulus_Pa / (2.0 * (1.0 + mat.poisson_ratio));
  const double area = m.thickness_m * m.edge_length[e];
  const double kn = kContactPenalty * M / kH * area, kt = kContactPenalty * Gs / kH * area;
  const double delta = 1e-7, normal = kn * delta;  // N on the two pairs together
  const double dt = 1e-8, rate = 0.05;             // slip 0.5 nm a step
  const int steps = 4000;                          // 2 um: 12 times the stick limit
  const double stick = mu * normal / kt;
  ASSERT_LT(10.0 * stick, rate * dt * steps);
  double friction = 0.0, slip = 0.0;
  Force f{};
  for (int i = 0; i < steps; ++i) {
    f = contact_step(ci, m, e, -delta, slip, rate, dt, &st, &friction);
    slip += rate * dt;
  }
  EXPECT_NEAR(f.normal_N, normal, 1e-9 * normal);
  // Sliding: the tangential force opposes the slip at mu N.
  EXPECT_NEAR(f.tangential_N, -mu * normal, 1e-9 * normal);
  // The work of the friction force is mu N (slip - stick / 2); of it the stick spring keeps
  // mu N stick / 2, the rest is dissipated: mu N (slip - stick), to the trapezoid of the steps.
  const double slid = rate * dt * steps;
  EXPECT_NEAR(friction, mu * normal * (slid - stick), kFrictionTolerance * mu * normal * slid);
  EXPECT_NEAR(ci.contact_stored_J(), 0.5 * kn * delta * delta + 0.5 * stick * stick * kt,
              1e-6 * (0.5 * kn * delta * delta + 0.5 * stick * stick * kt));
}

// Every interior edge of a 40 x 30 grid split (tension onsets soften, shear onsets are brittle),
// then 30 steps of random separations up to 2 um and random velocities: enough records (3530)
// for the parallel pass. One and two threads give the same forces, energies and states, bit for
// bit; the forces are internal (they sum to zero, and so does their moment about the origin at
// the reference positions, where each force's partner acts at the same vertex).
// Two crack-interface objects stepped from one random state (gaps of +-2 um, velocities of
// +-1 m/s, drawn from rng): each one's nodal forces and frictional work.
struct PairStep {
  std::vector<std::vector<double>> fx, fy;
  double friction[2];
};
PairStep step_both(const Model& m, std::mt19937* rng, int step,
                   std::vector<detail::CrackInterfaces>* ci, std::vector<FractureState>* st) {
  std::uniform_real_distribution<double> gap(-2e-6, 2e-6), speed(-1.0, 1.0);
  const int nn = m.num_nodes();
  std::vector<double> ux(nn), uy(nn), vx(nn), vy(nn);
  for (int n = 0; n < nn; ++n) {
    ux[n] = gap(*rng);
    uy[n] = gap(*rng);
    vx[n] = speed(*rng);
    vy[n] = speed(*rng);
  }
  PairStep out{std::vector<std::vector<double>>(2, std::vector<double>(nn, 0.0)), {}, {}};
  out.fy = out.fx;
  for (int t = 0; t < 2; ++t) {
    out.friction[t] = (*ci)[t].add_forces(1e-8 * step, ux.data(), uy.data(), vx.data(), vy.data(),
                                          1e-8, &(*st)[t], out.fx[t].data(), out.fy[t].data());
  }
  return out;
}

TEST(CrackInterfaces, ManyInterfacesGiveTheSameResultOnOneAndTwoThreadsAndOnlyInternalForces) {
  data::Material mat = opening_softens();
  const Model m =
      build_model(testing::square_grid(40, 30, kH), mat, testing::mesh_settings(kH), kThickness);
  std::vector<detail::CrackInterfaceSettings> settings(2, with_contact(m, 0.6));
  settings[1].num_threads = 2;
  std::vector<detail::CrackInterfaces> ci;
  std::vector<FractureState> st;
  for (int t = 0; t < 2; ++t) {
    ci.emplace_back(m, mat, settings[t]);
    st.emplace_back(m);
  }
  int records = 0;
  for (int e = 0; e < m.num_edges; ++e) {
    ++records;
    for (int k = 0; k < 2; ++k) {
      const int sp = 2 * e + k;
      for (int t = 0; t < 2; ++t) {
        st[t].intact[sp] = 0;
        ci[t].start(onset(sp, e % 3 == 0 ? FractureMode::shear : FractureMode::tension), &st[t]);
      }
    }
  }
  std::printf("%d records\n", records);
  ASSERT_GT(records, 3000);
  std::mt19937 rng(20261220);
  const int nn = m.num_nodes();
  double force_scale = 0.0, worst_sum = 0.0, worst_moment = 0.0;
  for (int step = 0; step < 30; ++step) {
    const PairStep p = step_both(m, &rng, step, &ci, &st);
    ASSERT_EQ(p.fx[0], p.fx[1]) << "step " << step;
    ASSERT_EQ(p.fy[0], p.fy[1]) << "step " << step;
    ASSERT_EQ(p.friction[0], p.friction[1]) << "step " << step;
    ASSERT_EQ(st[0].dissipated_J, st[1].dissipated_J) << "step " << step;
    ASSERT_EQ(st[0].weight, st[1].weight) << "step " << step;
    ASSERT_EQ(st[0].softening, st[1].softening) << "step " << step;
    ASSERT_EQ(st[0].open_time_s, st[1].open_time_s) << "step " << step;
    ASSERT_EQ(ci[0].contact_stored_J(), ci[1].contact_stored_J()) << "step " << step;
    ASSERT_EQ(ci[0].active_pairs(), ci[1].active_pairs()) << "step " << step;
    double sx = 0.0, sy = 0.0, moment = 0.0;
    for (int n = 0; n < nn; ++n) {
      sx += p.fx[0][n];
      sy += p.fy[0][n];
      moment += m.x0[n] * p.fy[0][n] - m.y0[n] * p.fx[0][n];
      force_scale = std::max(force_scale, std::hypot(p.fx[0][n], p.fy[0][n]));
    }
    worst_sum = std::max(worst_sum, std::hypot(sx, sy));
    worst_moment = std::max(worst_moment, std::abs(moment));
  }
  // The state must have moved on for the comparison to mean anything.
  EXPECT_GT(st[0].dissipated_J, 0.0);
  EXPECT_GT(ci[0].active_pairs(), 0);
  EXPECT_GT(force_scale, 0.0);
  // Round-off of sums over ~10^4 forces of up to force_scale.
  EXPECT_LT(worst_sum, 1e-10 * force_scale);
  EXPECT_LT(worst_moment, 1e-10 * force_scale * 40 * kH);
}

// The records are kept in mesh order whatever order the edges split in (crack_interfaces.h): the
// same edges split in ascending order and shuffled, in four batches with steps between (so that
// the records are re-sorted at different times), give the same forces and weights bit for bit;
// the energy sums, summed in record order, agree to round-off.
TEST(CrackInterfaces, TheOrderInWhichEdgesSplitChangesNoForce) {
  data::Material mat = opening_softens();
  const Model m =
      build_model(testing::square_grid(30, 20, kH), mat, testing::mesh_settings(kH), kThickness);
  const detail::CrackInterfaceSettings settings = with_contact(m, 0.6);
  std::vector<detail::CrackInterfaces> ci;
  std::vector<FractureState> st;
  for (int t = 0; t < 2; ++t) {
    ci.emplace_back(m, mat, settings);
    st.emplace_back(m);
  }
  std::mt19937 rng(20261221);
  auto step_and_compare = [&](int step) {
    const PairStep p = step_both(m, &rng, step, &ci, &st);
    ASSERT_EQ(p.fx[0], p.fx[1]) << "step " << step;
    ASSERT_EQ(p.fy[0], p.fy[1]) << "step " << step;
    ASSERT_EQ(st[0].weight, st[1].weight) << "step " << step;
    EXPECT_NEAR(p.friction[0], p.friction[1], 1e-12 * std::abs(p.friction[0])) << "step " << step;
    EXPECT_NEAR(st[0].dissipated_J, st[1].dissipated_J, 1e-12 * st[0].dissipated_J)
        << "step " << step;
  };
  constexpr int kBatches = 4;
  int step = 0;
  for (int batch = 0; batch < kBatches; ++batch) {
    std::vector<int> edges;
    for (int e = batch * m.num_edges / kBatches; e < (batch + 1) * m.num_edges / kBatches; ++e) {
      edges.push_back(e);
    }
    ASSERT_GT(edges.size(), 256u);  // past the 128 that trigger a sort
    std::vector<int> shuffled = edges;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    for (int t = 0; t < 2; ++t) {
      for (const int e : t == 0 ? edges : shuffled) {
        for (int k = 0; k < 2; ++k) {
          const int sp = 2 * e + k;
          st[t].intact[sp] = 0;
          ci[t].start(onset(sp, e % 3 == 0 ? FractureMode::shear : FractureMode::tension), &st[t]);
        }
      }
    }
    for (int i = 0; i < 5; ++i) step_and_compare(step++);
  }
  // The state must have moved on for the comparison to mean anything.
  EXPECT_GT(st[0].dissipated_J, 0.0);
  EXPECT_GT(ci[0].active_pairs(), 0);
}

}  // namespace
}  // namespace kolsky::solver
