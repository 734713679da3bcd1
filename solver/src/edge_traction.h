// Traction on an interface from the stresses of the two blocks it joins: the breaking check of
// the shared-nodes mode, and of the springs mode with BreakingTraction::block_stress.
#pragma once

#include "kolsky/solver/fracture.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

struct EdgeTraction {
  double normal_Pa, shear_Pa, pressure_Pa;
};

// `stress` holds the blocks' CST stresses (Pa; xx, yy, xy at 3 b + 0..2). The traction of
// their mean on edge e (normal positive in tension, shear along the edge's tangent), and the
// mean of their pressures (Eq. 6).
inline EdgeTraction edge_traction(const Model& m, const double* stress, int e) {
  const int a = m.edge_block_a[e], b = m.edge_block_b[e];
  const double* sa = stress + 3 * a;
  const double* sb = stress + 3 * b;
  const double xx = 0.5 * (sa[0] + sb[0]), yy = 0.5 * (sa[1] + sb[1]);
  const double xy = 0.5 * (sa[2] + sb[2]);
  const double nx = m.edge_nx[e], ny = m.edge_ny[e];
  const double tx = xx * nx + xy * ny, ty = xy * nx + yy * ny;  // T = sigma n
  EdgeTraction t;
  t.normal_Pa = tx * nx + ty * ny;
  t.shear_Pa = -tx * ny + ty * nx;
  t.pressure_Pa = 0.5 * (block_pressure_Pa(sa[0], sa[1], m.plane, m.poisson_ratio) +
                         block_pressure_Pa(sb[0], sb[1], m.plane, m.poisson_ratio));
  return t;
}

}  // namespace kolsky::solver::detail
