#include "uncertainty.h"

#include <ceres/loss_function.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace kolsky::calibrate::detail {
namespace {

std::string internal_label(const Parameter& p) {
  return p.scale == Scale::log ? "ln(" + p.name + ")" : p.name + "/" + [&] {
    std::ostringstream s;
    s << p.typical;
    return s.str();
  }();
}

// Upper quantile of the chi-square distribution with k degrees of freedom at probability
// 1 - p_value (Wilson-Hilferty: within 1 % of the exact quantile for k >= 2).
double chi_square_quantile(int k, double p_value) {
  // Standard normal quantile z with P(Z > z) = p_value, by bisection on erfc.
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > p_value ? lo : hi) = mid;
  }
  const double z = 0.5 * (lo + hi), c = 2.0 / (9.0 * k);
  return k * std::pow(std::max(0.0, 1.0 - c + z * std::sqrt(c)), 3);
}

// The Eq. (5) envelope check (Options::envelope_min_relative_singular_value): directions of
// the free a, b, k (internal coordinates) that tau_s at the shot's shear-break pressures does
// not determine.
struct EnvelopeNulls {
  std::vector<UnidentifiedDirection> directions;
  Eigen::MatrixXd z;  // [n x directions]: each direction as a unit vector in internal coordinates
  // For DerivedQuantity::determined: the column normalisation of d tau_s / dz (free index ->
  // norm, 0 where not an envelope column) and each null direction in normalised units.
  Eigen::VectorXd norms;
  Eigen::MatrixXd normalised;  // [n x directions]
};

