#pragma once
// The force kernel shared by the integrator, internal_forces() and the stable-step estimate.
#include <cassert>
#include <cstdint>

#include "corotation.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver::detail {

struct KernelView {
  const float* __restrict grad_x;
  const float* __restrict grad_y;
  const double* __restrict grad_x64;  // double gradients (shared-nodes kernel: exact FE)
  const double* __restrict grad_y64;
  const double* __restrict volume;
  const int* __restrict partner_start;
  const int* __restrict partner_end;
  const int* __restrict start_spring;
  const float* __restrict sxx;
  const float* __restrict syy;
  const float* __restrict sxy;
  double d11, d12, d33, s;
  // Shared-nodes blocks co-rotational (corotation.h; block_forces_cst() only).
  bool corotational = false;

  explicit KernelView(const Model& m)
      : grad_x(m.kernel_grad_x.data()),
        grad_y(m.kernel_grad_y.data()),
        grad_x64(m.grad_x.data()),
        grad_y64(m.grad_y.data()),
        volume(m.volume.data()),
        partner_start(m.partner_start.data()),
        partner_end(m.partner_end.data()),
        start_spring(m.start_spring.data()),
        sxx(m.kernel_sxx.data()),
        syy(m.kernel_syy.data()),
        sxy(m.kernel_sxy.data()),
        d11(m.d11),
        d12(m.d12),
        d33(m.d33),
        s(m.semi_spring_fraction) {}
};

// Forces on the three nodes of block b (f = -K u restricted to its rows): the block's own
// constant-strain stiffness plus its share of every intact semi-spring on its edges.
// Gather-style: reads neighbours' displacements, writes only its own three nodes. Boundary
// edges have zero spring tensors and partners equal to their own nodes, so need no branch.
// kAllIntact: every spring intact (`intact` unused). Otherwise `intact` holds each
// semi-spring's weight: 0/1 flags (std::uint8_t) or 1 - damage (float, softening).
template <bool kAllIntact, typename Weight = std::uint8_t>
inline __attribute__((always_inline)) void block_forces(const KernelView& k, const Weight* intact,
                                                        const double* __restrict ux,
                                                        const double* __restrict uy, int b,
                                                        double* fx, double* fy) {
  const int n0 = 3 * b;
  const double gx[3] = {k.grad_x[n0], k.grad_x[n0 + 1], k.grad_x[n0 + 2]};
  const double gy[3] = {k.grad_y[n0], k.grad_y[n0 + 1], k.grad_y[n0 + 2]};
  const double ax[3] = {ux[n0], ux[n0 + 1], ux[n0 + 2]};
  const double ay[3] = {uy[n0], uy[n0 + 1], uy[n0 + 2]};
  const double exx = gx[0] * ax[0] + gx[1] * ax[1] + gx[2] * ax[2];
  const double eyy = gy[0] * ay[0] + gy[1] * ay[1] + gy[2] * ay[2];
  const double gxy =
      gy[0] * ax[0] + gy[1] * ax[1] + gy[2] * ax[2] + gx[0] * ay[0] + gx[1] * ay[1] + gx[2] * ay[2];
  const double v = k.volume[b];
  const double sx = v * (k.d11 * exx + k.d12 * eyy);
  const double sy = v * (k.d12 * exx + k.d11 * eyy);
  const double sq = v * k.d33 * gxy;
  double gx0 = 0, gy0 = 0, gx1 = 0, gy1 = 0, gx2 = 0, gy2 = 0;  // spring forces per node
  double* const sfx[3] = {&gx0, &gx1, &gx2};
  double* const sfy[3] = {&gy0, &gy1, &gy2};
  const double s = k.s, r = 1.0 - s;
#pragma GCC unroll 3
  for (int j = 0; j < 3; ++j) {
    const int be = n0 + j;
    const int j1 = j == 2 ? 0 : j + 1;
    const int p0 = k.partner_start[be], p1 = k.partner_end[be];
    // Gaps at the two vertices of the edge: partner's coincident node minus own node.
    const double e0x = ux[p0] - ax[j], e0y = uy[p0] - ay[j];
    const double e1x = ux[p1] - ax[j1], e1y = uy[p1] - ay[j1];
    double d0x = r * e0x + s * e1x, d0y = r * e0y + s * e1y;
    double d1x = s * e0x + r * e1x, d1y = s * e0y + r * e1y;
    if constexpr (!kAllIntact) {
      const int sp = k.start_spring[be];
      if (sp >= 0) {
        const double w0 = static_cast<double>(intact[sp]);
        const double w1 = static_cast<double>(intact[sp ^ 1]);
        d0x *= w0;
        d0y *= w0;
        d1x *= w1;
        d1y *= w1;
      }
    }
    const double kxx = k.sxx[be], kyy = k.syy[be], kxy = k.sxy[be];  // float -> double
    const double f0x = kxx * d0x + kxy * d0y, f0y = kxy * d0x + kyy * d0y;
    const double f1x = kxx * d1x + kxy * d1y, f1y = kxy * d1x + kyy * d1y;
    *sfx[j] += r * f0x + s * f1x;
    *sfy[j] += r * f0y + s * f1y;
    *sfx[j1] += s * f0x + r * f1x;
    *sfy[j1] += s * f0y + r * f1y;
  }
  fx[0] = gx0 - (gx[0] * sx + gy[0] * sq);
  fy[0] = gy0 - (gy[0] * sy + gx[0] * sq);
  fx[1] = gx1 - (gx[1] * sx + gy[1] * sq);
  fy[1] = gy1 - (gy[1] * sy + gx[1] * sq);
  fx[2] = gx2 - (gx[2] * sx + gy[2] * sq);
  fy[2] = gy2 - (gy[2] * sy + gx[2] * sq);
}

