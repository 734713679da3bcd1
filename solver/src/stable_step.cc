// Stable step of central differences: dt < 2 / omega_max (undamped); with C = alpha M the
// bound becomes (2 / omega)(sqrt(1 + xi^2) - xi), xi = alpha / (2 omega).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "interface_model.h"
#include "kernel.h"
#include "kolsky/solver/simulate.h"
#include "shared_nodes.h"

namespace kolsky::solver {
namespace {

double damped_limit(double omega, double alpha) {
  const double xi = alpha / (2.0 * omega);
  return 2.0 / omega * (std::sqrt(1.0 + xi * xi) - xi);
}

// y = M^-1/2 (K + K_contact) M^-1/2 x on the stacked (x, y) components.
void apply_operator(const Model& model, const std::vector<double>& inv_sqrt_m, const double* x,
                    double* y, std::vector<double>& ux, std::vector<double>& uy,
                    std::vector<double>& fx, std::vector<double>& fy, bool contacts,
                    int num_threads) {
  const int nn = model.num_nodes();
  for (int n = 0; n < nn; ++n) {
    ux[n] = x[n] * inv_sqrt_m[n];
    uy[n] = x[nn + n] * inv_sqrt_m[n];
  }
  internal_forces(model, nullptr, ux.data(), uy.data(), fx.data(), fy.data(), num_threads);
  if (contacts) {
    for (std::size_t c = 0; c < model.incident_contact_nodes.size(); ++c) {
      const int i = model.incident_contact_nodes[c];
      fx[i] -= model.incident_contact_k[c] * ux[i];
    }
    for (std::size_t c = 0; c < model.transmitted_contact_nodes.size(); ++c) {
      const int i = model.transmitted_contact_nodes[c];
      fx[i] -= model.transmitted_contact_k[c] * ux[i];
    }
  }
  for (int n = 0; n < nn; ++n) {
    y[n] = -fx[n] * inv_sqrt_m[n];
    y[nn + n] = -fy[n] * inv_sqrt_m[n];
  }
}

double gershgorin_omega2(const Model& m, bool contacts) {
  const int nn = m.num_nodes();
  std::vector<double> rx(nn, 0.0), ry(nn, 0.0);
  for (int b = 0; b < m.num_blocks; ++b) {
    // K_e = V B^T D B with B rows (b_i, 0), (0, c_i), (c_i, b_i) per node i.
    const double* gx = &m.grad_x[3 * b];
    const double* gy = &m.grad_y[3 * b];
    const double v = m.volume[b];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const double kxx = v * (m.d11 * gx[i] * gx[j] + m.d33 * gy[i] * gy[j]);
        const double kxy = v * (m.d12 * gx[i] * gy[j] + m.d33 * gy[i] * gx[j]);
        const double kyx = v * (m.d12 * gy[i] * gx[j] + m.d33 * gx[i] * gy[j]);
        const double kyy = v * (m.d11 * gy[i] * gy[j] + m.d33 * gx[i] * gx[j]);
        rx[3 * b + i] += std::abs(kxx) + std::abs(kxy);
        ry[3 * b + i] += std::abs(kyx) + std::abs(kyy);
      }
    }
    // Each semi-spring row of a node with weight w couples four nodes with weights summing
    // to 2, so the two springs of an edge add 2 |S| per row to both edge nodes.
    for (int j = 0; j < 3; ++j) {
      const int be = 3 * b + j;
      if (m.neighbour_block[be] < 0) continue;
      const double sx = 2.0 * (std::abs(m.spring_sxx[be]) + std::abs(m.spring_sxy[be]));
      const double sy = 2.0 * (std::abs(m.spring_syy[be]) + std::abs(m.spring_sxy[be]));
      for (const int n : {3 * b + j, 3 * b + (j + 1) % 3}) {
        rx[n] += sx;
        ry[n] += sy;
      }
    }
  }
  for (std::size_t c = 0; contacts && c < m.incident_contact_nodes.size(); ++c) {
    rx[m.incident_contact_nodes[c]] += m.incident_contact_k[c];
  }
  for (std::size_t c = 0; contacts && c < m.transmitted_contact_nodes.size(); ++c) {
    rx[m.transmitted_contact_nodes[c]] += m.transmitted_contact_k[c];
  }
  double w2 = 0.0;
  for (int n = 0; n < nn; ++n) w2 = std::max(w2, std::max(rx[n], ry[n]) / m.node_mass[n / 3]);
  return w2;
}

