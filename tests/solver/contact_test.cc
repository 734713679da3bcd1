// Contact law of broken springs: penalty in compression only, Coulomb friction; checked against
// hand values and the analytic stopping distance of a block sliding under friction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "kolsky/solver/contact.h"

namespace kolsky::solver {
namespace {

constexpr double kRelTolerance = 1e-12;
// Energy sums of many steps: round-off of ~1e4 additions.
constexpr double kEnergySumTolerance = 1e-9;
constexpr double kStoppingTolerance = 0.01;  // sliding distance vs v0^2 m / (2 mu N)

const ContactLaw kLaw{1e9, 5e8, 0.6};

TEST(Contact, OpenGapCarriesNothingAndResetsStick) {
  ContactPairState st{1e-7};
  const ContactForce f = contact_force(kLaw, 1e-6, 1e-6, &st);
  EXPECT_EQ(f.normal_N, 0.0);
  EXPECT_EQ(f.tangential_N, 0.0);
  EXPECT_EQ(st.stick_slip_m, 0.0);
}

TEST(Contact, OverlapIsPushedBackAndSmallSlipSticks) {
  ContactPairState st;
  const ContactForce f = contact_force(kLaw, -1e-6, 1e-7, &st);
  EXPECT_NEAR(f.normal_N, 1000.0, kRelTolerance * 1000.0);
  EXPECT_NEAR(f.tangential_N, -50.0, kRelTolerance * 50.0);  // 5e8 * 1e-7 < 0.6 * 1000
  EXPECT_FALSE(f.sliding);
  EXPECT_EQ(f.dissipated_J, 0.0);
}

TEST(Contact, MonotonicSlipSaturatesAtCoulombAndDissipatesItsWork) {
  ContactPairState st;
  const double fn = 1000.0, total = 1e-5;
  const int n = 1000;
  double dissipated = 0.0, ft = 0.0;
  for (int i = 0; i < n; ++i) {
    const ContactForce f = contact_force(kLaw, -fn / kLaw.normal_stiffness_N_m, total / n, &st);
    dissipated += f.dissipated_J;
    ft = f.tangential_N;
  }
  const double limit = kLaw.friction_coefficient * fn;
  EXPECT_NEAR(ft, -limit, kRelTolerance * limit);
  const double expected = limit * (total - limit / kLaw.shear_stiffness_N_m);
  EXPECT_NEAR(dissipated, expected, 1e-9 * expected);
}

// A mass m pressed on a plane with N slides from speed v0 and stops after v0^2 m / (2 mu N)
// plus half the stick offset d_e = mu N / K_t: while the stick spring loads over d_e the
// friction force rises linearly to mu N, so that stretch absorbs only mu N d_e / 2.
TEST(Contact, SlidingBlockStopsWhereCoulombSays) {
  const double m = 0.01, normal = 100.0, v0 = 0.5;
  const ContactLaw law{1e9, 1e7, 0.4};
  const double gap = -normal / law.normal_stiffness_N_m;
  const double stick = law.friction_coefficient * normal / law.shear_stiffness_N_m;
  const double expected = v0 * v0 * m / (2.0 * law.friction_coefficient * normal) + 0.5 * stick;
  const double dt = 0.05 * std::sqrt(m / law.shear_stiffness_N_m);
  ContactPairState st;
  double x = 0.0, v = v0, x_max = 0.0;
  double f = contact_force(law, gap, 0.0, &st).tangential_N;
  for (int i = 0; i < 2000000; ++i) {
    v += dt * f / m;
    const double dx = dt * v;
    x += dx;
    x_max = std::max(x_max, x);
    f = contact_force(law, gap, dx, &st).tangential_N;
    if (v <= 0.0 && !contact_force(law, gap, 0.0, &st).sliding) break;
  }
  EXPECT_NEAR(x_max, expected, kStoppingTolerance * expected);
}

// The loop's friction account (contact.h, D_step): a mass sliding on a plane by central
// differences while the normal load falls to zero and the contact opens. The kinetic energy in
// the product form 1/2 m v_{n-1/2} v_{n+1/2} that the integrated motion keeps must drop by
// exactly the summed D_step plus the stick energy still held; the return map's plastic work
// (dissipated_J) misses the half step of every force and the stick energy let go at opening.
TEST(Contact, StepDissipationIsWhatTheExplicitLoopLoses) {
  // Friction takes mu N0 n_load dt / (2 m) = 1.26 m/s of v0: the mass slides until it opens.
  const double m = 0.01, normal0 = 100.0, v0 = 2.0;
  const ContactLaw law{1e9, 1e7, 0.4};
  const double dt = 0.05 * std::sqrt(m / law.shear_stiffness_N_m);
  const int n_load = 400;  // steps over which the normal load falls linearly to zero
  ContactPairState st;
  double v_old = v0, x_old = 0.0, x = 0.0;
  double f = contact_force(law, -normal0 / law.normal_stiffness_N_m, 0.0, &st).tangential_N;
  double v = v_old + dt * f / m;
  const double kinetic0 = 0.5 * m * v_old * v;
  double step_sum = 0.0, plastic_sum = 0.0;
  int sliding_steps = 0;
  for (int i = 1; i <= n_load + 10; ++i) {
    x_old = x;
    x += dt * v;
    const double normal = normal0 * std::max(0.0, 1.0 - static_cast<double>(i) / n_load);
    // Open (gap 0) once the load is gone.
    const double gap = normal > 0.0 ? -normal / law.normal_stiffness_N_m : 0.0;
    const ContactForce c = contact_force(law, gap, x - x_old, &st);
    step_sum += c.step_dissipated_J;
    plastic_sum += c.dissipated_J;
    sliding_steps += c.sliding ? 1 : 0;
    v_old = v;
    v += dt * c.tangential_N / m;
  }
  ASSERT_GT(sliding_steps, n_load / 2) << "the mass must slide through most of the unloading";
  EXPECT_EQ(st.stick_energy_J, 0.0);  // opened: nothing held
  const double kinetic = 0.5 * m * v_old * v;
  const double lost = kinetic0 - kinetic;
  ASSERT_GT(lost, 0.0);
  EXPECT_NEAR(step_sum, lost, kEnergySumTolerance * lost);
  // The end-of-step count is a different, smaller number here (unloading while sliding).
  EXPECT_LT(plastic_sum, lost);
  std::printf("kinetic lost %.9g J, summed D_step %.9g J, return-map plastic work %.9g J\n", lost,
              step_sum, plastic_sum);
}

}  // namespace
}  // namespace kolsky::solver
