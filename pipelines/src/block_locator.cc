#include "block_locator.h"

#include <algorithm>
#include <cmath>

namespace kolsky::pipelines::detail {

BlockLocator::BlockLocator(const data::RowMatrixXd& nodes, const data::RowMatrixXi& triangles)
    : nodes_(nodes), triangles_(triangles) {
  if (nodes_.rows() == 0 || triangles_.rows() == 0) return;
  const double xmin = nodes_.col(0).minCoeff(), xmax = nodes_.col(0).maxCoeff();
  const double ymin = nodes_.col(1).minCoeff(), ymax = nodes_.col(1).maxCoeff();
  const double area = std::max((xmax - xmin) * (ymax - ymin), 1e-30);
  cell_ = std::max(std::sqrt(area / static_cast<double>(triangles_.rows())) * 2.0, 1e-12);
  x0_ = xmin;
  y0_ = ymin;
  nx_ = std::max(1, static_cast<int>(std::ceil((xmax - xmin) / cell_)) + 1);
  ny_ = std::max(1, static_cast<int>(std::ceil((ymax - ymin) / cell_)) + 1);
  cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
  for (Eigen::Index t = 0; t < triangles_.rows(); ++t) {
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    for (int k = 0; k < 3; ++k) {
      const auto n = triangles_(t, k);
      lo_x = std::min(lo_x, nodes_(n, 0));
      hi_x = std::max(hi_x, nodes_(n, 0));
      lo_y = std::min(lo_y, nodes_(n, 1));
      hi_y = std::max(hi_y, nodes_(n, 1));
    }
    const int i0 = static_cast<int>((lo_x - x0_) / cell_),
              i1 = static_cast<int>((hi_x - x0_) / cell_);
    const int j0 = static_cast<int>((lo_y - y0_) / cell_),
              j1 = static_cast<int>((hi_y - y0_) / cell_);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i)
        cells_[static_cast<std::size_t>(j) * nx_ + i].push_back(static_cast<int>(t));
    }
  }
}

int BlockLocator::find(double x, double y, std::array<double, 3>* w) const {
  if (cells_.empty()) return -1;
  const int i = static_cast<int>(std::floor((x - x0_) / cell_));
  const int j = static_cast<int>(std::floor((y - y0_) / cell_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return -1;
  for (int t : cells_[static_cast<std::size_t>(j) * nx_ + i]) {
    const auto a = triangles_(t, 0), b = triangles_(t, 1), c = triangles_(t, 2);
    const double ax = nodes_(a, 0), ay = nodes_(a, 1);
    const double det =
        (nodes_(b, 0) - ax) * (nodes_(c, 1) - ay) - (nodes_(c, 0) - ax) * (nodes_(b, 1) - ay);
    if (det == 0.0) continue;
    const double l1 = ((x - ax) * (nodes_(c, 1) - ay) - (nodes_(c, 0) - ax) * (y - ay)) / det;
    const double l2 = ((nodes_(b, 0) - ax) * (y - ay) - (x - ax) * (nodes_(b, 1) - ay)) / det;
    const double l0 = 1.0 - l1 - l2;
    const double eps = -1e-9;
    if (l0 >= eps && l1 >= eps && l2 >= eps) {
      *w = {l0, l1, l2};
      return t;
    }
  }
  return -1;
}

}  // namespace kolsky::pipelines::detail
