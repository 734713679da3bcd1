// Kinematic platens of the shared-nodes mode (kinematic_platen.h, docs/solver.md "Kinematic
// platens"): against the 1D impedance-mismatch answer of a bar striking a strip, and the
// contract that no contact copy ever lies behind its face.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

struct StruckStrip {
  Model model;
  data::BarSetup bars;
  data::IncidentPulse pulse;
  data::Material material;
  double height_m, thickness_m;
};

// A 0.4 m x 20 mm strip, 100 mm thick (so that its impedance is 14 % of the bar's and the
// coupling matters), struck by a 50 MPa incident pulse with a 10 us rise.
StruckStrip struck_strip(double h) {
  StruckStrip s;
  s.height_m = 0.02;
  s.thickness_m = 0.1;
  s.material = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(h);
  s.model = build_model(mesh_specimen(testing::rectangle(0.4, s.height_m, s.thickness_m), ms),
                        s.material, ms, s.thickness_m);
  s.bars = testing::steel_bars(0.5);
  s.pulse.shape = data::PulseShape::trapezoid;
  s.pulse.peak_Pa = 50e6;
  s.pulse.rise_s = 10e-6;
  s.pulse.duration_s = 200e-6;
  return s;
}

SimulationOptions kinematic_options(double end_time_s) {
  SimulationOptions opt;
  opt.intact_interfaces = data::IntactInterfaces::shared_nodes;
  opt.shared_nodes.platen = SharedNodesOptions::Platen::kinematic;
  opt.end_time_s = end_time_s;
  opt.transmitted.mode = PlatenMode::none;
  return opt;
}

// Incident bar on a strip: the face moves at v = 2 v_i Z_b / (Z_b + Z_s) (v_i = sigma_i /
// (rho_b c_b)), so the strip carries sigma_s = rho_s c_s v behind its front and the face force is
// sigma_s A_s (1D wave theory; the strip's bar speed sqrt(E / rho) in plane stress).
TEST(KinematicPlaten, BarStrikingAStripGivesTheImpedanceMismatchStress) {
  constexpr double kStressTolerance = 0.02;
  const double h = 2e-3;
  const StruckStrip s = struck_strip(h);
  const double c_s = std::sqrt(s.material.youngs_modulus_Pa / s.material.density_kg_m3);
  const double t_frame = 0.3 / c_s;  // front at x = 0.1 m: 0.1 m short of the far end
  SimulationOptions opt = kinematic_options(t_frame);
  opt.output_times_s = {t_frame};
  const SimulationResult r = simulate(s.model, s.bars, s.pulse, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.frames.size(), 1u);

  const data::Bar& bar = s.bars.incident;
  const double z_b = bar.density_kg_m3 * bar.wave_speed_m_s() * bar.area_m2();
  const double a_s = s.height_m * s.thickness_m;
  const double z_s = s.material.density_kg_m3 * c_s * a_s;
  const double v_i = s.pulse.peak_Pa / (bar.density_kg_m3 * bar.wave_speed_m_s());
  const double v_face = 2.0 * v_i * z_b / (z_b + z_s);
  const double sigma_s = s.material.density_kg_m3 * c_s * v_face;

  // Mean sigma_xx over the plateau: from 3 rise lengths behind the front to 30 mm from the face.
  const double x_min = s.model.min_x();
  const double front = x_min + c_s * t_frame;
  const double rise_length = c_s * s.pulse.rise_s;
  double sum = 0.0, volume = 0.0;
  for (int b = 0; b < s.model.num_blocks; ++b) {
    const double xc = (s.model.x0[3 * b] + s.model.x0[3 * b + 1] + s.model.x0[3 * b + 2]) / 3.0;
    if (xc < x_min + 0.03 || xc > front - 3.0 * rise_length) continue;
    sum += r.frames[0].sxx[b] * s.model.volume[b];
    volume += s.model.volume[b];
  }
  ASSERT_GT(volume, 0.0);
  const double plateau = -sum / volume;
  // Face force on the plateau (the incident wave's plateau reaches the face at 10 us).
  double force = 0.0;
  int samples = 0;
  for (std::size_t k = 0; k < r.platens.time_s.size(); ++k) {
    const double t = r.platens.time_s[k];
    if (t < 2.0 * s.pulse.rise_s || t > t_frame) continue;
    force += r.platens.incident_force_N[k];
    ++samples;
  }
  ASSERT_GT(samples, 10);
  force /= samples;
  std::printf(
      "kinematic platen: strip stress %.5g MPa, face force %.5g kN; 1D answer %.5g MPa, %.5g kN "
      "(Z_s / Z_b = %.3f); dt %.3g h / c\n",
      plateau / 1e6, force / 1e3, sigma_s / 1e6, sigma_s * a_s / 1e3, z_s / z_b,
      r.time_step_s / (h / c_s));
  EXPECT_NEAR(plateau / sigma_s, 1.0, kStressTolerance);
  EXPECT_NEAR(force / (sigma_s * a_s), 1.0, kStressTolerance);
}