// The constant-strain stresses (t: xx, yy, xy) and nodal forces of a block from its node
// gradients (gx, gy), displacements (ax, ay) and volume v: for T = double one block, for a
// two-lane vector two blocks at once with the same operations in the same order per lane.
template <typename T>
inline __attribute__((always_inline)) void cst_stress_and_forces(const KernelView& k, const T* gx,
                                                                 const T* gy, const T* ax,
                                                                 const T* ay, T v, T* t, T* fx,
                                                                 T* fy) {
  const T exx = gx[0] * ax[0] + gx[1] * ax[1] + gx[2] * ax[2];
  const T eyy = gy[0] * ay[0] + gy[1] * ay[1] + gy[2] * ay[2];
  const T gxy =
      gy[0] * ax[0] + gy[1] * ax[1] + gy[2] * ax[2] + gx[0] * ay[0] + gx[1] * ay[1] + gx[2] * ay[2];
  t[0] = k.d11 * exx + k.d12 * eyy;
  t[1] = k.d12 * exx + k.d11 * eyy;
  t[2] = k.d33 * gxy;
  const T sx = v * t[0], sy = v * t[1], sq = v * t[2];
  for (int i = 0; i < 3; ++i) {
    fx[i] = -(gx[i] * sx + gy[i] * sq);
    fy[i] = -(gy[i] * sy + gx[i] * sq);
  }
}

// The co-rotational form of cst_stress_and_forces() for one block (corotation.h): t receives
// the local stress S (in the block's reference axes, as the interfaces' reference normals
// need), the forces are -v R S g_i.
inline void cst_corotational_stress_and_forces(const KernelView& k, const double* gx,
                                               const double* gy, const double* ax, const double* ay,
                                               double v, double* t, double* fx, double* fy) {
  const double h11 = gx[0] * ax[0] + gx[1] * ax[1] + gx[2] * ax[2];
  const double h12 = gy[0] * ax[0] + gy[1] * ax[1] + gy[2] * ax[2];
  const double h21 = gx[0] * ay[0] + gx[1] * ay[1] + gx[2] * ay[2];
  const double h22 = gy[0] * ay[0] + gy[1] * ay[1] + gy[2] * ay[2];
  const CorotatedStress r = corotated_stress(k.d11, k.d12, k.d33, h11, h12, h21, h22);
  t[0] = r.s11;
  t[1] = r.s22;
  t[2] = r.s12;
  const double c = r.cos_theta, s = r.sin_theta;
  const double p11 = v * (c * r.s11 - s * r.s12), p12 = v * (c * r.s12 - s * r.s22);
  const double p21 = v * (s * r.s11 + c * r.s12), p22 = v * (s * r.s12 + c * r.s22);
  for (int i = 0; i < 3; ++i) {
    fx[i] = -(p11 * gx[i] + p12 * gy[i]);
    fy[i] = -(p21 * gx[i] + p22 * gy[i]);
  }
}

