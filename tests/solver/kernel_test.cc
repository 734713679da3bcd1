// The shared-nodes block kernel (solver/src/kernel.h): the constant-strain forces of a block
// against a uniform strain written out by hand, and the two-block form against the one-block
// form, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "solver_detail.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

constexpr double kH = 1e-3, kThickness = 0.01;
// Stresses of a uniform strain to this fraction of the largest (a few roundings).
constexpr double kStressTolerance = 1e-12;

Model grid_model() {
  return build_model(testing::square_grid(7, 5, kH), testing::granite(), testing::mesh_settings(kH),
                     kThickness);
}

// u = (e_xx x + g y / 2, e_yy y + g x / 2): the strain (e_xx, e_yy, g) in every block, whose
// stress is the plane model's D times it. The forces of a uniform stress sum to zero per block.
TEST(BlockKernel, AUniformStrainGivesItsStressInEveryBlock) {
  const Model m = grid_model();
  const double exx = 2e-4, eyy = -7e-5, g = 3e-4;
  std::vector<double> ux(m.num_nodes()), uy(m.num_nodes());
  for (int n = 0; n < m.num_nodes(); ++n) {
    ux[n] = exx * m.x0[n] + 0.5 * g * m.y0[n];
    uy[n] = eyy * m.y0[n] + 0.5 * g * m.x0[n];
  }
  const double sxx = m.d11 * exx + m.d12 * eyy, syy = m.d12 * exx + m.d11 * eyy, sxy = m.d33 * g;
  const double scale = std::max({std::abs(sxx), std::abs(syy), std::abs(sxy)});
  const detail::KernelView k(m);
  for (int b = 0; b < m.num_blocks; ++b) {
    double fx[3], fy[3], stress[3];
    detail::block_forces_cst(k, ux.data(), uy.data(), b, fx, fy, stress);
    EXPECT_NEAR(stress[0], sxx, kStressTolerance * scale) << "block " << b;
    EXPECT_NEAR(stress[1], syy, kStressTolerance * scale) << "block " << b;
    EXPECT_NEAR(stress[2], sxy, kStressTolerance * scale) << "block " << b;
    const double force_scale = scale * m.volume[b] / kH;
    EXPECT_NEAR(fx[0] + fx[1] + fx[2], 0.0, 1e-12 * force_scale) << "block " << b;
    EXPECT_NEAR(fy[0] + fy[1] + fy[2], 0.0, 1e-12 * force_scale) << "block " << b;
  }
}

// The pass of the shared-nodes mode takes blocks in pairs: the same forces and stresses, bit for
// bit, as one block at a time, at random displacements.
TEST(BlockKernel, TheTwoBlockFormGivesTheSameBitsAsTheOneBlockForm) {
  const Model m = grid_model();
  std::mt19937 rng(20261221);
  std::uniform_real_distribution<double> gap(-3e-6, 3e-6);
  std::vector<double> ux(m.num_nodes()), uy(m.num_nodes());
  for (int n = 0; n < m.num_nodes(); ++n) {
    ux[n] = gap(rng);
    uy[n] = gap(rng);
  }
  const detail::KernelView k(m);
  ASSERT_GE(m.num_blocks, 2);
  for (int b = 0; b + 1 < m.num_blocks; ++b) {
    double one_fx[6], one_fy[6], one_stress[6], two_fx[6], two_fy[6], two_stress[6];
    detail::block_forces_cst(k, ux.data(), uy.data(), b, one_fx, one_fy, one_stress);
    detail::block_forces_cst(k, ux.data(), uy.data(), b + 1, one_fx + 3, one_fy + 3,
                             one_stress + 3);
    detail::block_forces_cst_pair(k, ux.data(), uy.data(), b, two_fx, two_fy, two_stress);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(one_fx[i], two_fx[i]) << "blocks " << b << ", " << b + 1 << ", entry " << i;
      EXPECT_EQ(one_fy[i], two_fy[i]) << "blocks " << b << ", " << b + 1 << ", entry " << i;
      EXPECT_EQ(one_stress[i], two_stress[i]) << "blocks " << b << ", " << b + 1 << ", entry " << i;
    }
  }
}

}  // namespace
}  // namespace kolsky::solver
