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

// The gaps d (neighbour minus own, m) at the two semi-springs of edge e at u:
// d_k = w0_k (u_b0 - u_a0) + (1 - w0_k) (u_b1 - u_a1), in x[k], y[k].
struct SemiSpringGaps {
  double x[2], y[2];
};
inline SemiSpringGaps semi_spring_gaps(const Model& m, const double* ux, const double* uy, int e) {
  const double s = m.semi_spring_fraction, r = 1.0 - s;
  const EdgeCopies c = edge_copies(m, e);
  const double e0x = ux[c.b0] - ux[c.a0], e0y = uy[c.b0] - uy[c.a0];
  const double e1x = ux[c.b1] - ux[c.a1], e1y = uy[c.b1] - uy[c.a1];
  return {{r * e0x + s * e1x, s * e0x + r * e1x}, {r * e0y + s * e1y, s * e0y + r * e1y}};
}

}  // namespace kolsky::solver::detail