EnvelopeNulls envelope_nulls(const Problem& problem, const double* z, const Options& options) {
  EnvelopeNulls out;
  const int n = problem.num_free();
  out.z.resize(n, 0);
  out.normalised.resize(n, 0);
  out.norms = Eigen::VectorXd::Zero(n);
  if (!(options.envelope_min_relative_singular_value > 0.0)) return out;
  // Several shots: the shear breaks of all of them (Problem::fracture_record_at).
  const auto record = problem.fracture_record_at(z);
  if (!record || record->shear_pressures_Pa.empty() ||
      !(record->envelope_pressure_scale_Pa > 0.0)) {
    return out;
  }
  const auto p = problem.parameters_at(z);
  const auto& free = problem.free_indices();
  const Parameter* b = find_parameter(p, "b");
  const Parameter* k = find_parameter(p, "k");
  if (!b || !k) return out;
  std::vector<int> cols;  // free indices j of a, b, k
  for (int j = 0; j < n; ++j) {
    const std::string& name = p[free[j]].name;
    if (name == "a" || name == "b" || name == "k") cols.push_back(j);
  }
  if (cols.size() < 2) return out;
  // d tau_s / d(a, b, k) at each shear break, over tau_HEL, times dp/dz.
  const auto& pressures = record->shear_pressures_Pa;
  Eigen::MatrixXd e(static_cast<Eigen::Index>(pressures.size()),
                    static_cast<Eigen::Index>(cols.size()));
  double p_min = INFINITY, p_max = -INFINITY;
  for (std::size_t i = 0; i < pressures.size(); ++i) {
    const double ps = pressures[i] / record->envelope_pressure_scale_Pa;
    p_min = std::min(p_min, pressures[i]);
    p_max = std::max(p_max, pressures[i]);
    const double ex = std::exp(-k->value * ps);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const Parameter& q = p[free[cols[c]]];
      const double d = q.name == "a" ? 1.0 : (q.name == "b" ? ex : -b->value * ps * ex);
      e(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) =
          d * (q.scale == Scale::log ? q.value : q.typical);
    }
  }
  Eigen::VectorXd norms(e.cols());
  for (Eigen::Index c = 0; c < e.cols(); ++c) {
    norms(c) = e.col(c).norm();
    if (norms(c) > 0.0) e.col(c) /= norms(c);
    out.norms(cols[static_cast<std::size_t>(c)]) = norms(c);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(e, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const Eigen::MatrixXd v = svd.matrixV();
  if (sv.size() == 0 || !(sv(0) > 0.0)) return out;
  for (Eigen::Index kk = 0; kk < sv.size(); ++kk) {
    if (sv(kk) >= options.envelope_min_relative_singular_value * sv(0)) continue;
    UnidentifiedDirection dir;
    dir.singular_value = sv(kk);
    dir.sd_internal = INFINITY;
    // The direction in internal coordinates (v is in normalised units) and as relative changes
    // dp / p: a + b is small against a and b, so in internal units a move along the direction
    // hides the k it carries.
    Eigen::VectorXd dz = Eigen::VectorXd::Zero(n), vn = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd rel(v.rows());
    for (Eigen::Index c = 0; c < v.rows(); ++c) {
      const int j = cols[static_cast<std::size_t>(c)];
      const Parameter& q = p[free[j]];
      const double dpdz = q.scale == Scale::log ? q.value : q.typical;
      dz(j) = norms(c) > 0.0 ? v(c, kk) / norms(c) : 0.0;
      vn(j) = v(c, kk);
      rel(c) = dz(j) * dpdz / (q.value != 0.0 ? q.value : 1e-300);
    }
    rel.normalize();
    dz.normalize();
    Eigen::Index lead = 0;
    for (Eigen::Index c = 0; c < rel.size(); ++c) {
      if (std::abs(rel(c)) > std::abs(rel(lead))) lead = c;
    }
    const double sign = rel(lead) < 0.0 ? -1.0 : 1.0;
    std::ostringstream text;
    text << std::fixed << std::setprecision(2);
    for (Eigen::Index c = 0; c < rel.size(); ++c) {
      const double comp = sign * rel(c);
      if (std::abs(comp) <= options.component_threshold) continue;
      const int j = cols[static_cast<std::size_t>(c)];
      const Parameter& q = p[free[j]];
      if (!dir.components.empty()) {
        text << (comp < 0 ? " - " : " + ");
      } else if (comp < 0) {
        text << "-";
      }
      text << std::abs(comp) << " d" << q.name << "/" << q.name;
      dir.components.emplace_back(q.name, comp);
    }
    text << std::setprecision(0) << " (Eq. 5 over the " << pressures.size()
         << " shear breaks at P = " << p_min / 1e6 << " to " << p_max / 1e6
         << " MPa, relative singular value " << std::scientific << std::setprecision(1)
         << sv(kk) / sv(0) << ")";
    dir.description = text.str();
    out.directions.push_back(dir);
    out.z.conservativeResize(n, out.z.cols() + 1);
    out.z.col(out.z.cols() - 1) = dz;
    out.normalised.conservativeResize(n, out.normalised.cols() + 1);
    out.normalised.col(out.normalised.cols() - 1) = vn;
  }
  return out;
}

// Shear envelope quantities (DerivedQuantity) by the delta method over `cov` (internal
// coordinates, restricted to the determined directions). `fd_null` holds the finite-difference
// directions left out of the covariance (columns, internal coordinates).
void derive_envelope_quantities(const Problem& problem, const double* z, const Options& options,
                                const Eigen::MatrixXd& cov, const Eigen::MatrixXd& fd_null,
                                const EnvelopeNulls& env, Uncertainty* u,
                                std::vector<Eigen::VectorXd>* steps, const double* value_z,
                                const EnvelopeExtras* extras) {
  // Values and P* at the result value_z (its run is cached: the fit evaluated it); the
  // gradient at z, where the covariance comes from (an earlier point when the fit ended without
  // a Jacobian at the result), as the parameters' sd.
  const auto record = problem.fracture_record_at(problem.runs_cached_at(value_z) ? value_z : z);
  if (!record) return;
  const auto p = problem.parameters_at(value_z);
  const auto pz = problem.parameters_at(z);
  const auto& free = problem.free_indices();
  const int n = problem.num_free();
  const Parameter* tau0 = find_parameter(p, "tau0");
  const Parameter* alpha = find_parameter(p, "alpha");
  const Parameter* a = find_parameter(p, "a");
  const Parameter* b = find_parameter(p, "b");
  const Parameter* k = find_parameter(p, "k");
  const bool eq4 = tau0 && alpha;
  const bool eq5 = a && b && k && record->envelope_pressure_scale_Pa > 0.0 &&
                   record->envelope_stress_scale_Pa > 0.0;
  if (!eq4 && !eq5) return;
  bool any_free = false;
  for (int j = 0; j < n; ++j) {
    const std::string& name = p[free[j]].name;
    any_free = any_free || (eq4 ? name == "tau0" || name == "alpha"
                                : name == "a" || name == "b" || name == "k");
  }
  if (!any_free) return;
  std::vector<double> pressures = record->shear_pressures_Pa;
  u->shear_breaks = static_cast<int>(pressures.size());
  double p_star = NAN;
  if (!pressures.empty()) {
    std::sort(pressures.begin(), pressures.end());
    const std::size_t m = pressures.size();
    p_star = m % 2 ? pressures[m / 2] : 0.5 * (pressures[m / 2 - 1] + pressures[m / 2]);
  }
  u->representative_shear_pressure_Pa = p_star;
  const double ph = record->envelope_pressure_scale_Pa, th = record->envelope_stress_scale_Pa;

  // Value and d value / d p (by parameter name) of tau_s(P) and of its P-derivative at P.
  struct Form {
    double value;
    std::vector<std::pair<std::string, double>> gradient;
  };
  auto value_of = [](const std::vector<Parameter>& q, const char* name) {
    return find_parameter(q, name)->value;
  };
  auto strength_on = [&](const std::vector<Parameter>& q, double pr) -> Form {
    if (eq4) {
      return {value_of(q, "tau0") + value_of(q, "alpha") * pr, {{"tau0", 1.0}, {"alpha", pr}}};
    }
    const double qa = value_of(q, "a"), qb = value_of(q, "b"), qk = value_of(q, "k");
    const double ex = std::exp(-qk * pr / ph);
    return {th * (qa + qb * ex), {{"a", th}, {"b", th * ex}, {"k", -th * qb * pr / ph * ex}}};
  };
  auto slope_on = [&](const std::vector<Parameter>& q) -> Form {
    if (eq4) return {value_of(q, "alpha"), {{"alpha", 1.0}}};
    const double qb = value_of(q, "b"), qk = value_of(q, "k");
    return {-qb * qk * th / ph, {{"b", -qk * th / ph}, {"k", -qb * th / ph}}};
  };
  // Value at the result, gradient at the covariance point.
  auto strength_at = [&](double pr) -> Form {
    Form f = strength_on(pz, pr);
    f.value = strength_on(p, pr).value;
    return f;
  };
  auto slope_at_zero = [&]() -> Form {
    Form f = slope_on(pz);
    f.value = slope_on(p).value;
    return f;
  };
  std::ostringstream where;
  where << std::setprecision(3);
  if (!pressures.empty()) {
    where << "the median pressure of the " << pressures.size()
          << " shear breaks of the result's run (" << pressures.front() / 1e6 << " to "
          << pressures.back() / 1e6 << " MPa)";
  }
  auto add = [&](const std::string& name, const std::string& unit, const Form& f,
                 const std::string& text) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);  // d q / d z
    for (int j = 0; j < n; ++j) {
      const Parameter& q = pz[free[j]];
      for (const auto& [pn, d] : f.gradient) {
        if (pn == q.name) g(j) += d * (q.scale == Scale::log ? q.value : q.typical);
      }
    }
    if (!(g.norm() > 0.0)) return;  // none of its parameters is free
    DerivedQuantity dq;
    dq.name = name;
    dq.unit = unit;
    dq.value = f.value;
    dq.description = text;
    // Components along the undetermined directions, of the gradient normalised in the metric in
    // which each direction was found.
    const Eigen::VectorXd gu = g / g.norm();
    double worst_fd = 0.0, worst_env = 0.0;
    for (Eigen::Index c = 0; c < fd_null.cols(); ++c)
      worst_fd = std::max(worst_fd, std::abs(gu.dot(fd_null.col(c))));
    if (env.normalised.cols() > 0) {
      Eigen::VectorXd gn = Eigen::VectorXd::Zero(n);  // gradient in normalised envelope units
      for (int j = 0; j < n; ++j) {
        if (env.norms(j) > 0.0) gn(j) = g(j) / env.norms(j);
      }
      // A free non-envelope parameter (tensile_strength) enters q not at all, so gn spans the
      // envelope columns only.
      if (gn.norm() > 0.0) gn /= gn.norm();
      for (Eigen::Index c = 0; c < env.normalised.cols(); ++c)
        worst_env = std::max(worst_env, std::abs(gn.dot(env.normalised.col(c))));
    }
    dq.determined = worst_fd <= options.component_threshold &&
                    worst_env <= options.envelope_min_relative_singular_value;
    dq.undetermined_component = std::max(worst_fd, worst_env);
    dq.sd = dq.determined ? std::sqrt(std::max(0.0, g.dot(cov * g))) : NAN;
    u->derived.push_back(dq);
    if (steps) {
      steps->push_back(dq.determined && dq.sd > 0.0 ? Eigen::VectorXd(cov * g / dq.sd)
                                                    : Eigen::VectorXd());
    }
  };
  if (!pressures.empty()) {
    std::ostringstream text;
    text << (eq4 ? "tau0 + alpha P*" : "tau_HEL (a + b exp(-k P* / P_HEL))")
         << " at P* = " << std::setprecision(3) << p_star / 1e6 << " MPa, " << where.str();
    add("shear_strength_at_p_star", "Pa", strength_at(p_star), text.str());
  }
  add("cohesion", "Pa", strength_at(0.0),
      eq4 ? "tau0, tau_s at P = 0" : "tau_HEL (a + b), tau_s at P = 0");
  add("initial_pressure_slope", "1", slope_at_zero(),
      eq4 ? "alpha, d tau_s / dP" : "-b k tau_HEL / P_HEL, d tau_s / dP at P = 0");
  if (!extras) return;
  // Several shots: tau_s at each shot's break pressure, and the secant slope between
  // consecutive ones (value and gradient of (tau_s(P2) - tau_s(P1)) / (P2 - P1)).
  const auto& points = extras->pressures_Pa;
  for (const auto& [label, pr] : points) {
    std::ostringstream text;
    text << "tau_s at " << std::setprecision(3) << pr / 1e6 << " MPa, the median pressure of the "
         << "shear breaks of shot " << label;
    add("shear_strength_at@" + label, "Pa", strength_at(pr), text.str());
  }
  for (std::size_t i = 1; i < points.size(); ++i) {
    const double p1 = points[i - 1].second, p2 = points[i].second;
    if (!(p2 > p1)) continue;
    const Form f1 = strength_at(p1), f2 = strength_at(p2);
    Form slope{(f2.value - f1.value) / (p2 - p1), {}};
    for (const auto& [name, d] : f2.gradient) slope.gradient.emplace_back(name, d / (p2 - p1));
    for (const auto& [name, d] : f1.gradient) slope.gradient.emplace_back(name, -d / (p2 - p1));
    std::ostringstream text;
    text << "(tau_s(P2) - tau_s(P1)) / (P2 - P1) between " << std::setprecision(3) << p1 / 1e6
         << " MPa (shot " << points[i - 1].first << ") and " << p2 / 1e6 << " MPa (shot "
         << points[i].first << ")";
    add("envelope_slope@" + points[i - 1].first + ".." + points[i].first, "1", slope, text.str());
  }
}

}  // namespace

