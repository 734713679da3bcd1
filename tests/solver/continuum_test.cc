// Continuum limit: an intact CDEM mesh against a conventional shared-node CST finite-element
// solution of the same mesh, assembled here independently. docs/solver.md states the added
// compliance as about 2 / (factor * P) (P = ModelOptions::penalty), bounded by
// kStatedErrorCoefficient / (factor * P).
#include <gtest/gtest.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <vector>

#include "kolsky/solver/model.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

constexpr double kStatedErrorCoefficient = 3.0;

struct Problem {
  double length = 0.02, height = 0.01, thickness = 0.01;
  double axial_Pa = 10e6, shear_Pa = 2e6;  // traction on the right edge (x = +L/2)
};

// Shared-node FE: tip displacement (mean ux, uy over the right-edge vertices).
std::pair<double, double> fe_tip(const Mesh& mesh, const data::Material& mat, const Problem& p) {
  const int nv = static_cast<int>(mesh.vertices.size());
  const double E = mat.youngs_modulus_Pa, nu = mat.poisson_ratio;
  const double d11 = E / (1 - nu * nu), d12 = nu * d11, d33 = E / (2 * (1 + nu));
  std::vector<Eigen::Triplet<double>> trip;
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
    const Eigen::Matrix<double, 6, 6> K = 0.5 * two_a * p.thickness * B.transpose() * D * B;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j)
        trip.emplace_back(2 * t[i / 2] + i % 2, 2 * t[j / 2] + j % 2, K(i, j));
    }
  }
  Eigen::VectorXd f = Eigen::VectorXd::Zero(2 * nv);
  for (const auto& e : mesh.boundary_edges) {
    if (e.tag != BoundaryTag::transmitted_end) continue;
    const double len = std::abs(mesh.vertices[e.b].y - mesh.vertices[e.a].y);
    for (const int v : {e.a, e.b}) {
      f[2 * v] += 0.5 * p.axial_Pa * p.thickness * len;
      f[2 * v + 1] += 0.5 * p.shear_Pa * p.thickness * len;
    }
  }
  // Clamp the left edge with large diagonal terms replaced by identity rows.
  std::vector<char> fixed(2 * nv, 0);
  for (int v = 0; v < nv; ++v) {
    if (std::abs(mesh.vertices[v].x + 0.5 * p.length) < 1e-12) fixed[2 * v] = fixed[2 * v + 1] = 1;
  }
  std::vector<Eigen::Triplet<double>> kept;
  for (const auto& tr : trip) {
    if (!fixed[tr.row()] && !fixed[tr.col()]) kept.push_back(tr);
  }
  for (int i = 0; i < 2 * nv; ++i) {
    if (fixed[i]) {
      kept.emplace_back(i, i, 1.0);
      f[i] = 0.0;
    }
  }
  Eigen::SparseMatrix<double> K(2 * nv, 2 * nv);
  K.setFromTriplets(kept.begin(), kept.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(K);
  const Eigen::VectorXd u = solver.solve(f);
  double sx = 0, sy = 0;
  int n = 0;
  for (int v = 0; v < nv; ++v) {
    if (std::abs(mesh.vertices[v].x - 0.5 * p.length) < 1e-12) {
      sx += u[2 * v];
      sy += u[2 * v + 1];
      ++n;
    }
  }
  return {sx / n, sy / n};
}

