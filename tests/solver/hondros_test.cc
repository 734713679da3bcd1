// A disc squeezed slowly on its diameter between the two platens (quasi-static through
// mass-proportional damping): stresses on the loaded diameter against Hondros' solution for a
// load P spread uniformly over contact arcs of half-angle a (loading along x, D diameter,
// t thickness, rho = 2 |x| / D, q = 1 - 2 rho^2 cos 2a + rho^4):
//   sigma_yy =  (2 P / (pi D t a)) ((1 - rho^2) sin 2a / q - atan((1 + rho^2) / (1 - rho^2) tan a))
//   sigma_xx = -(2 P / (pi D t a)) ((1 - rho^2) sin 2a / q + atan((1 + rho^2) / (1 - rho^2) tan a))
// (a -> 0: the point-load solution, sigma_yy = 2 P / (pi D t) at the centre, sigma_xx = -3x that).
// The arc a comes from the simulated contact forces (uniform-load equivalent of their second
// moment). Block stresses are averaged over a window around each point; the reference is
// averaged the same way, through the point-load field of two Flamant loads plus the uniform
// tension 2 P / (pi D t), scaled by Hondros / point load on the axis.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kolsky/data/units.h"
#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

using data::units::pi;

struct Stress {
  double xx = 0, yy = 0;
};

// Hondros on the loaded diameter, at rho = 2 |x| / D.
Stress hondros(double P, double D, double t, double a, double rho) {
  const double r2 = rho * rho;
  if (a < 1e-9) return {-2 * P / (pi * D * t) * (3 + r2) / (1 - r2), 2 * P / (pi * D * t)};
  const double q = 1 - 2 * r2 * std::cos(2 * a) + r2 * r2;
  const double first = (1 - r2) * std::sin(2 * a) / q;
  const double second = std::atan((1 + r2) / (1 - r2) * std::tan(a));
  const double s = 2 * P / (pi * D * t * a);
  return {-s * (first + second), s * (first - second)};
}

// Point loads P at (-D/2, 0) toward +x and at (D/2, 0) toward -x, plus uniform tension.
Stress point_load(double P, double D, double t, double x, double y) {
  Stress out{2 * P / (pi * D * t), 2 * P / (pi * D * t)};
  for (const double side : {-1.0, 1.0}) {
    const double dx = x - side * 0.5 * D, dy = y;
    const double r = std::hypot(dx, dy);
    const double cos_theta = -side * dx / r;  // from the load's direction
    const double sr = -(2 * P / (pi * t)) * cos_theta / r;
    out.xx += sr * dx * dx / (r * r);
    out.yy += sr * dy * dy / (r * r);
  }
  return out;
}

TEST(Hondros, SlowlyLoadedDiscMatchesTheDiametralCompressionSolution) {
  constexpr double kStressTolerance = 0.03;
  constexpr double kForceBalanceTolerance = 0.01;
  const double D = 0.04, t = 0.01, h = 1.5e-3;
  const data::Material mat = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(h);
  const Mesh mesh = mesh_specimen(testing::disc(D, t), ms);
  const Model model = build_model(mesh, mat, ms, t);

  // Each platen advances delta with a smooth velocity over t_ramp, then holds.
  const double c = std::sqrt(mat.youngs_modulus_Pa / mat.density_kg_m3);
  const double omega1 = pi * c / D;  // order of the lowest mode
  const double delta = 4e-6, t_ramp = 20e-6, t_end = 120e-6;
  auto speed = [=](double time) {
    if (time >= t_ramp) return 0.0;
    const double s = std::sin(pi * time / t_ramp);
    return 2.0 * delta / t_ramp * s * s;
  };
  SimulationOptions opt;
  opt.end_time_s = t_end;
  opt.output_times_s = {t_end};
  opt.mass_damping_1_s = 2.0 * omega1;
  opt.incident.mode = PlatenMode::prescribed_velocity;
  opt.incident.velocity_m_s = speed;
  opt.transmitted.mode = PlatenMode::prescribed_velocity;
  opt.transmitted.velocity_m_s = [=](double time) { return -speed(time); };
  const SimulationResult r = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  const Frame& f = r.frames.back();
  const double P = 0.5 * (f.incident_force_N + f.transmitted_force_N);
  ASSERT_GT(P, 0.0);
  EXPECT_NEAR(f.incident_force_N / f.transmitted_force_N, 1.0, kForceBalanceTolerance);

  // Contact half-width b from the nodal contact forces: b^2 = 3 sum(f y^2) / sum(f).
  double fsum = 0, fy2 = 0;
  auto add_contacts = [&](const std::vector<int>& nodes, const std::vector<double>& k, double plane,
                          double side) {
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      const int i = nodes[j];
      const double g = side * (plane - (model.x0[i] + f.ux[i]));
      if (g <= 0) continue;
      fsum += k[j] * g;
      fy2 += k[j] * g * model.y0[i] * model.y0[i];
    }
  };
  add_contacts(model.incident_contact_nodes, model.incident_contact_k, f.incident_platen_m, 1.0);
  add_contacts(model.transmitted_contact_nodes, model.transmitted_contact_k, f.transmitted_platen_m,
               -1.0);
  ASSERT_GT(fsum, 0.0);
  EXPECT_NEAR(fsum / (2 * P), 1.0, 1e-9);
  const double a = std::asin(std::sqrt(3 * fy2 / fsum) / (0.5 * D));
  ASSERT_LT(a, 0.3);  // a >= 0; 0 when a single node carries the load

  for (const double x : {-0.25 * D, -0.125 * D, 0.0, 0.125 * D, 0.25 * D}) {
    // Volume-weighted means over blocks whose centroid lies within 1.5 h of (x, 0).
    double sxx = 0, syy = 0, pxx = 0, pyy = 0, vol = 0;
    for (int b = 0; b < model.num_blocks; ++b) {
      const double cx = (model.x0[3 * b] + model.x0[3 * b + 1] + model.x0[3 * b + 2]) / 3;
      const double cy = (model.y0[3 * b] + model.y0[3 * b + 1] + model.y0[3 * b + 2]) / 3;
      if (std::hypot(cx - x, cy) > 1.5 * h) continue;
      const double v = model.volume[b];
      const Stress p = point_load(P, D, t, cx, cy);
      sxx += f.sxx[b] * v;
      syy += f.syy[b] * v;
      pxx += p.xx * v;
      pyy += p.yy * v;
      vol += v;
    }
    ASSERT_GT(vol, 0.0);
    const Stress on_axis = point_load(P, D, t, x, 0.0);
    const Stress exact = hondros(P, D, t, a, 2 * std::abs(x) / D);
    const double ref_xx = exact.xx * (pxx / vol) / on_axis.xx;
    const double ref_yy = exact.yy * (pyy / vol) / on_axis.yy;
    EXPECT_NEAR(syy / vol / ref_yy, 1.0, kStressTolerance) << "x = " << x;
    EXPECT_NEAR(sxx / vol / ref_xx, 1.0, kStressTolerance) << "x = " << x;
    std::printf(
        "x = %+.4f m: sigma_yy %.4g (reference %.4g), sigma_xx %.4g (reference %.4g) Pa, "
        "contact half-angle %.2e rad\n",
        x, syy / vol, ref_yy, sxx / vol, ref_xx, a);
  }
}

}  // namespace
}  // namespace kolsky::solver
