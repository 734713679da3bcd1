#pragma once
// The constant strain of a CST block (every node copy 3 b + i, i = 0..2): eps = B u_block with
// the reference node gradients of model.h, in engineering shear (gamma_xy). The one evaluation
// of the outputs (block_stresses, block_strain_energy) and of the springs mode's breaking
// check; the integrators' kernels (kernel.h) fuse it with the forces.
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

struct CstStrain {
  double exx, eyy, gxy;
};

inline CstStrain cst_strain(const Model& m, const double* ux, const double* uy, int b) {
  double exx = 0.0, eyy = 0.0, gxy = 0.0;
  for (int i = 0; i < 3; ++i) {
    const int n = 3 * b + i;
    exx += m.grad_x[n] * ux[n];
    eyy += m.grad_y[n] * uy[n];
    gxy += m.grad_y[n] * ux[n] + m.grad_x[n] * uy[n];
  }
  return {exx, eyy, gxy};
}

}  // namespace kolsky::solver::detail
