#include "uncertainty.h"

#include <ceres/loss_function.h>

#include <Eigen/SVD>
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

}  // namespace

Uncertainty compute_uncertainty(const Problem& problem, const double* z, const Options& options) {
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
  const Eigen::MatrixXd ju = w.cwiseInverse().asDiagonal() * jw;
  const Eigen::VectorXd c = w.cwiseProduct(w).cwiseProduct(rho1);  // fit weight per row
  // Noise scale from the noise-normalised residuals (1 when the noise levels are right).
  const double dof = rho1.sum() - n;
  const double s2 = dof > 0.0 ? rho1.dot(ru.cwiseProduct(ru)) / dof : 1.0;
  u.residual_scale = std::sqrt(s2);

  const Eigen::MatrixXd g = c.cwiseSqrt().asDiagonal() * ju;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(g, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const Eigen::MatrixXd v = svd.matrixV();
  for (int k = 0; k < sv.size(); ++k) u.singular_values.push_back(sv(k));
  const Eigen::MatrixXd bmat = ju.transpose() * c.cwiseProduct(c).asDiagonal() * ju;
  const double smax = sv.size() > 0 ? sv(0) : 0.0;

  std::vector<bool> kept(n, false);
  for (int k = 0; k < n; ++k) kept[k] = sv(k) > options.min_relative_singular_value * smax;
  Eigen::MatrixXd cov;
  auto covariance = [&] {
    Eigen::MatrixXd ainv = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < n; ++k) {
      if (kept[k]) ainv += v.col(k) * v.col(k).transpose() / (sv(k) * sv(k));
    }
    cov = s2 * ainv * bmat * ainv;
  };
  covariance();
  bool changed = false;
  for (int k = 0; k < n; ++k) {
    const double sd = std::sqrt(std::max(0.0, v.col(k).dot(cov * v.col(k))));
    if (kept[k] && sd > options.max_identifiable_sd) {
      kept[k] = false;
      changed = true;
    }
  }
  if (changed) covariance();

  const auto p = problem.parameters_at(z);
  const auto& free = problem.free_indices();
  u.identifiable.assign(n, true);
  for (int k = 0; k < n; ++k) {
    if (kept[k]) continue;
    UnidentifiedDirection dir;
    dir.singular_value = sv(k);
    dir.sd_internal = sv(k) > 0.0 ? u.residual_scale / sv(k) : INFINITY;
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
  u.computed = true;
  std::ostringstream msg;
  msg << "covariance from the finite-difference Jacobian at the result, " << m
      << " residuals, noise scale " << u.residual_scale;
  if (!u.unidentified.empty()) {
    msg << "; " << u.unidentified.size() << " direction(s) not determined by the data";
  }
  u.message = msg.str();
  return u;
}

}  // namespace kolsky::calibrate::detail
