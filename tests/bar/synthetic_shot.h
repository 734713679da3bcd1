#pragma once
// Synthetic SHPB shots from one-dimensional theory, generated independently of the analysis:
// the bars' face relations of bar_coupling.h drive either a quasi-static specimen (uniform
// stress, any law sigma(eps)) or a mass-spring chain (inertia, for unbalanced shots). The gauge
// records then come from bar::gauge_signals. All values compression positive unless stated.
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "kolsky/bar/bar_coupling.h"
#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/data/bars.h"

namespace kolsky::bar::testing {

inline constexpr double kPi = 3.14159265358979323846;

inline data::BarSetup steel_bars(double gauge_incident_m = 0.6, double gauge_transmitted_m = 0.4) {
  data::Bar b;
  b.material = "steel";
  b.length_m = 2.0;
  b.diameter_m = 0.020;
  b.youngs_modulus_Pa = 200e9;
  b.poisson_ratio = 0.29;
  b.density_kg_m3 = 7850.0;
  data::BarSetup s;
  s.incident = b;
  s.transmitted = b;
  s.incident.gauge_distance_m = gauge_incident_m;
  s.transmitted.gauge_distance_m = gauge_transmitted_m;
  return s;
}

// Smooth trapezoid: half-cosine rise over rise_s, plateau, half-cosine fall; zero for t < 0.
inline double trapezoid(double t, double amplitude, double rise_s, double plateau_s) {
  if (t <= 0.0) return 0.0;
  if (t < rise_s) return amplitude * 0.5 * (1.0 - std::cos(kPi * t / rise_s));
  if (t < rise_s + plateau_s) return amplitude;
  const double u = t - rise_s - plateau_s;
  if (u < rise_s) return amplitude * 0.5 * (1.0 + std::cos(kPi * u / rise_s));
  return 0.0;
}

struct Truth {
  double start_s = 0.0, dt_s = 0.0;
  std::vector<double> strain, strain_rate, stress, force_front, force_back;
  double at(const std::vector<double>& v, double t) const {
    const double s = (t - start_s) / dt_s;
    if (s <= 0.0) return v.front();
    if (s >= static_cast<double>(v.size() - 1)) return v.back();
    const auto k = static_cast<std::size_t>(s);
    const double w = s - static_cast<double>(k);
    return (1.0 - w) * v[k] + w * v[k + 1];
  }
};

struct Shot {
  FaceWaves waves;
  Truth truth;
};

// Quasi-static specimen (stress uniform, force F = A_s sigma(eps)) between the bars:
// d eps / dt = (v1 - v2) / L_s with v1, v2 from bar_coupling.h; RK4 on a fine step.
inline Shot quasi_static_shot(const data::BarSetup& bars, const SpecimenSection& spec,
                              const std::function<double(double)>& law,
                              const std::function<double(double)>& incident, double end_s,
                              double dt_s) {
  Shot shot;
  shot.waves.start_s = 0.0;
  shot.waves.dt_s = dt_s;
  shot.truth.start_s = 0.0;
  shot.truth.dt_s = dt_s;
  auto rate = [&](double t, double eps) {
    const double f = spec.cross_section_m2 * law(eps);
    return (incident_face_velocity_m_s(bars.incident, incident(t), f) -
            transmitted_face_velocity_m_s(bars.transmitted, f)) /
           spec.length_m;
  };
  double eps = 0.0;
  const auto steps = static_cast<std::size_t>(end_s / dt_s);
  for (std::size_t k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt_s;
    const double f = spec.cross_section_m2 * law(eps);
    shot.waves.incident.push_back(incident(t));
    shot.waves.reflected.push_back(reflected_strain(bars.incident, incident(t), f));
    shot.waves.transmitted.push_back(transmitted_strain(bars.transmitted, f));
    shot.truth.strain.push_back(eps);
    shot.truth.strain_rate.push_back(rate(t, eps));
    shot.truth.stress.push_back(law(eps));
    shot.truth.force_front.push_back(f);
    shot.truth.force_back.push_back(f);
    const double k1 = rate(t, eps), k2 = rate(t + 0.5 * dt_s, eps + 0.5 * dt_s * k1);
    const double k3 = rate(t + 0.5 * dt_s, eps + 0.5 * dt_s * k2);
    const double k4 = rate(t + dt_s, eps + dt_s * k3);
    eps += dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return shot;
}

// Linear elastic specimen as a chain of `elements` springs with lumped masses, coupled to the
// bars by the impedance relations: F1 = E A (2 eps_i - v0 / C), F2 = E A v_N / C.
// Symplectic Euler; the truth holds the face forces, the mean strain and strain rate.
inline Shot chain_shot(const data::BarSetup& bars, const SpecimenSection& spec, double modulus_Pa,
                       double density_kg_m3, int elements,
                       const std::function<double(double)>& incident, double end_s, double dt_s) {
  Shot shot;
  shot.waves.start_s = 0.0;
  shot.waves.dt_s = dt_s;
  shot.truth.start_s = 0.0;
  shot.truth.dt_s = dt_s;
  const auto ne = static_cast<std::size_t>(elements);
  const double k = modulus_Pa * spec.cross_section_m2 * elements / spec.length_m;
  const double mass = density_kg_m3 * spec.cross_section_m2 * spec.length_m / elements;
  std::vector<double> u(ne + 1, 0.0), v(ne + 1, 0.0), mnode(ne + 1, mass);
  mnode.front() = mnode.back() = 0.5 * mass;
  const double ea_i = bars.incident.youngs_modulus_Pa * bars.incident.area_m2();
  const double ea_t = bars.transmitted.youngs_modulus_Pa * bars.transmitted.area_m2();
  const double c_i = bars.incident.wave_speed_m_s(), c_t = bars.transmitted.wave_speed_m_s();
  const auto steps = static_cast<std::size_t>(end_s / dt_s);
  std::vector<double> force(ne + 1);
  for (std::size_t s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) * dt_s;
    const double ei = incident(t);
    const double f1 = ea_i * (2.0 * ei - v.front() / c_i);
    const double f2 = ea_t * v.back() / c_t;
    shot.waves.incident.push_back(ei);
    shot.waves.reflected.push_back(reflected_strain(bars.incident, ei, f1));
    shot.waves.transmitted.push_back(transmitted_strain(bars.transmitted, f2));
    shot.truth.force_front.push_back(f1);
    shot.truth.force_back.push_back(f2);
    shot.truth.strain.push_back((u.front() - u.back()) / spec.length_m);
    shot.truth.strain_rate.push_back((v.front() - v.back()) / spec.length_m);
    shot.truth.stress.push_back(0.5 * (f1 + f2) / spec.cross_section_m2);
    // Forces on nodes (+x); spring j between nodes j, j+1 carries compression k (u_j - u_j+1).
    // The bars' impedance terms (-Z v) are integrated implicitly: the end masses are small.
    std::fill(force.begin(), force.end(), 0.0);
    force.front() += 2.0 * ea_i * ei;
    for (std::size_t j = 0; j < ne; ++j) {
      const double sj = k * (u[j] - u[j + 1]);
      force[j] -= sj;
      force[j + 1] += sj;
    }
    const double z_i = ea_i / c_i, z_t = ea_t / c_t;
    for (std::size_t j = 0; j <= ne; ++j) {
      double damping = 0.0;
      if (j == 0) damping += z_i;
      if (j == ne) damping += z_t;
      v[j] = (v[j] + dt_s * force[j] / mnode[j]) / (1.0 + dt_s * damping / mnode[j]);
      u[j] += dt_s * v[j];
    }
  }
  return shot;
}

// Gauge records of a shot in the gauge sense (tension positive, the sign a strain gauge reads)
// with baseline offsets and Gaussian noise of `noise` standard deviation.
inline GaugeStrains record(const data::BarSetup& bars, const Shot& shot, double start_s,
                           double end_s, double dt_s, double offset_i, double offset_t,
                           double noise, unsigned seed) {
  std::vector<double> times;
  const auto count = static_cast<std::size_t>((end_s - start_s) / dt_s) + 1;
  for (std::size_t k = 0; k < count; ++k) times.push_back(start_s + static_cast<double>(k) * dt_s);
  const GaugeSignals g = gauge_signals(bars, shot.waves, times);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  GaugeStrains out;
  out.start_s = start_s;
  out.dt_s = dt_s;
  for (std::size_t k = 0; k < times.size(); ++k) {
    out.incident.push_back(-g.incident_gauge[k] + offset_i + (noise > 0 ? gauss(rng) : 0.0));
    out.transmitted.push_back(-g.transmitted_gauge[k] + offset_t + (noise > 0 ? gauss(rng) : 0.0));
  }
  return out;
}

}  // namespace kolsky::bar::testing