// CDEM static solution by conjugate gradients on the model's own force kernel.
std::pair<double, double> cdem_tip(const Model& m, const Problem& p) {
  const int nn = m.num_nodes();
  std::vector<char> fixed(nn, 0), loaded(nn, 0);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(2 * nn);
  for (int n = 0; n < nn; ++n) fixed[n] = std::abs(m.x0[n] + 0.5 * p.length) < 1e-12;
  for (int b = 0; b < m.num_blocks; ++b) {
    for (int j = 0; j < 3; ++j) {
      const int a = 3 * b + j, c = 3 * b + (j + 1) % 3;
      if (m.neighbour_block[3 * b + j] >= 0) continue;
      if (std::abs(m.x0[a] - 0.5 * p.length) > 1e-12 || std::abs(m.x0[c] - 0.5 * p.length) > 1e-12)
        continue;
      const double len = std::abs(m.y0[c] - m.y0[a]);
      for (const int n : {a, c}) {
        f[n] += 0.5 * p.axial_Pa * p.thickness * len;
        f[nn + n] += 0.5 * p.shear_Pa * p.thickness * len;
        loaded[n] = 1;
      }
    }
  }
  std::vector<double> ux(nn), uy(nn), fx(nn), fy(nn);
  auto apply = [&](const Eigen::VectorXd& x) {
    for (int n = 0; n < nn; ++n) {
      ux[n] = fixed[n] ? 0.0 : x[n];
      uy[n] = fixed[n] ? 0.0 : x[nn + n];
    }
    internal_forces(m, nullptr, ux.data(), uy.data(), fx.data(), fy.data());
    Eigen::VectorXd y(2 * nn);
    for (int n = 0; n < nn; ++n) {
      y[n] = fixed[n] ? x[n] : -fx[n];
      y[nn + n] = fixed[n] ? x[nn + n] : -fy[n];
    }
    return y;
  };
  // Jacobi-preconditioned CG.
  Eigen::VectorXd diag(2 * nn);
  {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(2 * nn);
    for (int i = 0; i < 2 * nn; ++i) diag[i] = 0.0;
    for (int i = 0; i < 2 * nn; ++i) {
      e[i] = 1.0;
      diag[i] = apply(e)[i];
      e[i] = 0.0;
    }
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * nn), r = f, z = r.cwiseQuotient(diag), d = z;
  double rz = r.dot(z);
  for (int it = 0; it < 20000 && r.norm() > 1e-13 * f.norm(); ++it) {
    const Eigen::VectorXd q = apply(d);
    const double a = rz / d.dot(q);
    x += a * d;
    r -= a * q;
    z = r.cwiseQuotient(diag);
    const double rz_new = r.dot(z);
    d = z + (rz_new / rz) * d;
    rz = rz_new;
  }
  EXPECT_LE(r.norm(), 1e-10 * f.norm());
  double sx = 0, sy = 0;
  int n = 0;
  for (int i = 0; i < nn; ++i) {
    if (!loaded[i]) continue;
    sx += x[i];
    sy += x[nn + i];
    ++n;
  }
  return {sx / n, sy / n};
}

TEST(Continuum, IntactMeshMatchesSharedNodeFiniteElementsWithinTheStatedCompliance) {
  const Problem p;
  const data::Material mat = testing::granite();
  const Mesh mesh = mesh_specimen(testing::rectangle(p.length, p.height, p.thickness),
                                  testing::mesh_settings(2e-3));
  const auto [fe_x, fe_y] = fe_tip(mesh, mat, p);
  ASSERT_GT(fe_x, 0.0);
  ASSERT_GT(fe_y, 0.0);
  const ModelOptions mo;
  double previous_error_x = 0.0;
  for (const double factor : {1.0, 4.0}) {
    data::MeshSettings ms = testing::mesh_settings(2e-3);
    ms.spring_normal_stiffness_factor = factor;
    ms.spring_shear_stiffness_factor = factor;
    const Model model = build_model(mesh, mat, ms, p.thickness, mo);
    const auto [cx, cy] = cdem_tip(model, p);
    const double bound = kStatedErrorCoefficient / (factor * mo.penalty);
    const double ex = cx / fe_x - 1.0, ey = cy / fe_y - 1.0;
    // Springs only add compliance, by at most the stated bound.
    EXPECT_GT(ex, 0.0) << "factor " << factor;
    EXPECT_GT(ey, 0.0) << "factor " << factor;
    EXPECT_LT(ex, bound) << "factor " << factor;
    EXPECT_LT(ey, bound) << "factor " << factor;
    if (factor == 4.0) {
      // The added compliance scales as 1 / factor (within 10 %).
      EXPECT_NEAR(previous_error_x / ex, 4.0, 0.4);
    }
    previous_error_x = ex;
    std::printf("factor %g: relative tip displacement excess x %.4g, y %.4g\n", factor, ex, ey);
  }
}

}  // namespace
}  // namespace kolsky::solver