Uncertainty compute_uncertainty(const Problem& problem, const double* z, const Options& options,
                                std::vector<Eigen::VectorXd>* derived_steps,
                                Eigen::MatrixXd* hessian, const double* value_z,
                                const EnvelopeExtras* extras) {
  Uncertainty u;
  const int n = problem.num_free();
  const int m = problem.num_residuals();
  const Eigen::VectorXd& r = problem.residuals();
  const Eigen::MatrixXd& jw = problem.jacobian();
  // Per row: block weight w and robust factor rho'(s) of its residual block.
  Eigen::VectorXd w(m), rho1(m);
  for (const auto& b : problem.blocks()) {
    for (int start = b.offset; start < b.offset + b.count; start += b.group) {
      double d = 1.0;
      if (b.loss) {
        double rho[3];
        b.loss->Evaluate(r.segment(start, b.group).squaredNorm(), rho);
        d = rho[1];
      }
      w.segment(start, b.group).setConstant(b.weight);
      rho1.segment(start, b.group).setConstant(d);
    }
  }
  const Eigen::VectorXd ru = r.cwiseQuotient(w);
  Eigen::MatrixXd ju = w.cwiseInverse().asDiagonal() * jw;
  // The Eq. (5) envelope's null directions are projected out of the Jacobian: the shot cannot
  // inform them, and what the finite-difference columns show along them is the staircase
  // roughness of the breaking response, which would otherwise pass for information
  // (docs/calibration.md, "Shear envelope quantities a shot determines").
  const EnvelopeNulls env = envelope_nulls(problem, z, options);
  Eigen::MatrixXd env_basis(n, 0);
  if (env.z.cols() > 0) {
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(env.z);
    env_basis = qr.householderQ() * Eigen::MatrixXd::Identity(n, env.z.cols());
    ju -= (ju * env_basis) * env_basis.transpose();
  }
  const Eigen::VectorXd c = w.cwiseProduct(w).cwiseProduct(rho1);  // fit weight per row
  // Noise scale from the noise-normalised residuals (1 when the noise levels are right). It
  // scales the covariance up, never down: the noise levels were measured independently, and a
  // residual below them must not shrink the reported uncertainty.
  const double dof = rho1.sum() - n;
  u.reduced_chi_square = dof > 0.0 ? rho1.dot(ru.cwiseProduct(ru)) / dof : 1.0;
  const double s2 = std::max(1.0, u.reduced_chi_square);
  u.residual_scale = std::sqrt(s2);

  const Eigen::MatrixXd g = c.cwiseSqrt().asDiagonal() * ju;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(g, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const Eigen::MatrixXd v = svd.matrixV();
  for (int k = 0; k < sv.size(); ++k) u.singular_values.push_back(sv(k));
  u.singular_vectors.assign(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < v.cols(); ++k) u.singular_vectors[i][k] = v(i, k);
  }
  // A direction of v inside the projected-out envelope subspace.
  auto in_envelope_null = [&](int k) {
    return env_basis.cols() > 0 && (env_basis.transpose() * v.col(k)).norm() > 0.5;
  };
  const Eigen::MatrixXd bmat = ju.transpose() * c.cwiseProduct(c).asDiagonal() * ju;
  const double smax = sv.size() > 0 ? sv(0) : 0.0;

  // Segment consistency in the subspace of the kept directions: each segment's residual,
  // projected on the column space of its own Jacobian, is its separate estimate's offset from
  // the fit in noise units. Without model error (white noise of the measured level times
  // reduced_chi_square) the sum of their squares is chi-square with sum(rank) - n_kept
  // degrees of freedom (exact for uniform weights; the balancing weights make it approximate).
  // Rows inside one segment share a block weight, so the projection does not depend on it.
  const Eigen::VectorXd sr = rho1.cwiseSqrt();
  auto consistency = [&](const std::vector<bool>& kept, double* chi2) {
    std::vector<int> cols;
    for (int k = 0; k < n; ++k) {
      if (kept[k]) cols.push_back(k);
    }
    if (cols.empty() || options.consistency_segments < 2) return 0;
    Eigen::MatrixXd vk(n, static_cast<int>(cols.size()));
    for (std::size_t i = 0; i < cols.size(); ++i) vk.col(static_cast<int>(i)) = v.col(cols[i]);
    const Eigen::MatrixXd jk = sr.asDiagonal() * ju * vk;
    const Eigen::VectorXd rk = sr.cwiseProduct(ru);
    const double jmax = jk.norm();
    int ranks = 0;
    *chi2 = 0.0;
    for (const auto& b : problem.blocks()) {
      // Cut by samples (a gauge) or by (frame, point) pairs (DIC, rows in frame order).
      const int unit = b.dic ? 2 : 1;
      const int groups = b.count / unit;
      const int parts = std::min(options.consistency_segments, groups);
      for (int q = 0; q < parts; ++q) {
        const int g0 = groups * q / parts, g1 = groups * (q + 1) / parts;
        const int row = b.offset + g0 * unit, rows = (g1 - g0) * unit;
        if (rows <= 0) continue;
        Eigen::JacobiSVD<Eigen::MatrixXd> seg(jk.middleRows(row, rows), Eigen::ComputeThinU);
        const Eigen::VectorXd ss = seg.singularValues();
        for (int k = 0; k < ss.size(); ++k) {
          if (!(ss(k) > 1e-9 * jmax)) continue;
          const double proj = seg.matrixU().col(k).dot(rk.segment(row, rows));
          *chi2 += proj * proj;
          ++ranks;
        }
      }
    }
    return ranks - static_cast<int>(cols.size());
  };

  std::vector<bool> kept(n, false);
  for (int k = 0; k < n; ++k) kept[k] = sv(k) > options.min_relative_singular_value * smax;
  Eigen::MatrixXd cov;
  auto covariance = [&] {
    Eigen::MatrixXd ainv = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < n; ++k) {
      if (kept[k]) ainv += v.col(k) * v.col(k).transpose() / (sv(k) * sv(k));
    }
    double raw = 0.0;
    u.consistency_dof = consistency(kept, &raw);
    // In units of the observed noise (reduced_chi_square), so that a wrong noise level alone
    // does not count as disagreement.
    const double chi2 = raw / std::max(u.reduced_chi_square, 1e-300);
    u.consistency_chi_square = chi2;
    u.model_error_scale = 1.0;
    u.model_error_detected = false;
    u.consistency_threshold = 0.0;
    if (u.consistency_dof > 0) {
      u.consistency_threshold = chi_square_quantile(u.consistency_dof, options.consistency_p_value);
      if (chi2 > u.consistency_threshold) {
        u.model_error_detected = true;
        // A systematic model error acts on every segment alike, so averaging over segments
        // does not reduce it: the variance is raised to the information-weighted mean square
        // of the segments' own deviations from the fit, less its noise part (1-D:
        // (chi2 - dof + 1) / A, A the Fisher information; per kept direction on average).
        // This is wider than the Birge ratio chi2 / dof, which assumes independent errors per
        // segment and left a 3 % gauge error 2.6 sd from the truth (uncertainty_test.cc).
        const int nk = static_cast<int>(std::count(kept.begin(), kept.end(), true));
        const double f =
            std::max(1.0, (1.0 + (chi2 - u.consistency_dof) / nk) * u.reduced_chi_square / s2);
        u.model_error_scale = std::sqrt(f);
      }
    }
    cov = s2 * u.model_error_scale * u.model_error_scale * ainv * bmat * ainv;
  };
  covariance();
  for (int pass = 0; pass < n; ++pass) {
    bool changed = false;
    for (int k = 0; k < n; ++k) {
      const double sd = std::sqrt(std::max(0.0, v.col(k).dot(cov * v.col(k))));
      if (kept[k] && sd > options.max_identifiable_sd) {
        kept[k] = false;
        changed = true;
      }
    }
    if (!changed) break;
    covariance();
  }

  const auto p = problem.parameters_at(z);
  const auto& free = problem.free_indices();
  u.identifiable.assign(n, true);
  Eigen::MatrixXd fd_null(n, 0);
  for (int k = 0; k < n; ++k) {
    if (kept[k] || in_envelope_null(k)) continue;  // the latter reported by the envelope check
    fd_null.conservativeResize(n, fd_null.cols() + 1);
    fd_null.col(fd_null.cols() - 1) = v.col(k);
    UnidentifiedDirection dir;
    dir.singular_value = sv(k);
    dir.sd_internal = sv(k) > 0.0 ? u.residual_scale * u.model_error_scale / sv(k) : INFINITY;
    int lead = 0;
    for (int j = 0; j < n; ++j) {
      if (std::abs(v(j, k)) > std::abs(v(lead, k))) lead = j;
    }
    const double sign = v(lead, k) < 0.0 ? -1.0 : 1.0;
    std::ostringstream text;
    text << std::fixed << std::setprecision(2);
    for (int j = 0; j < n; ++j) {
      const double comp = sign * v(j, k);
      if (std::abs(comp) <= options.component_threshold) continue;
      const Parameter& q = p[free[j]];
      dir.components.emplace_back(q.name, comp);
      u.identifiable[j] = false;
      if (!dir.components.empty() && dir.components.size() > 1)
        text << (comp < 0 ? " - " : " + ");
      else if (comp < 0)
        text << "-";
      text << std::abs(comp) << " " << internal_label(q);
    }
    dir.description = text.str();
    u.unidentified.push_back(dir);
  }

  // Internal -> SI: dp/dz = p (log) or typical (linear).
  Eigen::VectorXd d(n);
  for (int j = 0; j < n; ++j) {
    const Parameter& q = p[free[j]];
    d(j) = q.scale == Scale::log ? q.value : q.typical;
  }
  u.sd.assign(n, NAN);
  u.covariance.assign(n, std::vector<double>(n, NAN));
  u.correlation.assign(n, std::vector<double>(n, NAN));
  for (int i = 0; i < n; ++i) {
    if (!u.identifiable[i]) continue;
    u.sd[i] = d(i) * std::sqrt(std::max(0.0, cov(i, i)));
    for (int j = 0; j < n; ++j) {
      if (!u.identifiable[j]) continue;
      u.covariance[i][j] = d(i) * d(j) * cov(i, j);
      const double den = std::sqrt(cov(i, i) * cov(j, j));
      u.correlation[i][j] = den > 0.0 ? cov(i, j) / den : (i == j ? 1.0 : 0.0);
    }
  }
  // The envelope's null directions: their parameters are not measured.
  for (const UnidentifiedDirection& dir : env.directions) {
    for (const auto& [name, comp] : dir.components) {
      for (int j = 0; j < n; ++j) {
        if (p[free[j]].name != name) continue;
        u.identifiable[j] = false;
        u.sd[j] = NAN;
        for (int i = 0; i < n; ++i) {
          u.covariance[j][i] = u.covariance[i][j] = NAN;
          u.correlation[j][i] = u.correlation[i][j] = NAN;
        }
      }
    }
    u.unidentified.push_back(dir);
  }
  if (derived_steps) derived_steps->clear();
  derive_envelope_quantities(problem, z, options, cov, fd_null, env, &u, derived_steps,
                             value_z ? value_z : z, extras);
  if (hessian) *hessian = jw.transpose() * rho1.asDiagonal() * jw;
  u.computed = true;
  std::ostringstream msg;
  msg << "covariance from the finite-difference Jacobian at the result, " << m
      << " residuals, noise scale " << u.residual_scale;
  if (u.reduced_chi_square > 1.0) {
    msg << " (reduced chi-square " << u.reduced_chi_square << " > 1: covariance scaled by it)";
  }
  if (u.model_error_detected) {
    msg << "; the data segments disagree beyond their noise (chi-square "
        << u.consistency_chi_square << " for " << u.consistency_dof << " dof, threshold "
        << u.consistency_threshold
        << "): model error or correlated noise, standard deviations multiplied by "
        << u.model_error_scale;
  }
  if (!u.unidentified.empty()) {
    msg << "; " << u.unidentified.size() << " direction(s) not determined by the data";
  }
  u.message = msg.str();
  return u;
}

}  // namespace kolsky::calibrate::detail
