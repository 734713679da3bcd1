#include "cohesive.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace kolsky::solver::detail {

CohesiveSprings::CohesiveSprings(const Model& model, const data::Material& material,
                                 double stiffness_scale)
    : model_(model),
      material_(material),
      scale_(stiffness_scale),
      softens_(material.fracture_energy_I_J_m2.has_value() ||
               material.fracture_energy_II_J_m2.has_value()) {}

SofteningLaw CohesiveSprings::law(int spring, FractureMode mode, double shear_strength_Pa) const {
  const int e = spring / 2;
  const double area = 0.5 * model_.thickness_m * model_.edge_length[e];
  if (mode == FractureMode::tension) {
    return {material_.tensile_strength_Pa, scale_ * model_.spring_kn[e] / area,
            material_.fracture_energy_I_J_m2.value_or(0.0)};
  }
  return {shear_strength_Pa, scale_ * model_.spring_ks[e] / area,
          material_.fracture_energy_II_J_m2.value_or(0.0)};
}

CohesiveSprings::ModeLaw CohesiveSprings::mode_law(const SofteningLaw& law, bool has_energy) const {
  ModeLaw m;
  m.strength_Pa = law.strength_Pa;
  m.stiffness_Pa_m = law.stiffness_Pa_m;
  if (!(law.strength_Pa > 0.0)) {
    m.kind = ModeLaw::no_strength;
    return m;
  }
  m.onset_m = law.onset_separation_m();
  m.full_m = law.full_separation_m();
  m.kind = !has_energy || law.brittle() ? ModeLaw::brittle : ModeLaw::softening;
  return m;
}

// The damage of SofteningLaw::damage() (fracture.cc), or brittle: any separation past the onset
// (or, without strength, any positive one) breaks the mode at once.
double CohesiveSprings::ModeLaw::damage(double max_separation_m) const {
  switch (kind) {
    case no_strength:
      return max_separation_m > 0.0 ? 1.0 : 0.0;
    case brittle:
      return max_separation_m > onset_m ? 1.0 : 0.0;
    case softening:
      break;
  }
  if (max_separation_m <= onset_m) return 0.0;
  if (max_separation_m >= full_m) return 1.0;
  const double traction = strength_Pa * (full_m - max_separation_m) / (full_m - onset_m);
  return 1.0 - traction / (stiffness_Pa_m * max_separation_m);
}

void CohesiveSprings::start(const CrackEvent& onset, FractureState* state) {
  const int sp = onset.spring;
  const double tau_s = spring_shear_strength_Pa(material_, onset.pressure_Pa);
  state->onset_shear_strength_Pa[sp] = tau_s;
  const bool tension = onset.mode == FractureMode::tension;
  const bool has_energy = tension ? material_.fracture_energy_I_J_m2.has_value()
                                  : material_.fracture_energy_II_J_m2.has_value();
  const SofteningLaw onset_law = law(sp, onset.mode, tau_s);
  if (!softens_ || !has_energy || !(onset_law.strength_Pa > 0.0) || onset_law.brittle()) {
    state->weight[sp] = 0.0f;  // brittle: the copies are free at once
    return;
  }
  state->weight[sp] = 1.0f;
  state->softening.push_back(sp);
  const Separation geometry = separation(sp, nullptr, nullptr);
  const int e = sp / 2;
  Spring c;
  c.spring = sp;
  c.a0 = geometry.a0;
  c.a1 = geometry.a1;
  c.b0 = geometry.b0;
  c.b1 = geometry.b1;
  c.w0 = geometry.w0;
  c.nx = geometry.nx;
  c.ny = geometry.ny;
  c.kn = scale_ * model_.spring_kn[e];
  c.ks = scale_ * model_.spring_ks[e];
  SpringLaws laws;
  laws.opening =
      mode_law(law(sp, FractureMode::tension, 0.0), material_.fracture_energy_I_J_m2.has_value());
  laws.slip =
      mode_law(law(sp, FractureMode::shear, tau_s), material_.fracture_energy_II_J_m2.has_value());
  c.last_opening_m = c.last_slip_m = 0.0;  // the copies coincide at the split
  c.max_opening_m = state->max_opening_m[sp];
  c.max_slip_m = state->max_slip_m[sp];
  c.weight = 1.0f;
  springs_.push_back(c);
  laws_.push_back(laws);
}

CohesiveSprings::Separation CohesiveSprings::separation(int spring, const double* ux,
                                                        const double* uy) const {
  const Model& m = model_;
  const int e = spring / 2, k = spring % 2;
  const int a = m.edge_block_a[e], b = m.edge_block_b[e];
  const int ja = m.edge_local_a[e], jb = m.edge_local_b[e];
  Separation s;
  s.a0 = 3 * a + ja;
  s.a1 = 3 * a + (ja + 1) % 3;
  s.b0 = 3 * b + (jb + 1) % 3;  // coincides with a0
  s.b1 = 3 * b + jb;            // coincides with a1
  const double f = m.semi_spring_fraction;
  s.w0 = k == 0 ? 1.0 - f : f;
  s.w1 = 1.0 - s.w0;
  s.nx = m.edge_nx[e];
  s.ny = m.edge_ny[e];
  s.opening_m = s.slip_m = 0.0;
  if (ux == nullptr) return s;  // geometry only
  const double dx = s.w0 * (ux[s.b0] - ux[s.a0]) + s.w1 * (ux[s.b1] - ux[s.a1]);
  const double dy = s.w0 * (uy[s.b0] - uy[s.a0]) + s.w1 * (uy[s.b1] - uy[s.a1]);
  s.opening_m = dx * s.nx + dy * s.ny;
  s.slip_m = -dx * s.ny + dy * s.nx;
  return s;
}

