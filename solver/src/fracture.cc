#include "kolsky/solver/fracture.h"

#include <algorithm>
#include <cmath>

#include "edge_traction.h"

namespace kolsky::solver {

double spring_shear_strength_Pa(const data::Material& material, double pressure_Pa) {
  return std::max(0.0, data::shear_strength_Pa(material, pressure_Pa));
}

FractureMode breaking_mode(const data::Material& material, double normal_stress_Pa,
                           double shear_stress_Pa, double pressure_Pa) {
  if (normal_stress_Pa > material.tensile_strength_Pa) return FractureMode::tension;
  if (std::abs(shear_stress_Pa) > spring_shear_strength_Pa(material, pressure_Pa))
    return FractureMode::shear;
  return FractureMode::none;
}

double SofteningLaw::full_separation_m() const {
  return std::max(2.0 * fracture_energy_J_m2 / strength_Pa, onset_separation_m());
}

double SofteningLaw::damage(double max_separation_m) const {
  const double d0 = onset_separation_m(), df = full_separation_m();
  if (max_separation_m <= d0) return 0.0;
  if (max_separation_m >= df) return 1.0;
  const double traction = strength_Pa * (df - max_separation_m) / (df - d0);
  return 1.0 - traction / (stiffness_Pa_m * max_separation_m);
}

double SofteningLaw::traction_Pa(double separation_m, double max_separation_m) const {
  const double dmax = std::max(std::abs(separation_m), max_separation_m);
  return (1.0 - damage(dmax)) * stiffness_Pa_m * separation_m;
}

double SofteningLaw::dissipated_J_m2(double max_separation_m) const {
  const double d0 = onset_separation_m(), df = full_separation_m();
  if (max_separation_m <= d0) return 0.0;
  if (max_separation_m >= df) return 0.5 * strength_Pa * df;
  // Area under the law up to delta_max minus the elastic energy still held on the secant.
  const double traction = strength_Pa * (df - max_separation_m) / (df - d0);
  const double under_law =
      0.5 * strength_Pa * d0 + 0.5 * (strength_Pa + traction) * (max_separation_m - d0);
  return under_law - 0.5 * traction * max_separation_m;
}

void spring_position(const Model& model, int spring, double* x_m, double* y_m) {
  const int e = spring / 2, k = spring % 2;
  const int a = model.edge_block_a[e], ja = model.edge_local_a[e];
  const int a0 = 3 * a + ja, a1 = 3 * a + (ja + 1) % 3;
  const double s = model.semi_spring_fraction;
  const double w0 = k == 0 ? 1.0 - s : s, w1 = 1.0 - w0;
  *x_m = w0 * model.x0[a0] + w1 * model.x0[a1];
  *y_m = w0 * model.y0[a0] + w1 * model.y0[a1];
}

namespace {

// Pressure (Eq. 6) of every block; with `stress`, also its CST stresses (xx, yy, xy at 3 b).
void block_pressures(const Model& model, const double* ux, const double* uy,
                     std::vector<double>* out, int num_threads, double* stress = nullptr) {
  std::vector<double>& pressure = *out;
  pressure.resize(model.num_blocks);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int b = 0; b < model.num_blocks; ++b) {
    double exx = 0.0, eyy = 0.0;
    for (int i = 0; i < 3; ++i) {
      const int n = 3 * b + i;
      exx += model.grad_x[n] * ux[n];
      eyy += model.grad_y[n] * uy[n];
    }
    const double sxx = model.d11 * exx + model.d12 * eyy, syy = model.d12 * exx + model.d11 * eyy;
    pressure[b] = block_pressure_Pa(sxx, syy, model.plane, model.poisson_ratio);
    if (stress == nullptr) continue;
    double gxy = 0.0;
    for (int i = 0; i < 3; ++i) {
      const int n = 3 * b + i;
      gxy += model.grad_y[n] * ux[n] + model.grad_x[n] * uy[n];
    }
    stress[3 * b] = sxx;
    stress[3 * b + 1] = syy;
    stress[3 * b + 2] = model.d33 * gxy;
  }
}

// Normal and shear stress of the two semi-springs of edge e; returns their pressure.
double edge_stresses(const Model& model, const double* ux, const double* uy,
                     const double* block_pressure, int e, double normal[2], double shear[2]) {
  const double s = model.semi_spring_fraction, r = 1.0 - s;
  const int a = model.edge_block_a[e], b = model.edge_block_b[e];
  const int ja = model.edge_local_a[e], jb = model.edge_local_b[e];
  const int a0 = 3 * a + ja, a1 = 3 * a + (ja + 1) % 3;
  const int b0 = 3 * b + (jb + 1) % 3, b1 = 3 * b + jb;  // coincide with a0, a1
  const double e0x = ux[b0] - ux[a0], e0y = uy[b0] - uy[a0];
  const double e1x = ux[b1] - ux[a1], e1y = uy[b1] - uy[a1];
  const double nx = model.edge_nx[e], ny = model.edge_ny[e];
  const double area = 0.5 * model.thickness_m * model.edge_length[e];
  const double d[2][2] = {{r * e0x + s * e1x, r * e0y + s * e1y},
                          {s * e0x + r * e1x, s * e0y + r * e1y}};
  for (int k = 0; k < 2; ++k) {
    const double dn = d[k][0] * nx + d[k][1] * ny;
    const double dt = -d[k][0] * ny + d[k][1] * nx;
    normal[k] = model.spring_kn[e] * dn / area;
    shear[k] = model.spring_ks[e] * dt / area;
  }
  return 0.5 * (block_pressure[a] + block_pressure[b]);
}

}  // namespace