// The block's own constant-strain forces only (no springs): the shared-nodes mode, where every
// intact semi-spring has an exactly zero gap and every broken one a zero weight. When `stress`
// is given, the block's stresses (Pa: xx, yy, xy) are written to stress[0..2].
inline __attribute__((always_inline)) void block_forces_cst(const KernelView& k,
                                                            const double* __restrict ux,
                                                            const double* __restrict uy, int b,
                                                            double* fx, double* fy,
                                                            double* stress = nullptr) {
  const int n0 = 3 * b;
  const double gx[3] = {k.grad_x64[n0], k.grad_x64[n0 + 1], k.grad_x64[n0 + 2]};
  const double gy[3] = {k.grad_y64[n0], k.grad_y64[n0 + 1], k.grad_y64[n0 + 2]};
  const double ax[3] = {ux[n0], ux[n0 + 1], ux[n0 + 2]};
  const double ay[3] = {uy[n0], uy[n0 + 1], uy[n0 + 2]};
  double t[3];
  if (k.corotational) {
    cst_corotational_stress_and_forces(k, gx, gy, ax, ay, k.volume[b], t, fx, fy);
  } else {
    cst_stress_and_forces(k, gx, gy, ax, ay, k.volume[b], t, fx, fy);
  }
  if (stress != nullptr) {
    stress[0] = t[0];
    stress[1] = t[1];
    stress[2] = t[2];
  }
}

// block_forces_cst() of linear blocks b and b + 1 at once, as two-lane vectors (lane 0: block
// b): the same bits. fx, fy, stress point at block b's entries (block b + 1's follow); stress may
// be nullptr.
inline __attribute__((always_inline)) void block_forces_cst_pair(const KernelView& k,
                                                                 const double* __restrict ux,
                                                                 const double* __restrict uy, int b,
                                                                 double* fx, double* fy,
                                                                 double* stress) {
  assert(!k.corotational);  // linear blocks only: the caller takes one block at a time
  using Pair = double __attribute__((vector_size(16)));
  const int n0 = 3 * b;
  auto lanes = [n0](const double* a, int i) { return Pair{a[n0 + i], a[n0 + 3 + i]}; };
  const Pair gx[3] = {lanes(k.grad_x64, 0), lanes(k.grad_x64, 1), lanes(k.grad_x64, 2)};
  const Pair gy[3] = {lanes(k.grad_y64, 0), lanes(k.grad_y64, 1), lanes(k.grad_y64, 2)};
  const Pair ax[3] = {lanes(ux, 0), lanes(ux, 1), lanes(ux, 2)};
  const Pair ay[3] = {lanes(uy, 0), lanes(uy, 1), lanes(uy, 2)};
  Pair t[3], f_x[3], f_y[3];
  cst_stress_and_forces(k, gx, gy, ax, ay, Pair{k.volume[b], k.volume[b + 1]}, t, f_x, f_y);
  for (int l = 0; l < 2; ++l) {
    for (int i = 0; i < 3; ++i) {
      fx[3 * l + i] = f_x[i][l];
      fy[3 * l + i] = f_y[i][l];
      if (stress != nullptr) stress[3 * l + i] = t[i][l];
    }
  }
}

}  // namespace kolsky::solver::detail
