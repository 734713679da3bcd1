// Co-rotational blocks (solver/src/corotation.h, docs/solver.md "Co-rotation"): a rigid turn
// holds no stress and gives no force; a stretch then turned keeps its stress (Hooke's law by
// hand) and turns its forces; the forces are minus the gradient of the Biot-strain energy
// (central differences); and a free plate spun through 1 rad in the loop turns, keeping its
// size and kinetic energy, where the linear plate grows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"
#include "solver_detail.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

constexpr double kH = 1e-3, kThickness = 0.01;
constexpr double kRoundOff = 1e-10;            // relative, a few dozen roundings
constexpr double kGradientTolerance = 1e-6;    // central differences against the forces
constexpr double kSpinEnergyTolerance = 5e-3;  // kinetic energy kept over 1 rad of spin
constexpr double kSpinShapeTolerance = 1e-2;   // size (relative) and turn (rad) after 1 rad

Model grid_model() {
  return build_model(testing::square_grid(7, 5, kH), testing::granite(), testing::mesh_settings(kH),
                     kThickness);
}

detail::KernelView corotational_view(const Model& m) {
  detail::KernelView k(m);
  k.corotational = true;
  return k;
}

// u = R (X + H X) - X for the rotation theta about the origin and a symmetric gradient H.
void turned(const Model& m, double theta, double h11, double h22, double h12,
            std::vector<double>* ux, std::vector<double>* uy) {
  const double c = std::cos(theta), s = std::sin(theta);
  ux->resize(m.num_nodes());
  uy->resize(m.num_nodes());
  for (int n = 0; n < m.num_nodes(); ++n) {
    const double x = m.x0[n] + h11 * m.x0[n] + h12 * m.y0[n];
    const double y = m.y0[n] + h12 * m.x0[n] + h22 * m.y0[n];
    (*ux)[n] = c * x - s * y - m.x0[n];
    (*uy)[n] = s * x + c * y - m.y0[n];
  }
}

TEST(Corotation, ARigidTurnHoldsNoStressAndGivesNoForce) {
  const Model m = grid_model();
  const detail::KernelView corot = corotational_view(m), linear(m);
  const double E = m.youngs_modulus_Pa;
  for (const double theta : {0.1, 1.0, 2.5}) {
    std::vector<double> ux, uy;
    turned(m, theta, 0.0, 0.0, 0.0, &ux, &uy);
    double largest_linear = 0.0;
    for (int b = 0; b < m.num_blocks; ++b) {
      double fx[3], fy[3], stress[3];
      detail::block_forces_cst(corot, ux.data(), uy.data(), b, fx, fy, stress);
      const double force_scale = E * m.volume[b] / kH;
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(stress[i], 0.0, kRoundOff * E) << "theta " << theta << ", block " << b;
        EXPECT_NEAR(fx[i], 0.0, kRoundOff * force_scale) << "theta " << theta << ", block " << b;
        EXPECT_NEAR(fy[i], 0.0, kRoundOff * force_scale) << "theta " << theta << ", block " << b;
      }
      detail::block_forces_cst(linear, ux.data(), uy.data(), b, fx, fy, stress);
      largest_linear = std::max(largest_linear, std::abs(stress[0]));
    }
    // The linear blocks see the turn as the strain cos(theta) - 1 in both directions.
    EXPECT_GT(largest_linear, 0.5 * (1.0 - std::cos(theta)) * E) << "theta " << theta;
  }
  std::vector<double> sxx(m.num_blocks), syy(m.num_blocks), sxy(m.num_blocks), ux, uy;
  turned(m, 1.0, 0.0, 0.0, 0.0, &ux, &uy);
  block_stresses(m, ux.data(), uy.data(), sxx.data(), syy.data(), sxy.data(), true);
  EXPECT_NEAR(block_strain_energy(m, ux.data(), uy.data(), true), 0.0, 1e-18);
  for (int b = 0; b < m.num_blocks; ++b) EXPECT_NEAR(sxx[b], 0.0, kRoundOff * E);
}