// Largest eigenvalue of the symmetric operator `apply` (y = A x) of dimension dim by Lanczos
// iterations: deterministic start vector, stopped when the top Ritz value changes by < 1e-9
// between checks (every 10 iterations), at most 400 iterations.
template <typename Apply>
double lanczos_largest(int dim, const Apply& apply, int* iterations) {
  std::vector<double> q(dim), q_prev(dim, 0.0), w(dim);
  // Deterministic start vector with components in every mode.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  double norm = 0.0;
  for (int i = 0; i < dim; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    q[i] = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
    norm += q[i] * q[i];
  }
  norm = std::sqrt(norm);
  for (double& v : q) v /= norm;

  const int max_iterations = std::min(400, dim);
  std::vector<double> alpha, beta;
  double lambda = 0.0, beta_prev = 0.0;
  for (int it = 0; it < max_iterations; ++it) {
    apply(q.data(), w.data());
    double a = 0.0;
    for (int i = 0; i < dim; ++i) a += w[i] * q[i];
    double bnorm = 0.0;
    for (int i = 0; i < dim; ++i) {
      w[i] -= a * q[i] + beta_prev * q_prev[i];
      bnorm += w[i] * w[i];
    }
    bnorm = std::sqrt(bnorm);
    alpha.push_back(a);
    *iterations = it + 1;
    const bool breakdown = !(bnorm > 1e-12 * std::abs(a));
    if ((it + 1) % 10 == 0 || breakdown || it + 1 == max_iterations) {
      Eigen::VectorXd d = Eigen::Map<Eigen::VectorXd>(alpha.data(), alpha.size());
      Eigen::VectorXd e = Eigen::Map<Eigen::VectorXd>(beta.data(), beta.size());
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver;
      solver.computeFromTridiagonal(d, e, Eigen::EigenvaluesOnly);
      const double next = solver.eigenvalues().maxCoeff();
      const bool converged = std::abs(next - lambda) <= 1e-9 * std::abs(next);
      lambda = next;
      if (converged || breakdown) break;
    }
    beta.push_back(bnorm);
    for (int i = 0; i < dim; ++i) {
      q_prev[i] = q[i];
      q[i] = w[i] / bnorm;
    }
    beta_prev = bnorm;
  }
  return lambda;
}

}  // namespace

StableStep stable_time_step(const Model& model, double mass_damping_1_s, bool include_contacts,
                            int num_threads) {
  StableStep out;
  const double c_p = std::sqrt(model.p_wave_modulus_Pa / model.density_kg_m3);
  out.block_estimate_s =
      *std::min_element(model.min_altitude.begin(), model.min_altitude.end()) / c_p;
  const double w2_g = gershgorin_omega2(model, include_contacts);
  out.gershgorin_bound_s = damped_limit(std::sqrt(w2_g), mass_damping_1_s);

  const int nn = model.num_nodes();
  std::vector<double> inv_sqrt_m(nn);
  for (int n = 0; n < nn; ++n) inv_sqrt_m[n] = 1.0 / std::sqrt(model.node_mass[n / 3]);
  std::vector<double> ux(nn), uy(nn), fx(nn), fy(nn);
  const double lambda = lanczos_largest(
      2 * nn,
      [&](const double* x, double* y) {
        apply_operator(model, inv_sqrt_m, x, y, ux, uy, fx, fy, include_contacts, num_threads);
      },
      &out.lanczos_iterations);
  // Lanczos approaches omega_max^2 from below; the Gershgorin bound lies above it.
  out.omega_max_rad_s = std::sqrt(std::max(lambda, 0.0));
  out.limit_s = damped_limit(out.omega_max_rad_s, mass_damping_1_s);
  return out;
}