void spring_stresses(const Model& model, const double* ux, const double* uy, SpringStresses* out,
                     int num_threads) {
  const int ns = model.num_springs();
  out->normal_Pa.resize(ns);
  out->shear_Pa.resize(ns);
  out->pressure_Pa.resize(ns);
  block_pressures(model, ux, uy, &out->block_pressure_Pa, num_threads);
  const double* bp = out->block_pressure_Pa.data();
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int e = 0; e < model.num_edges; ++e) {
    double sn[2], tau[2];
    const double p = edge_stresses(model, ux, uy, bp, e, sn, tau);
    for (int k = 0; k < 2; ++k) {
      out->normal_Pa[2 * e + k] = sn[k];
      out->shear_Pa[2 * e + k] = tau[k];
      out->pressure_Pa[2 * e + k] = p;
    }
  }
}

int FractureState::num_broken() const {
  return static_cast<int>(std::count(intact.begin(), intact.end(), std::uint8_t{0}));
}

namespace {

// Separations (opening along n, slip along t) of semi-spring k of edge e.
void spring_separation(const Model& model, const double* ux, const double* uy, int spring,
                       double* opening, double* slip) {
  const double s = model.semi_spring_fraction, r = 1.0 - s;
  const int e = spring / 2, k = spring % 2;
  const int a = model.edge_block_a[e], b = model.edge_block_b[e];
  const int ja = model.edge_local_a[e], jb = model.edge_local_b[e];
  const int a0 = 3 * a + ja, a1 = 3 * a + (ja + 1) % 3;
  const int b0 = 3 * b + (jb + 1) % 3, b1 = 3 * b + jb;
  const double w0 = k == 0 ? r : s, w1 = 1.0 - w0;
  const double dx = w0 * (ux[b0] - ux[a0]) + w1 * (ux[b1] - ux[a1]);
  const double dy = w0 * (uy[b0] - uy[a0]) + w1 * (uy[b1] - uy[a1]);
  const double nx = model.edge_nx[e], ny = model.edge_ny[e];
  *opening = dx * nx + dy * ny;
  *slip = -dx * ny + dy * nx;
}

// Damage of one mode: the bilinear law with G, or brittle (1 past the onset) without.
double mode_damage(double strength_Pa, double stiffness_Pa_m, const std::optional<double>& g,
                   double max_separation_m) {
  if (!(strength_Pa > 0.0)) return max_separation_m > 0.0 ? 1.0 : 0.0;
  const SofteningLaw law{strength_Pa, stiffness_Pa_m, g.value_or(0.0)};
  if (law.brittle()) return max_separation_m > law.onset_separation_m() ? 1.0 : 0.0;
  return law.damage(max_separation_m);
}

// The separation of the step before: d - dt (relative velocity v_{n-1/2}), or d at rest.
struct Separation {
  double opening_m, slip_m;
};
Separation separation_before(const Model& model, const double* vx, const double* vy, double dt,
                             int sp, double dn, double ds) {
  if (vx == nullptr || vy == nullptr) return {dn, ds};
  double vn, vs;
  spring_separation(model, vx, vy, sp, &vn, &vs);  // linear in its input: the rates
  return {dn - dt * vn, ds - dt * vs};
}

// Advances the damage of a cracked, softening spring; returns the energy released: with d' the
// separation at the step before (kept from the spring's last update, as every softening spring
// is updated every step; at the onset `before`), the trapezoid form
//   (w_old - w_new) (K_n <d'_n>_+ <d_n>_+ + K_s d'_s d_s) / 2,
// the trapezoid work of the spring force over the step less the change of its stored energy,
// which is what the loop's energy account counts (crack_interfaces.h derives it). The one-point
// form (w_old - w_new) K d^2 / 2 over-counted G A by 13.8 % on the strip of
// Softening.CrackAcrossAStrip* at 1 mm, where the stiff springs open by a jump at the onset;
// the trapezoid with d' = d at the onset still by 11.2 %.
double advance_damage(const Model& model, const data::Material& material, const double* ux,
                      const double* uy, int sp, const Separation* before, FractureState* state) {
  const int e = sp / 2;
  const double area = 0.5 * model.thickness_m * model.edge_length[e];
  double dn, ds;
  spring_separation(model, ux, uy, sp, &dn, &ds);
  const double dn_last = before != nullptr ? before->opening_m : state->last_opening_m[sp];
  const double ds_last = before != nullptr ? before->slip_m : state->last_slip_m[sp];
  state->last_opening_m[sp] = dn;
  state->last_slip_m[sp] = ds;
  state->max_opening_m[sp] = std::max(state->max_opening_m[sp], dn);
  state->max_slip_m[sp] = std::max(state->max_slip_m[sp], std::abs(ds));
  const double d1 = mode_damage(material.tensile_strength_Pa, model.spring_kn[e] / area,
                                material.fracture_energy_I_J_m2, state->max_opening_m[sp]);
  const double d2 = mode_damage(state->onset_shear_strength_Pa[sp], model.spring_ks[e] / area,
                                material.fracture_energy_II_J_m2, state->max_slip_m[sp]);
  const double w_old = state->weight[sp];
  const double w_new = std::min(w_old, 1.0 - std::max(d1, d2));
  if (!(w_new < w_old)) return 0.0;
  state->weight[sp] = static_cast<float>(w_new);
  // In compression the normal part goes to the contact pair.
  return (w_old - w_new) * 0.5 *
         (model.spring_kn[e] * std::max(dn_last, 0.0) * std::max(dn, 0.0) +
          model.spring_ks[e] * ds_last * ds);
}

}  // namespace

