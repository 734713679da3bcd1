#pragma once
// Co-rotational constant-strain blocks (docs/solver.md "Co-rotation"). For a block's
// displacement gradient H, F = I + H = R U (polar decomposition: R a rotation by theta, U
// symmetric positive), the Biot strain E = U - I, the local stress S = D E (the plane isotropic
// D of the model: d11, d12, d33 on the engineering shear) and the first Piola stress P = R S.
// S is a polynomial in U for an isotropic D, so P is exactly dW/dF of W = E : D : E / 2: the
// block's forces f_i = -v P g_i (g_i its reference node gradients) conserve W + kinetic energy
// under any rigid rotation, where the linear forces f_i = -v (D sym H) g_i treat a rotation as
// a strain. For small H it is the linear block to first order.
#include <cassert>
#include <cmath>

namespace kolsky::solver::detail {

struct CorotatedStress {
  double cos_theta, sin_theta;  // R
  double e11, e22, g12;         // Biot strain (g12 engineering: 2 E12)
  double s11, s22, s12;         // local stress S = D E (Pa)
};

// From the displacement gradient h_ij = d u_i / d X_j. A block turned inside out (det F <= 0)
// is a programmer's or the step's failure: U is then no longer F's stretch.
inline CorotatedStress corotated_stress(double d11, double d12, double d33, double h11, double h12,
                                        double h21, double h22) {
  const double f11 = 1.0 + h11, f22 = 1.0 + h22;
  const double a = f11 + f22, b = h21 - h12;  // R = [[a, -b], [b, a]] / |(a, b)|
  const double norm = std::sqrt(a * a + b * b);
  assert(norm > 0.0);
  CorotatedStress r;
  const double inv_norm = 1.0 / norm;
  r.cos_theta = a * inv_norm;
  r.sin_theta = b * inv_norm;
  const double c = r.cos_theta, s = r.sin_theta;
  // U = R^T F, symmetric by the choice of R: u12 - u21 = (a (h12 - h21) + b (f11 + f22)) / norm
  // = 0.
  const double u11 = c * f11 + s * h21;
  const double u22 = -s * h12 + c * f22;
  const double u12 = c * h12 + s * f22;
  const double u21 = -s * f11 + c * h21;
  r.e11 = u11 - 1.0;
  r.e22 = u22 - 1.0;
  r.g12 = u12 + u21;
  r.s11 = d11 * r.e11 + d12 * r.e22;
  r.s22 = d12 * r.e11 + d11 * r.e22;
  r.s12 = d33 * r.g12;
  return r;
}

// The stress in the global axes, R S R^T (Pa; xx, yy, xy): what a frame shows.
inline void global_stress(const CorotatedStress& r, double* sxx, double* syy, double* sxy) {
  const double c = r.cos_theta, s = r.sin_theta;
  const double cc = c * c, ss = s * s, cs = c * s;
  *sxx = cc * r.s11 + ss * r.s22 - 2.0 * cs * r.s12;
  *syy = ss * r.s11 + cc * r.s22 + 2.0 * cs * r.s12;
  *sxy = cs * (r.s11 - r.s22) + (cc - ss) * r.s12;
}

}  // namespace kolsky::solver::detail