namespace {

// Shared-nodes mode with fracture: once interfaces break, copies move apart, held by broken-pair
// contacts and cohesive springs no stiffer than the contact penalty (k <= P_c / P of a
// semi-spring). The fully split mesh with every semi-spring at that stiffness bounds every crack
// state from above: intact groups are constraints on it (they cannot raise omega_max) and a
// pair's stiffness never exceeds it. Face contacts are not in the bound (docs/solver.md).
double split_mesh_omega2(const Model& model, const SimulationOptions& options, int* iterations) {
  const int nn = model.num_nodes();
  const std::vector<float> weight(
      model.num_springs(),
      static_cast<float>(options.shared_nodes.contact_penalty / model.spring_penalty));
  std::vector<double> inv_sqrt_m(nn);
  for (int n = 0; n < nn; ++n) inv_sqrt_m[n] = 1.0 / std::sqrt(model.node_mass[n / 3]);
  std::vector<double> ux(nn), uy(nn), fx(nn), fy(nn);
  const detail::KernelView kernel(model);
  const int threads = options.num_threads;
  int more = 0;
  const double lambda = lanczos_largest(
      2 * nn,
      [&](const double* x, double* y) {
        for (int n = 0; n < nn; ++n) {
          ux[n] = x[n] * inv_sqrt_m[n];
          uy[n] = x[nn + n] * inv_sqrt_m[n];
        }
#pragma omp parallel for num_threads(threads) schedule(static)
        for (int b = 0; b < model.num_blocks; ++b) {
          detail::block_forces<false, float>(kernel, weight.data(), ux.data(), uy.data(), b,
                                             &fx[3 * b], &fy[3 * b]);
        }
        for (int n = 0; n < nn; ++n) {
          y[n] = -fx[n] * inv_sqrt_m[n];
          y[nn + n] = -fy[n] * inv_sqrt_m[n];
        }
      },
      &more);
  *iterations += more;
  return std::max(lambda, 0.0);
}

}  // namespace