void CohesiveSprings::add_forces(const double* ux, const double* uy, FractureState* state,
                                 double* fx, double* fy, int num_threads) {
  const int count = static_cast<int>(springs_.size());
  Spring* __restrict list = springs_.data();
  SpringLaws* __restrict laws = laws_.data();
  float* __restrict weight = state->weight.data();
  double* __restrict max_opening = state->max_opening_m.data();
  double* __restrict max_slip = state->max_slip_m.data();
  // 1. Per spring (independent): separation, damage, dissipation and force at the new weight.
#pragma omp parallel for num_threads(num_threads) schedule(static) if (count > 2048)
  for (int q = 0; q < count; ++q) {
    Spring& c = list[q];
    const int sp = c.spring;
    const double w0 = c.w0, w1 = 1.0 - w0;
    const double dx = w0 * (ux[c.b0] - ux[c.a0]) + w1 * (ux[c.b1] - ux[c.a1]);
    const double dy = w0 * (uy[c.b0] - uy[c.a0]) + w1 * (uy[c.b1] - uy[c.a1]);
    const double opening = dx * c.nx + dy * c.ny;
    const double slip = -dx * c.ny + dy * c.nx;
    const double open_max = std::max(c.max_opening_m, opening);
    const double slip_max = std::max(c.max_slip_m, std::abs(slip));
    const float w_old = c.weight;
    assert(w_old == weight[sp]);  // only this object changes a softening spring's weight
    float w_new = w_old;
    c.dissipated_J = 0.0;
    // Damage depends only on the largest separations: unchanged when neither grew.
    if (open_max > c.max_opening_m || slip_max > c.max_slip_m) {
      c.max_opening_m = max_opening[sp] = open_max;
      c.max_slip_m = max_slip[sp] = slip_max;
      const double d1 = laws[q].opening.damage(open_max);
      const double d2 = laws[q].slip.damage(slip_max);
      // Rounded to the stored float first, so that the dissipation matches the weight kept.
      w_new = std::min(w_old, static_cast<float>(1.0 - std::max(d1, d2)));
    }
    if (w_new < w_old) {
      // Trapezoid work over the step less the stored change (cohesive.h); in compression the
      // normal part goes to the contact pair.
      const double open = std::max(opening, 0.0);
      const double open_last = std::max(c.last_opening_m, 0.0);
      c.dissipated_J = (static_cast<double>(w_old) - static_cast<double>(w_new)) * 0.5 *
                       (c.kn * open_last * open + c.ks * c.last_slip_m * slip);
      weight[sp] = w_new;
    }
    c.last_opening_m = opening;
    c.last_slip_m = slip;
    c.weight = w_new;
    // The weight the contact pair sees (float) is the one the spring uses: together they keep
    // k_c A in compression. Force on b's point, -w (k_n delta_n n + k_s delta_s t),
    // t = (-n_y, n_x); a gets the opposite.
    const double w = w_new;
    const double fn = -w * c.kn * opening, ft = -w * c.ks * slip;
    c.fx = fn * c.nx - ft * c.ny;
    c.fy = fn * c.ny + ft * c.nx;
  }
  // 2. Gather in the list's order (serial, fixed): dissipation, forces, and the list kept.
  int keep = 0;
  int* __restrict ids = state->softening.data();
  for (int q = 0; q < count; ++q) {
    const Spring& c = list[q];
    state->dissipated_J += c.dissipated_J;
    if (!(c.weight > 0.0f)) continue;  // fully open: leaves the list
    const double w0 = c.w0, w1 = 1.0 - w0;
    fx[c.b0] += w0 * c.fx;
    fy[c.b0] += w0 * c.fy;
    fx[c.b1] += w1 * c.fx;
    fy[c.b1] += w1 * c.fy;
    fx[c.a0] -= w0 * c.fx;
    fy[c.a0] -= w0 * c.fy;
    fx[c.a1] -= w1 * c.fx;
    fy[c.a1] -= w1 * c.fy;
    if (keep != q) {
      list[keep] = c;
      laws[keep] = laws[q];
    }
    ids[keep] = c.spring;
    ++keep;
  }
  springs_.resize(keep);
  laws_.resize(keep);
  state->softening.resize(keep);
}

double CohesiveSprings::stored_J(const double* ux, const double* uy,
                                 const FractureState& state) const {
  double sum = 0.0;
  for (const int sp : state.softening) {
    const int e = sp / 2;
    const Separation s = separation(sp, ux, uy);
    sum += static_cast<double>(state.weight[sp]) * 0.5 * scale_ *
           (model_.spring_kn[e] * s.opening_m * s.opening_m +
            model_.spring_ks[e] * s.slip_m * s.slip_m);
  }
  return sum;
}

}  // namespace kolsky::solver::detail