// A uniform stretch H (symmetric: R = I, Biot strain H) then turned by theta: the local stress
// is D H in every block, the global stress R (D H) R^T, the forces R times the unturned ones.
TEST(Corotation, AStretchTurnedKeepsItsStressAndTurnsItsForces) {
  const Model m = grid_model();
  const detail::KernelView k = corotational_view(m);
  const double h11 = 1.2e-3, h22 = -4e-4, h12 = 3e-4, theta = 0.8;
  const double s11 = m.d11 * h11 + m.d12 * h22, s22 = m.d12 * h11 + m.d11 * h22;
  const double s12 = m.d33 * 2.0 * h12;
  const double scale = std::max({std::abs(s11), std::abs(s22), std::abs(s12)});
  std::vector<double> ux0, uy0, ux, uy;
  turned(m, 0.0, h11, h22, h12, &ux0, &uy0);
  turned(m, theta, h11, h22, h12, &ux, &uy);
  const double c = std::cos(theta), s = std::sin(theta);
  std::vector<double> gxx(m.num_blocks), gyy(m.num_blocks), gxy(m.num_blocks);
  block_stresses(m, ux.data(), uy.data(), gxx.data(), gyy.data(), gxy.data(), true);
  for (int b = 0; b < m.num_blocks; ++b) {
    double fx0[3], fy0[3], t0[3], fx[3], fy[3], t[3];
    detail::block_forces_cst(k, ux0.data(), uy0.data(), b, fx0, fy0, t0);
    detail::block_forces_cst(k, ux.data(), uy.data(), b, fx, fy, t);
    EXPECT_NEAR(t[0], s11, kRoundOff * scale) << "block " << b;
    EXPECT_NEAR(t[1], s22, kRoundOff * scale) << "block " << b;
    EXPECT_NEAR(t[2], s12, kRoundOff * scale) << "block " << b;
    EXPECT_NEAR(gxx[b], c * c * s11 + s * s * s22 - 2 * c * s * s12, kRoundOff * scale);
    EXPECT_NEAR(gyy[b], s * s * s11 + c * c * s22 + 2 * c * s * s12, kRoundOff * scale);
    EXPECT_NEAR(gxy[b], c * s * (s11 - s22) + (c * c - s * s) * s12, kRoundOff * scale);
    const double force_scale = scale * m.volume[b] / kH;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(fx[i], c * fx0[i] - s * fy0[i], kRoundOff * force_scale) << "block " << b;
      EXPECT_NEAR(fy[i], s * fx0[i] + c * fy0[i], kRoundOff * force_scale) << "block " << b;
    }
  }
}

// The forces are -dW/du of W = sum of v E : D : E / 2 (block_strain_energy, corotational), at a
// turn of 0.7 rad with random strains of about 1e-3: so the loop conserves energy.
TEST(Corotation, TheForcesAreMinusTheGradientOfTheBiotEnergy) {
  const Model m = grid_model();
  const detail::KernelView k = corotational_view(m);
  std::vector<double> ux, uy;
  turned(m, 0.7, 0.0, 0.0, 0.0, &ux, &uy);
  std::mt19937 rng(20261221);
  std::uniform_real_distribution<double> jitter(-1e-6, 1e-6);
  for (int n = 0; n < m.num_nodes(); ++n) {
    ux[n] += jitter(rng);
    uy[n] += jitter(rng);
  }
  const double step = 1e-10;
  for (int b = 0; b < m.num_blocks; b += 5) {
    double fx[3], fy[3];
    detail::block_forces_cst(k, ux.data(), uy.data(), b, fx, fy);
    for (int i = 0; i < 3; ++i) {
      const int n = 3 * b + i;
      for (const bool along_x : {true, false}) {
        std::vector<double>& u = along_x ? ux : uy;
        const double keep = u[n];
        u[n] = keep + step;
        const double up = block_strain_energy(m, ux.data(), uy.data(), true);
        u[n] = keep - step;
        const double down = block_strain_energy(m, ux.data(), uy.data(), true);
        u[n] = keep;
        const double gradient = -(up - down) / (2.0 * step);
        const double f = along_x ? fx[i] : fy[i];
        const double scale = std::max(std::abs(fx[i]), std::abs(fy[i]));
        EXPECT_NEAR(f, gradient, kGradientTolerance * scale)
            << "block " << b << ", node " << i << (along_x ? " x" : " y");
      }
    }
  }
}

