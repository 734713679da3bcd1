#include "kolsky/calibrate/calibrator.h"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <set>
#include <sstream>

#include "problem.h"
#include "stage.h"
#include "uncertainty.h"

namespace kolsky::calibrate {
namespace {

using Clock = std::chrono::steady_clock;

// A slice of the shared residual vector as one Ceres residual block. All slices evaluate the
// same detail::Problem, which caches by point, so one forward run serves them all.
class SliceCost : public ceres::CostFunction {
 public:
  SliceCost(detail::Problem* problem, int offset, int count)
      : problem_(problem), offset_(offset), count_(count) {
    set_num_residuals(count);
    mutable_parameter_block_sizes()->push_back(problem->num_free());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const bool jac = jacobians != nullptr && jacobians[0] != nullptr;
    if (!problem_->evaluate(parameters[0], jac)) return false;
    const int n = problem_->num_free();
    for (int i = 0; i < count_; ++i) residuals[i] = problem_->residuals()(offset_ + i);
    if (jac) {
      for (int i = 0; i < count_; ++i) {
        for (int j = 0; j < n; ++j) jacobians[0][i * n + j] = problem_->jacobian()(offset_ + i, j);
      }
    }
    return true;
  }

 private:
  detail::Problem* problem_;
  int offset_;
  int count_;
};

class Callback : public ceres::IterationCallback {
 public:
  Callback(const detail::Problem& problem, const std::vector<double>& z, int stage, int sims_before,
           Clock::time_point t0, const Options& options, const ProgressCallback& progress,
           std::vector<IterationRecord>* records)
      : problem_(problem),
        z_(z),
        stage_(stage),
        sims_before_(sims_before),
        t0_(t0),
        options_(options),
        progress_(progress),
        records_(records) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    IterationRecord rec;
    rec.stage = stage_;
    rec.iteration = s.iteration;
    rec.cost = s.cost;
    for (std::size_t j = 0; j < z_.size(); ++j) {
      rec.values.push_back(problem_.parameters()[problem_.free_indices()[j]].from_internal(z_[j]));
    }
    rec.simulations = sims_before_ + problem_.simulations();
    rec.wall_time_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    rec.step_accepted = s.step_is_successful || s.iteration == 0;
    records_->push_back(rec);
    if (progress_) progress_(rec);
    if (problem_.budget_hit() || problem_.interrupted()) {
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    if (options_.interrupt && options_.interrupt->load()) {
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const detail::Problem& problem_;
  const std::vector<double>& z_;
  int stage_;
  int sims_before_;
  Clock::time_point t0_;
  const Options& options_;
  const ProgressCallback& progress_;
  std::vector<IterationRecord>* records_;
};

bool has_free_envelope(const std::vector<Parameter>& parameters) {
  for (const auto& p : parameters) {
    if (p.free && (p.name == "a" || p.name == "b" || p.name == "k" || p.name == "tau0" ||
                   p.name == "alpha")) {
      return true;
    }
  }
  return false;
}

int count_free(const std::vector<Parameter>& parameters) {
  int n = 0;
  for (const auto& p : parameters) n += p.free ? 1 : 0;
  return n;
}

// Secant check of the derived quantities (Options::derived_secant_check_sd): the cost at
// z +- t * step and z +- 2 t * step (step: one sd of the quantity along its least-cost
// direction), one parallel batch; at each distance (c+ + c-) / 2 - c0 against the Gauss-Newton
// 0.5 t^2 step^T H step. The average of both sides cancels the linear term, so a gradient left
// by a fit stopped on its budget does not count as curvature. The farther probe sees a cost
// that is steep near the result and flat beyond (a staircase of breaking events).
void secant_check(detail::Problem* problem, const std::vector<double>& z,
                  const std::vector<Eigen::VectorXd>& steps, const Eigen::MatrixXd& hessian,
                  const Options& options, Uncertainty* u) {
  constexpr double kDistances[] = {1.0, 2.0};  // in units of derived_secant_check_sd
  constexpr int kPoints = 4;                   // per quantity
  const double t = options.derived_secant_check_sd;
  const int n = problem->num_free();
  std::vector<std::vector<double>> points;
  std::vector<int> which;
  for (std::size_t i = 0; i < steps.size() && i < u->derived.size(); ++i) {
    if (steps[i].size() != n) continue;
    bool inside = true;
    std::vector<std::vector<double>> mine;
    for (double f : kDistances) {
      std::vector<double> lo = z, hi = z;
      for (int j = 0; j < n; ++j) {
        const Parameter& q = problem->parameters()[problem->free_indices()[j]];
        lo[j] -= f * t * steps[i](j);
        hi[j] += f * t * steps[i](j);
        inside = inside && lo[j] >= q.internal_lower() && lo[j] <= q.internal_upper() &&
                 hi[j] >= q.internal_lower() && hi[j] <= q.internal_upper();
      }
      mine.push_back(lo);
      mine.push_back(hi);
    }
    if (!inside) continue;
    points.insert(points.end(), mine.begin(), mine.end());
    which.push_back(static_cast<int>(i));
  }
  // Within the reserve, or as many quantities as it allows (the first ones: tau_s at P* first).
  while (!points.empty() &&
         problem->simulations() + static_cast<int>(points.size()) * problem->num_shots() >
             problem->budget()) {
    points.resize(points.size() - kPoints);
    which.pop_back();
  }
  if (points.empty() || !problem->prefetch(points)) return;
  if (!problem->evaluate(z.data(), false)) return;
  const double c0 = problem->cost(problem->residuals());
  for (std::size_t m = 0; m < which.size(); ++m) {
    const Eigen::VectorXd& d = steps[static_cast<std::size_t>(which[m])];
    DerivedQuantity& q = u->derived[static_cast<std::size_t>(which[m])];
    double worst = 0.0;
    bool ok = true;
    for (std::size_t k = 0; k < std::size(kDistances) && ok; ++k) {
      double c[2];
      for (int side = 0; side < 2 && ok; ++side) {
        ok = problem->evaluate(points[kPoints * m + 2 * k + side].data(), false);
        if (ok) c[side] = problem->cost(problem->residuals());
      }
      if (!ok) break;
      const double tk = kDistances[k] * t;
      const double predicted = 0.5 * tk * tk * d.dot(hessian * d);
      const double actual = 0.5 * (c[0] + c[1]) - c0;
      worst = std::max(worst, actual > 0.0 ? predicted / actual : INFINITY);
    }
    if (!ok) continue;
    q.secant_curvature_ratio = worst;
    if (!std::isfinite(worst)) {  // the cost does not rise at all: not determined to that sd
      q.determined = false;
      q.sd = NAN;
      q.description += "; the cost does not rise over the secant check";
      continue;
    }
    q.secant_scale = std::sqrt(std::max(1.0, worst));
    q.sd *= q.secant_scale;
  }
}

double rms(const Eigen::VectorXd& v, int offset, int count) {
  return count > 0 ? std::sqrt(v.segment(offset, count).squaredNorm() / count) : 0.0;
}

// Threshold scan (Options::threshold_scan_points): for each free parameter with a scan_step,
// in turn, the cost at z_j + k scan_step, k = -K..K (inside the bounds), the runs of one
// parameter in one parallel batch; z moves to the lowest cost found. Returns a note for the
// message ("" when nothing was scanned). On an interrupt it stops (problem->interrupted()).
std::string scan_thresholds(detail::Problem* problem, const Options& options,
                            std::vector<double>* z) {
  const int points = options.threshold_scan_points;
  const int n = problem->num_free();
  if (points <= 0) return "";
  std::ostringstream note;
  for (int j = 0; j < n; ++j) {
    const Parameter& q = problem->parameters()[problem->free_indices()[j]];
    if (!(q.scan_step > 0.0) || q.role != Role::simulation) continue;
    std::vector<std::vector<double>> trial;
    for (int k = -points; k <= points; ++k) {
      std::vector<double> zz = *z;
      zz[j] += k * q.scan_step;
      if (k != 0 && zz[j] >= q.internal_lower() && zz[j] <= q.internal_upper()) {
        trial.push_back(zz);
      }
    }
    // Room for the scan and one Jacobian after it (central differences: 2 runs a parameter),
    // one run per shot at each point.
    const int after = 1 + 2 * n;
    if (problem->simulations() + (static_cast<int>(trial.size()) + after) * problem->num_shots() >
        problem->budget()) {
      note << "threshold scan of " << q.name << " skipped (budget); ";
      continue;
    }
    if (!problem->prefetch(trial)) return note.str();  // interrupted
    const double start = q.from_internal((*z)[j]);
    if (!problem->evaluate(z->data(), false)) continue;
    double best = problem->cost(problem->residuals());
    std::vector<double> best_z = *z;
    for (const auto& zz : trial) {
      if (!problem->evaluate(zz.data(), false)) continue;  // a failed run is not a candidate
      const double c = problem->cost(problem->residuals());
      if (c < best) {
        best = c;
        best_z = zz;
      }
    }
    *z = best_z;
    problem->evaluate(z->data(), false);  // cached: leaves the residuals at the chosen point
    note << "threshold scan: " << q.name << " " << start << " -> " << q.from_internal((*z)[j])
         << " " << q.unit << " (" << trial.size() << " runs); ";
  }
  return note.str();
}

}  // namespace

namespace detail {

std::unique_ptr<ceres::LossFunction> make_loss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::huber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::cauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
    case RobustLoss::none:
      break;
  }
  return nullptr;
}

bool check_start(const std::vector<Parameter>& parameters, std::string* why) {
  std::ostringstream msg;
  std::set<std::string> seen;
  int free = 0;
  for (const auto& p : parameters) {
    if (!seen.insert(p.name).second) {
      msg << "parameter " << p.name << " given twice";
      *why = msg.str();
      return false;
    }
    if (!std::isfinite(p.value)) {
      msg << "start value of " << p.name << " is not finite";
    } else if (!(p.lower < p.upper)) {
      msg << "bounds of " << p.name << " are empty: [" << p.lower << ", " << p.upper << "]";
    } else if (p.free && (p.value < p.lower || p.value > p.upper)) {
      msg << "start value " << p.name << " = " << p.value << " " << p.unit
          << " lies outside its bounds [" << p.lower << ", " << p.upper << "]";
    } else if (p.scale == Scale::log && !(p.value > 0.0)) {
      msg << p.name << " has log scale but start value " << p.value << " is not positive";
    } else if (p.scale == Scale::linear && !(p.typical > 0.0)) {
      msg << p.name << " needs a positive typical magnitude";
    } else if (p.free && !(p.fd_step > 0.0)) {
      msg << p.name << " needs a positive finite-difference step";
    }
    if (!msg.str().empty()) {
      *why = msg.str();
      return false;
    }
    free += p.free ? 1 : 0;
  }
  if (free == 0) {
    *why = "no free parameter";
    return false;
  }
  return true;
}

StageOutcome run_stage(const std::vector<ShotData>& shots, const std::vector<Parameter>& parameters,
                       const Options& options, double max_time_s, int budget, int stage,
                       int sims_before, std::chrono::steady_clock::time_point t0,
                       const ProgressCallback& progress, std::vector<IterationRecord>* records,
                       const StageHooks& hooks) {
  StageOutcome out;
  out.parameters = parameters;
  auto gauge_loss = make_loss(options.gauge_loss, options.loss_scale);
  auto dic_loss = make_loss(options.dic_loss, options.loss_scale);
  // Runs reserved for the secant check of the derived envelope quantities (at most three, 4 runs
  // each).
  // With several shots every probe point costs one run per shot.
  const int runs_per_point = static_cast<int>(shots.size());
  const int secant_reserve =
      options.derived_secant_check_sd > 0.0 && has_free_envelope(parameters)
          ? std::min(12 * runs_per_point,
                     std::max(0, budget - runs_per_point * (1 + 2 * count_free(parameters))))
          : 0;
  detail::Problem problem(shots, parameters, options, max_time_s, budget - secant_reserve,
                          gauge_loss.get(), dic_loss.get());
  out.num_residuals = problem.num_residuals();
  auto finish = [&](Termination t, const std::string& msg) {
    out.termination = t;
    out.message = msg;
    out.simulations = problem.simulations();
    out.failed = problem.failed_simulations();
    return out;
  };
  if (problem.num_residuals() == 0) {
    return finish(Termination::invalid_start, "no measured data inside the compared windows");
  }
  if (problem.num_residuals() < problem.num_free()) {
    return finish(Termination::invalid_start, "fewer residuals than free parameters");
  }
  std::vector<double> z = problem.start_internal();
  if (!problem.evaluate(z.data(), false)) {
    const Termination t = problem.budget_hit()    ? Termination::budget_exhausted
                          : problem.interrupted() ? Termination::interrupted
                                                  : Termination::invalid_start;
    return finish(t, "at the start point: " + problem.error());
  }
  out.initial_cost = problem.cost(problem.residuals());
  const Eigen::VectorXd start_u = problem.unweighted(problem.residuals());
  const std::string scan_note = scan_thresholds(&problem, options, &z);
  if (problem.interrupted())
    return finish(Termination::interrupted, "interrupted during the threshold scan");

  ceres::Problem::Options popt;
  popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(popt);
  const int n = problem.num_free();
  cp.AddParameterBlock(z.data(), n);
  for (int j = 0; j < n; ++j) {
    const Parameter& q = problem.parameters()[problem.free_indices()[j]];
    if (std::isfinite(q.internal_lower()))
      cp.SetParameterLowerBound(z.data(), j, q.internal_lower());
    if (std::isfinite(q.internal_upper()))
      cp.SetParameterUpperBound(z.data(), j, q.internal_upper());
  }
  std::vector<std::unique_ptr<SliceCost>> costs;
  for (const auto& b : problem.blocks()) {
    for (int start = b.offset; start < b.offset + b.count; start += b.group) {
      costs.push_back(std::make_unique<SliceCost>(&problem, start, b.group));
      cp.AddResidualBlock(costs.back().get(), const_cast<ceres::LossFunction*>(b.loss), z.data());
    }
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.num_threads = 1;  // parallelism is in the forward runs
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.update_state_every_iteration = true;
  // Ceres runs a projected line search with gradients at every trial point of a bounded
  // problem; each gradient would cost a full finite-difference Jacobian here.
  so.max_num_line_search_step_size_iterations = 0;
  Callback cb(problem, z, stage, sims_before, t0, options, progress, records);
  so.callbacks.push_back(&cb);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &cp, &summary);

  // Best point so far: Ceres's iterate, or a lower-cost point evaluated on the way.
  std::vector<double> zf = z;
  if (problem.has_best() && problem.best_cost() < summary.final_cost) zf = problem.best_z();
  out.parameters = problem.parameters_at(zf.data());

  Termination t = Termination::failed;
  std::string msg = summary.message;
  if (problem.interrupted() || (options.interrupt && options.interrupt->load())) {
    t = Termination::interrupted;
    msg = "interrupted; best result so far kept";
  } else if (problem.budget_hit()) {
    t = Termination::budget_exhausted;
    msg = problem.error() + "; best result so far kept";
  } else if (summary.termination_type == ceres::CONVERGENCE) {
    t = Termination::converged;
  } else if (summary.termination_type == ceres::NO_CONVERGENCE) {
    t = Termination::iteration_limit;
  } else {
    t = Termination::failed;
    if (!problem.error().empty()) msg += " (" + problem.error() + ")";
  }

  // Uncertainty and block report at the result; the Jacobian there is usually cached.
  std::vector<Eigen::VectorXd> steps;
  Eigen::MatrixXd hessian;
  std::vector<double> zu;    // about which the secant check probes
  std::vector<double> zcov;  // where the covariance's Jacobian was computed
  if (problem.evaluate(zf.data(), true)) {
    const EnvelopeExtras extras =
        hooks.envelope_at ? hooks.envelope_at(problem, zf.data()) : EnvelopeExtras{};
    out.uncertainty = detail::compute_uncertainty(problem, zf.data(), options, &steps, &hessian,
                                                  nullptr, &extras);
    zu = zf;
    zcov = zf;
  } else if (const std::vector<double> zj = problem.restore_jacobian_point(); !zj.empty()) {
    // No Jacobian at the result within the budget: the last iterate that has one.
    const EnvelopeExtras extras =
        hooks.envelope_at ? hooks.envelope_at(problem, zf.data()) : EnvelopeExtras{};
    out.uncertainty = detail::compute_uncertainty(problem, zj.data(), options, &steps, &hessian,
                                                  zf.data(), &extras);
    zu = zf;  // the secant check about the result
    zcov = zj;
    out.uncertainty.message +=
        " (at the last iterate with a Jacobian, not the final point: " + problem.error() + ")";
    problem.evaluate(zf.data(), false);
  } else {
    out.uncertainty.message = "uncertainty not computed: " + problem.error();
    problem.evaluate(zf.data(), false);
  }
  if (!zu.empty() && secant_reserve > 0) {
    problem.add_budget(secant_reserve);
    secant_check(&problem, zu, steps, hessian, options, &out.uncertainty);
  }
  problem.evaluate(zf.data(), false);  // cached
  out.final_cost = problem.cost(problem.residuals());
  const Eigen::VectorXd final_u = problem.unweighted(problem.residuals());
  for (const auto& b : problem.blocks()) {
    BlockReport br;
    br.name = b.name;
    br.residuals = b.count;
    br.noise_sd = b.noise_sd;
    br.weight = b.weight;
    br.rms_start = rms(start_u, b.offset, b.count);
    br.rms_final = rms(final_u, b.offset, b.count);
    out.blocks.push_back(br);
  }
  if (hooks.at_result) hooks.at_result(problem, zf, zcov);
  return finish(t, scan_note + msg);
}

}  // namespace detail

namespace {

bool is_elastic_or_placement(const std::string& name) {
  static const std::set<std::string> names = {"kn_factor",   "ks_factor", "youngs_modulus",
                                              "time_offset", "offset_x",  "offset_y",
                                              "pixel_scale"};
  return names.count(name) > 0;
}

}  // namespace

bool Options::validate(std::string* error) const {
  auto fail = [&](const std::string& what) {
    *error = what;
    return false;
  };
  if (max_simulations < 1) return fail("Options::max_simulations must be at least 1");
  if (max_iterations < 1) return fail("Options::max_iterations must be at least 1");
  if (num_threads < 1) return fail("Options::num_threads must be at least 1");
  if (!(loss_scale > 0.0)) return fail("Options::loss_scale must be positive");
  if (!(min_relative_singular_value >= 0.0 && min_relative_singular_value < 1.0)) {
    return fail("Options::min_relative_singular_value must lie in [0, 1)");
  }
  if (!(max_identifiable_sd > 0.0)) return fail("Options::max_identifiable_sd must be positive");
  if (!(component_threshold > 0.0 && component_threshold < 1.0)) {
    return fail("Options::component_threshold must lie in (0, 1)");
  }
  if (threshold_scan_points < 0) return fail("Options::threshold_scan_points must not be negative");
  if (!(envelope_min_relative_singular_value >= 0.0 &&
        envelope_min_relative_singular_value < 1.0)) {
    return fail("Options::envelope_min_relative_singular_value must lie in [0, 1)");
  }
  if (consistency_segments < 1) return fail("Options::consistency_segments must be at least 1");
  if (!(consistency_p_value > 0.0 && consistency_p_value < 1.0)) {
    return fail("Options::consistency_p_value must lie in (0, 1)");
  }
  return true;
}

const char* termination_name(Termination termination) {
  switch (termination) {
    case Termination::converged:
      return "converged";
    case Termination::iteration_limit:
      return "iteration_limit";
    case Termination::budget_exhausted:
      return "budget_exhausted";
    case Termination::interrupted:
      return "interrupted";
    case Termination::invalid_start:
      return "invalid_start";
    case Termination::failed:
      return "failed";
  }
  return "unknown";
}

Summary calibrate(const ForwardModel& model, const Measurements& measurements,
                  const std::vector<Parameter>& parameters, const Options& options,
                  const ProgressCallback& progress) {
  const auto t0 = Clock::now();
  Summary s;
  s.start = parameters;
  s.parameters = parameters;
  auto done = [&](Termination t, const std::string& msg) {
    s.termination = t;
    s.message = msg;
    s.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return s;
  };
  for (const auto& p : parameters) {
    if (p.free) s.free_names.push_back(p.name);
  }
  std::string why;
  if (!options.validate(&why)) return done(Termination::invalid_start, "invalid options: " + why);
  if (!detail::check_start(parameters, &why)) return done(Termination::invalid_start, why);
  for (const auto& g : measurements.gauges) {
    if (!(g.noise_sd > 0.0) || g.time_s.size() != g.value.size()) {
      return done(Termination::invalid_start,
                  "gauge series " + g.name + " needs matching time/value and a positive noise");
    }
  }
  for (const auto& d : measurements.dic) {
    if (!(d.noise_sd_px > 0.0) || !(d.pixel_size_m > 0.0)) {
      return done(Termination::invalid_start, "DIC data need a positive noise and pixel size");
    }
  }

  std::vector<std::vector<Parameter>> stages;
  double stage1_end = std::numeric_limits<double>::infinity();
  if (options.staged) {
    std::vector<Parameter> first = parameters;
    int n1 = 0, n = 0;
    for (auto& p : first) {
      n += p.free ? 1 : 0;
      if (p.free && !is_elastic_or_placement(p.name)) p.free = false;
      n1 += p.free ? 1 : 0;
    }
    if (n1 > 0 && n1 < n) {
      stage1_end = options.pre_fracture_end_s;
      if (!(stage1_end > 0.0)) {
        const ForwardResult r = model.run(simulation_values_of(parameters));
        ++s.simulations;
        const auto tf = r.ok() ? r.shot->first_fracture_time_s() : std::nullopt;
        if (!tf) {
          return done(Termination::invalid_start,
                      r.ok() ? "staged fit: the forward model reports no fracture time; give "
                               "Options::pre_fracture_end_s"
                             : "staged fit: the start run failed: " + r.message);
        }
        stage1_end = *tf;
      }
      stages.push_back(first);
    }
  }
  stages.push_back(parameters);

  detail::StageOutcome last;
  std::vector<Parameter> current = parameters;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    std::vector<Parameter> p = stages[k];
    for (auto& q : p) q.value = find_parameter(current, q.name)->value;
    const bool final_stage = k + 1 == stages.size();
    const double t_end = final_stage ? std::numeric_limits<double>::infinity() : stage1_end;
    last = detail::run_stage({detail::whole_problem_shot(model, measurements, p)}, p, options,
                             t_end, options.max_simulations - s.simulations,
                             static_cast<int>(k) + 1, s.simulations, t0, progress, &s.iterations);
    s.simulations += last.simulations;
    s.failed_simulations += last.failed;
    for (const auto& q : last.parameters) find_parameter(current, q.name)->value = q.value;
    if (k == 0) s.initial_cost = last.initial_cost;
    const bool go_on = last.termination == Termination::converged ||
                       last.termination == Termination::iteration_limit;
    if (!final_stage && !go_on) break;
  }
  s.parameters = current;
  s.final_cost = last.final_cost;
  s.num_residuals = last.num_residuals;
  s.uncertainty = last.uncertainty;
  s.blocks = last.blocks;
  std::string msg = last.message;
  if (stages.size() > 1) {
    std::ostringstream m;
    m << "staged: elastic and placement first on data before " << stage1_end * 1e6 << " us; "
      << msg;
    msg = m.str();
  }
  return done(last.termination, msg);
}

}  // namespace kolsky::calibrate
