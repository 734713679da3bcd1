#pragma once
// The four node copies an edge joins (model.h: edge e between blocks a and b, local edges ja and
// jb): a0 / b0 at the edge's first vertex, a1 / b1 at the second. A semi-spring 2 e + k sits at
// the fraction semi_spring_fraction of the edge from its own vertex: weight point_w0 on the
// copies 0 (1 - s for k = 0, s for k = 1), the rest on the copies 1.
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

struct EdgeCopies {
  int a0, a1, b0, b1;
};

inline EdgeCopies edge_copies(const Model& m, int edge) {
  const int a = m.edge_block_a[edge], b = m.edge_block_b[edge];
  const int ja = m.edge_local_a[edge], jb = m.edge_local_b[edge];
  return {3 * a + ja, 3 * a + (ja + 1) % 3, 3 * b + (jb + 1) % 3, 3 * b + jb};
}

inline double point_w0(const Model& m, int k) {
  return k == 0 ? 1.0 - m.semi_spring_fraction : m.semi_spring_fraction;
}

}  // namespace kolsky::solver::detail
