#include "kolsky/dic/strain.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <string>

namespace kolsky::dic {

bool StrainOptions::validate(std::string* error) const {
  if (radius_grid_points < 1) {
    if (error) *error = "strain radius must be at least 1 grid step";
    return false;
  }
  if (min_points < 3) {
    if (error) *error = "strain fit needs at least 3 points";
    return false;
  }
  return true;
}

StrainTensor green_lagrange(const DisplacementGradient& g) {
  return {g.ux + 0.5 * (g.ux * g.ux + g.vx * g.vx), g.vy + 0.5 * (g.uy * g.uy + g.vy * g.vy),
          0.5 * (g.uy + g.vx + g.ux * g.uy + g.vx * g.vy)};
}

StrainTensor eulerian_almansi(const DisplacementGradient& g) {
  // b = F F^T; e = (I - b^-1) / 2.
  const double f11 = 1.0 + g.ux, f12 = g.uy, f21 = g.vx, f22 = 1.0 + g.vy;
  const double b11 = f11 * f11 + f12 * f12, b12 = f11 * f21 + f12 * f22;
  const double b22 = f21 * f21 + f22 * f22;
  const double det = b11 * b22 - b12 * b12;
  return {0.5 * (1.0 - b22 / det), 0.5 * (1.0 - b11 / det), 0.5 * (b12 / det)};
}

StrainField compute_strains(const Grid& grid,
                            const std::vector<std::optional<Displacement>>& displacement,
                            const StrainOptions& options) {
  const std::size_t n = grid.size();
  StrainField out;
  out.gradient.assign(n, std::nullopt);
  out.green_lagrange.assign(n, std::nullopt);
  out.eulerian_almansi.assign(n, std::nullopt);
  const int radius = options.radius_grid_points;
  const int side = 2 * radius + 1;
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t k = 0; k < n; ++k) {
    if (!displacement[k]) continue;
    std::vector<unsigned char> seen(static_cast<std::size_t>(side) * side, 0);
    std::vector<int> stack{static_cast<int>(k)};
    seen[static_cast<std::size_t>(radius) * side + radius] = 1;
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d bu = Eigen::Vector3d::Zero(), bv = Eigen::Vector3d::Zero();
    int count = 0;
    const int ic = grid.lattice_i[k], jc = grid.lattice_j[k];
    while (!stack.empty()) {
      const int q = stack.back();
      stack.pop_back();
      const double dx = grid.x_px[q] - grid.x_px[k], dy = grid.y_px[q] - grid.y_px[k];
      const Eigen::Vector3d phi(1.0, dx, dy);
      a += phi * phi.transpose();
      bu += phi * displacement[q]->u;
      bv += phi * displacement[q]->v;
      ++count;
      const int i = grid.lattice_i[q], j = grid.lattice_j[q];
      const int ni[4] = {i + 1, i - 1, i, i}, nj[4] = {j, j, j + 1, j - 1};
      for (int e = 0; e < 4; ++e) {
        const int di = ni[e] - ic, dj = nj[e] - jc;
        if (di * di + dj * dj > radius * radius) continue;
        const std::size_t s = static_cast<std::size_t>(dj + radius) * side + di + radius;
        if (seen[s]) continue;
        const auto p = grid.point_at(ni[e], nj[e]);
        if (!p || !displacement[*p]) continue;
        seen[s] = 1;
        stack.push_back(*p);
      }
    }
    if (count < options.min_points) continue;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(a);
    if (ldlt.info() != Eigen::Success ||
        !(std::abs(a.determinant()) > 1e-9 * a.trace() * a.trace() * a.trace()))
      continue;
    const Eigen::Vector3d cu = ldlt.solve(bu), cv = ldlt.solve(bv);
    const DisplacementGradient g{cu[1], cu[2], cv[1], cv[2]};
    out.gradient[k] = g;
    out.green_lagrange[k] = green_lagrange(g);
    out.eulerian_almansi[k] = eulerian_almansi(g);
  }
  return out;
}

}  // namespace kolsky::dic
