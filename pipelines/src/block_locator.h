#pragma once
// Internal: finds the block (triangle) of a mesh that holds a reference point, on a uniform
// grid of triangle bounding boxes, and interpolates nodal values there (linear blocks).
#include <array>
#include <vector>

#include "kolsky/data/case_file.h"

namespace kolsky::pipelines::detail {

class BlockLocator {
 public:
  // nodes: n x 2 reference positions; triangles: m x 3 node indices.
  BlockLocator(const data::RowMatrixXd& nodes, const data::RowMatrixXi& triangles);
  // Block index and barycentric weights of (x, y), or -1 outside every block.
  int find(double x, double y, std::array<double, 3>* weights) const;
  const data::RowMatrixXi& triangles() const { return triangles_; }

 private:
  data::RowMatrixXd nodes_;
  data::RowMatrixXi triangles_;
  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
};

}  // namespace kolsky::pipelines::detail
