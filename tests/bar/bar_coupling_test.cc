// The 1D limits of DESIGN.md for bar_coupling.h: bars touching (rigid, same bars) transmit the
// incident wave whole, a free end reflects it inverted; gauge lags are x_g / C.
#include "kolsky/bar/bar_coupling.h"

#include <gtest/gtest.h>

#include "synthetic_shot.h"

namespace kolsky::bar {
namespace {
constexpr double kTight = 1e-15;

TEST(BarCoupling, RigidAndFreeEndLimits) {
  const auto bars = testing::steel_bars();
  const double eps_i = 4e-4;
  const double ea = bars.incident.youngs_modulus_Pa * bars.incident.area_m2();
  // Bars touching: face force E A eps_i, so eps_r = 0 and eps_t = eps_i; face velocities equal.
  EXPECT_NEAR(reflected_strain(bars.incident, eps_i, ea * eps_i), 0.0, kTight);
  EXPECT_NEAR(transmitted_strain(bars.transmitted, ea * eps_i), eps_i, kTight);
  EXPECT_NEAR(incident_face_velocity_m_s(bars.incident, eps_i, ea * eps_i),
              transmitted_face_velocity_m_s(bars.transmitted, ea * eps_i), 1e-12);
  // Free end: no force, eps_r = -eps_i, face velocity 2 C eps_i.
  EXPECT_NEAR(reflected_strain(bars.incident, eps_i, 0.0), -eps_i, kTight);
  EXPECT_NEAR(incident_face_velocity_m_s(bars.incident, eps_i, 0.0),
              2.0 * bars.incident.wave_speed_m_s() * eps_i, 1e-12);
}

TEST(BarCoupling, GaugeLags) {
  const auto bars = testing::steel_bars(0.5, 0.25);
  FaceWaves w;
  w.dt_s = 1e-6;
  w.incident = {0.0, 1.0, 0.0};
  w.reflected = {0.0, 0.0, 0.0};
  w.transmitted = {0.0, 2.0, 0.0};
  const double c = bars.incident.wave_speed_m_s();
  const double lag_i = 0.5 / c, lag_t = 0.25 / c;
  const auto g = gauge_signals(bars, w, {1e-6 - lag_i, 1e-6 + lag_t});
  EXPECT_NEAR(g.incident_gauge[0], 1.0, 1e-9);     // incident seen x_g / C before the face
  EXPECT_NEAR(g.transmitted_gauge[1], 2.0, 1e-9);  // transmitted seen x_g / C after
}

}  // namespace
}  // namespace kolsky::bar
