#include "cohesive.h"

#include <algorithm>
#include <cmath>

namespace kolsky::solver::detail {

CohesiveSprings::CohesiveSprings(const Model& model, const data::Material& material,
                                 double stiffness_scale)
    : model_(model),
      material_(material),
      scale_(stiffness_scale),
      softens_(material.fracture_energy_I_J_m2.has_value() ||
               material.fracture_energy_II_J_m2.has_value()),
      last_opening_m_(model.num_springs(), 0.0),
      last_slip_m_(model.num_springs(), 0.0) {}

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
  last_opening_m_[sp] = last_slip_m_[sp] = 0.0;  // the copies coincide at the split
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
  const double dx = s.w0 * (ux[s.b0] - ux[s.a0]) + s.w1 * (ux[s.b1] - ux[s.a1]);
  const double dy = s.w0 * (uy[s.b0] - uy[s.a0]) + s.w1 * (uy[s.b1] - uy[s.a1]);
  s.nx = m.edge_nx[e];
  s.ny = m.edge_ny[e];
  s.opening_m = dx * s.nx + dy * s.ny;
  s.slip_m = -dx * s.ny + dy * s.nx;
  return s;
}

double CohesiveSprings::mode_damage(const SofteningLaw& law, bool has_energy,
                                    double max_separation_m) const {
  if (!(law.strength_Pa > 0.0)) return max_separation_m > 0.0 ? 1.0 : 0.0;
  if (!has_energy || law.brittle()) {
    return max_separation_m > law.onset_separation_m() ? 1.0 : 0.0;
  }
  return law.damage(max_separation_m);
}

void CohesiveSprings::add_forces(const double* ux, const double* uy, FractureState* state,
                                 double* fx, double* fy) {
  const bool g1 = material_.fracture_energy_I_J_m2.has_value();
  const bool g2 = material_.fracture_energy_II_J_m2.has_value();
  std::size_t keep = 0;
  for (const int sp : state->softening) {
    const int e = sp / 2;
    const Separation s = separation(sp, ux, uy);
    const double open_max = std::max(state->max_opening_m[sp], s.opening_m);
    const double slip_max = std::max(state->max_slip_m[sp], std::abs(s.slip_m));
    const float w_old = state->weight[sp];
    float w_new = w_old;
    // Damage depends only on the largest separations: unchanged when neither grew.
    if (open_max > state->max_opening_m[sp] || slip_max > state->max_slip_m[sp]) {
      state->max_opening_m[sp] = open_max;
      state->max_slip_m[sp] = slip_max;
      const double d1 = mode_damage(law(sp, FractureMode::tension, 0.0), g1, open_max);
      const double d2 = mode_damage(
          law(sp, FractureMode::shear, state->onset_shear_strength_Pa[sp]), g2, slip_max);
      // Rounded to the stored float first, so that the dissipation matches the weight kept.
      w_new = std::min(w_old, static_cast<float>(1.0 - std::max(d1, d2)));
    }
    const double kn = scale_ * model_.spring_kn[e], ks = scale_ * model_.spring_ks[e];
    if (w_new < w_old) {
      // Trapezoid work over the step less the stored change (cohesive.h); in compression the
      // normal part goes to the contact pair.
      const double open = std::max(s.opening_m, 0.0);
      const double open_last = std::max(last_opening_m_[sp], 0.0);
      state->dissipated_J += (static_cast<double>(w_old) - static_cast<double>(w_new)) * 0.5 *
                             (kn * open_last * open + ks * last_slip_m_[sp] * s.slip_m);
      state->weight[sp] = w_new;
    }
    last_opening_m_[sp] = s.opening_m;
    last_slip_m_[sp] = s.slip_m;
    // The weight the contact pair sees (float) is the one the spring uses: together they keep
    // k_c A in compression.
    const double w = state->weight[sp];
    if (!(w > 0.0)) continue;  // fully open: leaves the list
    state->softening[keep++] = sp;
    // Force on b's point, -w (k_n delta_n n + k_s delta_s t), t = (-n_y, n_x); a gets the opposite.
    const double fn = -w * kn * s.opening_m, ft = -w * ks * s.slip_m;
    const double Fx = fn * s.nx - ft * s.ny, Fy = fn * s.ny + ft * s.nx;
    fx[s.b0] += s.w0 * Fx;
    fy[s.b0] += s.w0 * Fy;
    fx[s.b1] += s.w1 * Fx;
    fy[s.b1] += s.w1 * Fy;
    fx[s.a0] -= s.w0 * Fx;
    fy[s.a0] -= s.w0 * Fy;
    fx[s.a1] -= s.w1 * Fx;
    fy[s.a1] -= s.w1 * Fy;
  }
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