int update_fracture(const Model& model, const data::Material& material, double time_s,
                    const double* ux, const double* uy, const double* vx, const double* vy,
                    double dt, FractureState* state, SpringStresses* scratch,
                    std::vector<CrackEvent>* events, int num_threads,
                    data::BreakingTraction traction) {
  const bool softens =
      material.fracture_energy_I_J_m2.has_value() || material.fracture_energy_II_J_m2.has_value();
  // Damage of springs already softening (before new ones join the list).
  if (!state->softening.empty()) {
    std::size_t keep = 0;
    for (const int sp : state->softening) {
      state->dissipated_J += advance_damage(model, material, ux, uy, sp, nullptr, state);
      if (state->weight[sp] > 0.0f) {
        state->softening[keep++] = sp;
      } else {
        state->open_time_s[sp] = time_s;
      }
    }
    state->softening.resize(keep);
  }
  const bool from_blocks = traction == data::BreakingTraction::block_stress;
  if (from_blocks) scratch->block_stress_Pa.resize(3 * static_cast<std::size_t>(model.num_blocks));
  block_pressures(model, ux, uy, &scratch->block_pressure_Pa, num_threads,
                  from_blocks ? scratch->block_stress_Pa.data() : nullptr);
  const double* bp = scratch->block_pressure_Pa.data();
  const double* bs = scratch->block_stress_Pa.data();
  // The tractions the check compares with the strengths, per semi-spring; returns P (Eq. 6).
  auto tractions = [&](int e, double sn[2], double tau[2]) {
    if (!from_blocks) return edge_stresses(model, ux, uy, bp, e, sn, tau);
    const detail::EdgeTraction t = detail::edge_traction(model, bs, e);
    sn[0] = sn[1] = t.normal_Pa;
    tau[0] = tau[1] = t.shear_Pa;
    return t.pressure_Pa;
  };
  const std::uint8_t* intact = state->intact.data();
  const int ns = model.num_springs();
  std::vector<FractureMode>& modes = scratch->mode;
  modes.resize(ns);
  int failing = 0;
#pragma omp parallel for num_threads(num_threads) schedule(static) reduction(+ : failing)
  for (int e = 0; e < model.num_edges; ++e) {
    modes[2 * e] = modes[2 * e + 1] = FractureMode::none;
    if (!intact[2 * e] && !intact[2 * e + 1]) continue;
    double sn[2], tau[2];
    const double p = tractions(e, sn, tau);
    for (int k = 0; k < 2; ++k) {
      if (!intact[2 * e + k]) continue;
      modes[2 * e + k] = breaking_mode(material, sn[k], tau[k], p);
      failing += modes[2 * e + k] != FractureMode::none ? 1 : 0;
    }
  }
  if (failing == 0) return 0;
  int broken = 0;
  for (int sp = 0; sp < ns; ++sp) {
    const FractureMode mode = modes[sp];
    if (mode == FractureMode::none) continue;
    double sn2[2], tau2[2];
    const double p = tractions(sp / 2, sn2, tau2);
    const double sn = sn2[sp % 2], tau = tau2[sp % 2];
    const int e = sp / 2;
    const double area = 0.5 * model.thickness_m * model.edge_length[e];
    CrackEvent ev;
    ev.spring = sp;
    ev.time_s = time_s;
    spring_position(model, sp, &ev.x_m, &ev.y_m);
    ev.mode = mode;
    ev.normal_stress_Pa = sn;
    ev.shear_stress_Pa = tau;
    ev.pressure_Pa = p;
    state->intact[sp] = 0;
    state->mode[sp] = mode;
    if (softens) {
      state->onset_shear_strength_Pa[sp] = spring_shear_strength_Pa(material, p);
      double dn, ds;
      spring_separation(model, ux, uy, sp, &dn, &ds);
      const Separation before = separation_before(model, vx, vy, dt, sp, dn, ds);
      ev.energy_J = advance_damage(model, material, ux, uy, sp, &before, state);
      if (state->weight[sp] > 0.0f) {
        state->softening.push_back(sp);
      } else {
        state->open_time_s[sp] = time_s;
      }
    } else {
      // What the spring held: F^2 / (2 K) per component of its own force F = sigma A (with
      // block_stress not the traction compared).
      double fn = sn, fs = tau;
      if (from_blocks) {
        double own_n[2], own_s[2];
        edge_stresses(model, ux, uy, bp, e, own_n, own_s);
        fn = own_n[sp % 2];
        fs = own_s[sp % 2];
      }
      ev.energy_J = 0.5 * (fn * area) * (fn * area) / model.spring_kn[e] +
                    0.5 * (fs * area) * (fs * area) / model.spring_ks[e];
      state->weight[sp] = 0.0f;
      state->open_time_s[sp] = time_s;
    }
    state->dissipated_J += ev.energy_J;
    events->push_back(ev);
    ++broken;
  }
  return broken;
}

}  // namespace kolsky::solver
