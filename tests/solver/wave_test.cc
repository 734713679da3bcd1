// 1D wave in a long thin strip struck at one end (plane stress): the front travels at the bar
// speed c = sqrt(E / rho) and the stress behind it is rho c v.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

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

// Furthest position where the profile falls through `level` (linear between bin centres).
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

TEST(Wave, StrikingAStripSendsABarWaveAtTheBarSpeedWithAmplitudeRhoCV) {
  constexpr double kSpeedTolerance = 0.01;
  constexpr double kAmplitudeTolerance = 0.02;
  // Springs 4x the default stiffness: compliance error 2 / (4 P) = 0.5 % (docs/solver.md),
  // so the continuum speed is the reference.
  constexpr double kStiffnessFactor = 4.0;
  const double length = 0.2, height = 0.005, h = 1e-3, v0 = 1.0;
  const data::Material mat = testing::granite();
  data::MeshSettings ms = testing::mesh_settings(h);
  ms.spring_normal_stiffness_factor = kStiffnessFactor;
  ms.spring_shear_stiffness_factor = kStiffnessFactor;
  const Mesh mesh = mesh_specimen(testing::rectangle(length, height, 0.01), ms);
  const Model model = build_model(mesh, mat, ms, 0.01);
  const double c = std::sqrt(mat.youngs_modulus_Pa / mat.density_kg_m3);

  SimulationOptions opt;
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

  // Mean axial stress over the blocks between 30 mm behind the front and 30 mm from the end.
  double sum = 0.0, area = 0.0;
  for (int b = 0; b < model.num_blocks; ++b) {
    const double xc = (model.x0[3 * b] + model.x0[3 * b + 1] + model.x0[3 * b + 2]) / 3.0;
    if (xc < x_min + 0.03 || xc > x2 - 0.03) continue;
    sum += r.frames[1].sxx[b] * model.volume[b];
    area += model.volume[b];
  }
  ASSERT_GT(area, 0.0);
  const double expected = -mat.density_kg_m3 * c * v0;  // compression, tension positive
  EXPECT_NEAR(sum / area / expected, 1.0, kAmplitudeTolerance);
}

}  // namespace
}  // namespace kolsky::solver
