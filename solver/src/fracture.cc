#include "kolsky/solver/fracture.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "breaking.h"
#include "cst.h"
#include "damage_law.h"
#include "edge_copies.h"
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
  return detail::bilinear_damage(strength_Pa, stiffness_Pa_m, onset_separation_m(),
                                 full_separation_m(), max_separation_m);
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
  const detail::EdgeCopies c = detail::edge_copies(model, spring / 2);
  const double w0 = detail::point_w0(model, spring % 2), w1 = 1.0 - w0;
  *x_m = w0 * model.x0[c.a0] + w1 * model.x0[c.a1];
  *y_m = w0 * model.y0[c.a0] + w1 * model.y0[c.a1];
}

namespace {

// Pressure (Eq. 6) of every block; with `stress`, also its CST stresses (xx, yy, xy at 3 b).
void block_pressures(const Model& model, const double* ux, const double* uy,
                     std::vector<double>* out, int num_threads, double* stress = nullptr) {
  std::vector<double>& pressure = *out;
  pressure.resize(model.num_blocks);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int b = 0; b < model.num_blocks; ++b) {
    const auto [exx, eyy, gxy] = detail::cst_strain(model, ux, uy, b);
    const double sxx = model.d11 * exx + model.d12 * eyy, syy = model.d12 * exx + model.d11 * eyy;
    pressure[b] = block_pressure_Pa(sxx, syy, model.plane, model.poisson_ratio);
    if (stress == nullptr) continue;
    stress[3 * b] = sxx;
    stress[3 * b + 1] = syy;
    stress[3 * b + 2] = model.d33 * gxy;
  }
}

// Normal and shear stress of the two semi-springs of edge e; returns their pressure.
double edge_stresses(const Model& model, const double* ux, const double* uy,
                     const double* block_pressure, int e, double normal[2], double shear[2]) {
  const int a = model.edge_block_a[e], b = model.edge_block_b[e];
  const detail::SemiSpringGaps d = detail::semi_spring_gaps(model, ux, uy, e);
  const double nx = model.edge_nx[e], ny = model.edge_ny[e];
  const double area = 0.5 * model.thickness_m * model.edge_length[e];
  for (int k = 0; k < 2; ++k) {
    const double dn = d.x[k] * nx + d.y[k] * ny;
    const double dt = -d.x[k] * ny + d.y[k] * nx;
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

CrackEvent detail::crack_onset(const Model& model, int spring, double time_s, FractureMode mode,
                               double normal_stress_Pa, double shear_stress_Pa, double pressure_Pa,
                               FractureState* state) {
  assert(mode != FractureMode::none);
  assert(state->intact[spring]);  // cracks never heal, and crack once
  CrackEvent ev;
  ev.spring = spring;
  ev.time_s = time_s;
  spring_position(model, spring, &ev.x_m, &ev.y_m);
  ev.mode = mode;
  ev.normal_stress_Pa = normal_stress_Pa;
  ev.shear_stress_Pa = shear_stress_Pa;
  ev.pressure_Pa = pressure_Pa;
  state->intact[spring] = 0;
  state->mode[spring] = mode;
  return ev;
}

int FractureState::num_broken() const {
  return static_cast<int>(std::count(intact.begin(), intact.end(), std::uint8_t{0}));
}

namespace {

// Separations (opening along n, slip along t) of semi-spring k of edge e.
void spring_separation(const Model& model, const double* ux, const double* uy, int spring,
                       double* opening, double* slip) {
  const int e = spring / 2;
  const detail::EdgeCopies c = detail::edge_copies(model, e);
  // w1 = 1 - w0 (not the other semi-spring's w0: the same bits as before the helper).
  const double w0 = detail::point_w0(model, spring % 2), w1 = 1.0 - w0;
  const double dx = w0 * (ux[c.b0] - ux[c.a0]) + w1 * (ux[c.b1] - ux[c.a1]);
  const double dy = w0 * (uy[c.b0] - uy[c.a0]) + w1 * (uy[c.b1] - uy[c.a1]);
  const double nx = model.edge_nx[e], ny = model.edge_ny[e];
  *opening = dx * nx + dy * ny;
  *slip = -dx * ny + dy * nx;
}

// Damage of one mode: the bilinear law with G, or brittle (1 past the onset) without.
double mode_damage(double strength_Pa, double stiffness_Pa_m, const std::optional<double>& g,
                   double max_separation_m) {
  return detail::ModeLaw::of({strength_Pa, stiffness_Pa_m, g.value_or(0.0)}, g.has_value())
      .damage(max_separation_m);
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
    CrackEvent ev = detail::crack_onset(model, sp, time_s, mode, sn, tau, p, state);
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