// The contract: at every frame no contact copy lies behind its face (round-off aside), and
// copies on the face carry the load (the face is not left behind a gap while pushing).
TEST(KinematicPlaten, NoContactCopyEverLiesBehindItsFace) {
  constexpr double kPenetrationTolerance = 1e-9;  // of h
  const double h = 2e-3;
  StruckStrip s = struck_strip(h);
  const double end = 60e-6;
  SimulationOptions opt = kinematic_options(end);
  opt.transmitted.mode = PlatenMode::bar;  // a 0.4 m strip: the far face stays idle; checked too
  for (int k = 1; k <= 30; ++k) opt.output_times_s.push_back(k * end / 30);
  const SimulationResult r = simulate(s.model, s.bars, s.pulse, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  double worst = 0.0;
  int on_face = 0;
  for (const Frame& f : r.frames) {
    for (const int i : s.model.incident_contact_nodes) {
      const double x = s.model.x0[i] + f.ux[i];
      worst = std::max(worst, f.incident_platen_m - x);
      if (std::abs(x - f.incident_platen_m) < 1e-12) ++on_face;
    }
    for (const int i : s.model.transmitted_contact_nodes) {
      worst = std::max(worst, s.model.x0[i] + f.ux[i] - f.transmitted_platen_m);
    }
  }
  std::printf("kinematic platen: worst penetration %.3g h, %d copy-frames on the face\n", worst / h,
              on_face);
  EXPECT_LT(worst, kPenetrationTolerance * h);
  EXPECT_GT(on_face, 0);
}

// With fracture, the default step also respects the fully split mesh at the contact penalty
// (stable_step.cc): limit_s is the smaller of the two and fracture_bound_s is reported.
TEST(KinematicPlaten, FractureRunsTakeTheSplitMeshBound) {
  const double h = 2e-3;
  const StruckStrip s = struck_strip(h);
  SimulationOptions opt = kinematic_options(1e-6);
  const StableStep intact = stable_time_step(s.model, opt);
  opt.fracture = s.material;
  const StableStep split = stable_time_step(s.model, opt);
  const double c = std::sqrt(s.model.youngs_modulus_Pa / s.model.density_kg_m3);
  std::printf("stable limit: intact %.4g h / c, fracture bound %.4g h / c, used %.4g h / c\n",
              intact.limit_s / (h / c), split.fracture_bound_s / (h / c), split.limit_s / (h / c));
  EXPECT_EQ(intact.fracture_bound_s, 0.0);
  EXPECT_GT(split.fracture_bound_s, 0.0);
  EXPECT_DOUBLE_EQ(split.limit_s, std::min(intact.limit_s, split.fracture_bound_s));
}

}  // namespace
}  // namespace kolsky::solver