// A free 8 x 6 mm plate spun rigidly at 1000 rad/s (rim speed 5 m/s) for 1 ms: 1 rad. The
// co-rotational plate turns by 1 rad, keeps its size and its kinetic energy (the centrifugal
// stretch holds about 1e-6 of it). The linear plate sees no strain in the spin's velocity field
// (its gradient is skew), so its nodes run on straight tangents: it grows by sqrt(2) at no
// stress.
TEST(Corotation, AFreePlateSpunThroughOneRadianTurnsAndKeepsItsSize) {
  const Model m = build_model(testing::square_grid(8, 6, kH, -4e-3, -3e-3), testing::granite(),
                              testing::mesh_settings(kH), kThickness);
  const double omega = 1000.0, t_end = 1.0 / omega;
  auto run = [&](bool corotational) {
    SimulationOptions opt;
    opt.intact_interfaces = data::IntactInterfaces::shared_nodes;
    opt.corotational_blocks = corotational;
    opt.end_time_s = t_end;
    opt.incident.mode = PlatenMode::none;
    opt.transmitted.mode = PlatenMode::none;
    for (int f = 0; f <= 10; ++f) opt.output_times_s.push_back(t_end * f / 10);
    opt.initial_vx.resize(m.num_nodes());
    opt.initial_vy.resize(m.num_nodes());
    for (int n = 0; n < m.num_nodes(); ++n) {
      opt.initial_vx[n] = -omega * m.y0[n];
      opt.initial_vy[n] = omega * m.x0[n];
    }
    const SimulationResult r = simulate(m, {}, {}, opt);
    EXPECT_TRUE(r.ok()) << r.message;
    return r;
  };
  // Largest |1 - |x| / |X|| and mean turn of the nodes away from the centre, at the end.
  auto shape = [&](const Frame& f, double* size_change, double* turn) {
    *size_change = 0.0;
    double sum = 0.0;
    int count = 0;
    for (int n = 0; n < m.num_nodes(); ++n) {
      const double r0 = std::hypot(m.x0[n], m.y0[n]);
      if (r0 < 2e-3) continue;
      const double x = m.x0[n] + f.ux[n], y = m.y0[n] + f.uy[n];
      *size_change = std::max(*size_change, std::abs(std::hypot(x, y) / r0 - 1.0));
      sum += std::remainder(std::atan2(y, x) - std::atan2(m.y0[n], m.x0[n]), 2.0 * M_PI);
      ++count;
    }
    *turn = sum / count;
  };
  const SimulationResult corot = run(true);
  ASSERT_EQ(corot.frames.size(), 11u);
  const double k0 = corot.frames.front().energy.kinetic_J;
  ASSERT_GT(k0, 0.0);
  for (const Frame& f : corot.frames) {
    EXPECT_NEAR(f.energy.kinetic_J, k0, kSpinEnergyTolerance * k0) << "t = " << f.time_s;
    EXPECT_LT(f.energy.block_strain_J, kSpinEnergyTolerance * k0) << "t = " << f.time_s;
    EXPECT_NEAR(f.energy.mechanical_J(), k0, kSpinEnergyTolerance * k0) << "t = " << f.time_s;
  }
  double size_change = 0.0, turn = 0.0;
  shape(corot.frames.back(), &size_change, &turn);
  EXPECT_LT(size_change, kSpinShapeTolerance);
  EXPECT_NEAR(turn, omega * t_end, kSpinShapeTolerance);
  std::printf("co-rotational: size change %.3g, turn %.4f rad\n", size_change, turn);

  const SimulationResult linear = run(false);
  ASSERT_EQ(linear.frames.size(), 11u);
  shape(linear.frames.back(), &size_change, &turn);
  std::printf("linear: size change %.3g, turn %.4f rad\n", size_change, turn);
  EXPECT_GT(size_change, 0.3) << "the linear plate kept its size: the test shows nothing";
}

}  // namespace
}  // namespace kolsky::solver