namespace detail {

// Shared-nodes mode: the operator M_g^-1/2 P^T (K + K_platen) P M_g^-1/2 on the group
// displacements (x components of all groups, then y). K is the blocks' CST stiffness alone:
// intact semi-springs have a zero gap under P, broken ones are absent from the intact mesh.
StableStep shared_nodes_stable_step(const Model& model, const SimulationOptions& options) {
  StableStep out;
  // Kinematic platens add no stiffness (they constrain copies, kinematic_platen.h).
  const bool contacts =
      options.shared_nodes.platen == SharedNodesOptions::Platen::penalty &&
      (options.incident.mode != PlatenMode::none || options.transmitted.mode != PlatenMode::none);
  const double platen_scale = options.shared_nodes.platen_penalty / model.spring_penalty;
  const double alpha = options.mass_damping_1_s;
  const int threads = options.num_threads;
  const double c_p = std::sqrt(model.p_wave_modulus_Pa / model.density_kg_m3);
  out.block_estimate_s =
      *std::min_element(model.min_altitude.begin(), model.min_altitude.end()) / c_p;

  const detail::NodeGroups groups(model, nullptr);
  const int nn = model.num_nodes();
  std::vector<int> first;  // first position of every group
  for (int p = 0; p < nn; ++p) {
    if (groups.group_begins[p]) first.push_back(p);
  }
  const int ng = static_cast<int>(first.size());
  first.push_back(nn);
  std::vector<double> platen_k(nn, 0.0);
  if (contacts) {
    for (std::size_t c = 0; c < model.incident_contact_nodes.size(); ++c) {
      platen_k[model.incident_contact_nodes[c]] += platen_scale * model.incident_contact_k[c];
    }
    for (std::size_t c = 0; c < model.transmitted_contact_nodes.size(); ++c) {
      platen_k[model.transmitted_contact_nodes[c]] += platen_scale * model.transmitted_contact_k[c];
    }
  }

  // Gershgorin: the reduced row sum of a group is at most the sum of its copies' row sums.
  {
    std::vector<double> rx(nn, 0.0), ry(nn, 0.0);
    for (int b = 0; b < model.num_blocks; ++b) {
      const double* gx = &model.grad_x[3 * b];
      const double* gy = &model.grad_y[3 * b];
      const double v = model.volume[b];
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          const double kxx = v * (model.d11 * gx[i] * gx[j] + model.d33 * gy[i] * gy[j]);
          const double kxy = v * (model.d12 * gx[i] * gy[j] + model.d33 * gy[i] * gx[j]);
          const double kyx = v * (model.d12 * gy[i] * gx[j] + model.d33 * gx[i] * gy[j]);
          const double kyy = v * (model.d11 * gy[i] * gy[j] + model.d33 * gx[i] * gx[j]);
          rx[3 * b + i] += std::abs(kxx) + std::abs(kxy);
          ry[3 * b + i] += std::abs(kyx) + std::abs(kyy);
        }
      }
    }
    double w2 = 0.0;
    for (int g = 0; g < ng; ++g) {
      double sx = 0.0, sy = 0.0;
      for (int p = first[g]; p < first[g + 1]; ++p) {
        const int n = groups.order[p];
        sx += rx[n] + platen_k[n];
        sy += ry[n];
      }
      w2 = std::max(w2, std::max(sx, sy) * groups.group_inv_mass[first[g]]);
    }
    out.gershgorin_bound_s = damped_limit(std::sqrt(w2), alpha);
  }

  std::vector<double> inv_sqrt_m(ng);
  for (int g = 0; g < ng; ++g) inv_sqrt_m[g] = std::sqrt(groups.group_inv_mass[first[g]]);
  std::vector<double> ux(nn), uy(nn), fx(nn), fy(nn);
  const detail::KernelView kernel(model);
  const double lambda = lanczos_largest(
      2 * ng,
      [&](const double* x, double* y) {
#pragma omp parallel for num_threads(threads) schedule(static)
        for (int g = 0; g < ng; ++g) {
          const double gx = x[g] * inv_sqrt_m[g], gy = x[ng + g] * inv_sqrt_m[g];
          for (int p = first[g]; p < first[g + 1]; ++p) {
            ux[groups.order[p]] = gx;
            uy[groups.order[p]] = gy;
          }
        }
#pragma omp parallel for num_threads(threads) schedule(static)
        for (int b = 0; b < model.num_blocks; ++b) {
          detail::block_forces_cst(kernel, ux.data(), uy.data(), b, &fx[3 * b], &fy[3 * b]);
        }
#pragma omp parallel for num_threads(threads) schedule(static)
        for (int g = 0; g < ng; ++g) {
          double sx = 0.0, sy = 0.0;
          for (int p = first[g]; p < first[g + 1]; ++p) {
            const int n = groups.order[p];
            sx += -fx[n] + platen_k[n] * ux[n];
            sy += -fy[n];
          }
          y[g] = sx * inv_sqrt_m[g];
          y[ng + g] = sy * inv_sqrt_m[g];
        }
      },
      &out.lanczos_iterations);
  out.omega_max_rad_s = std::sqrt(std::max(lambda, 0.0));
  if (options.fracture) {
    const double split = split_mesh_omega2(model, options, &out.lanczos_iterations);
    out.fracture_bound_s = damped_limit(std::sqrt(split), alpha);
    out.omega_max_rad_s = std::max(out.omega_max_rad_s, std::sqrt(split));
  }
  out.limit_s = damped_limit(out.omega_max_rad_s, alpha);
  return out;
}

}  // namespace detail

StableStep stable_time_step(const Model& model, const SimulationOptions& options) {
  if (options.intact_interfaces == data::IntactInterfaces::shared_nodes) {
    return detail::shared_nodes_stable_step(model, options);
  }
  const bool contacts =
      options.incident.mode != PlatenMode::none || options.transmitted.mode != PlatenMode::none;
  return stable_time_step(model, options.mass_damping_1_s, contacts, options.num_threads);
}

}  // namespace kolsky::solver
