// Several shots of one material (multi_shot.h, docs/calibration.md "Several shots").
#include "kolsky/calibrate/multi_shot.h"

#include <ceres/loss_function.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "kolsky/data/error.h"
#include "problem.h"
#include "stage.h"
#include "uncertainty.h"

namespace kolsky::calibrate {
namespace detail {
namespace {

using Clock = std::chrono::steady_clock;

double median_of(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

// The ShotData of each shot over `parameters` (expanded): the shared ones under their own
// names, its own NAME@SHOT as NAME; another shot's per-shot parameters it does not see.
std::vector<ShotData> shot_views(const std::vector<std::string>& names,
                                 const std::vector<const ForwardModel*>& models,
                                 const std::vector<const Measurements*>& data,
                                 const std::vector<Parameter>& parameters) {
  std::vector<ShotData> out;
  for (std::size_t s = 0; s < names.size(); ++s) {
    ShotData v;
    v.name = names[s];
    v.model = models[s];
    v.data = data[s];
    for (int i = 0; i < static_cast<int>(parameters.size()); ++i) {
      const auto [base, shot] = split_per_shot_name(parameters[i].name);
      if (!shot.empty() && shot != names[s]) continue;
      v.parameters.push_back(i);
      v.local_names.push_back(base);
    }
    out.push_back(std::move(v));
  }
  return out;
}

// The parameters a subset of shots sees (shared, and the per-shot ones of its shots), in the
// order of `parameters`.
std::vector<Parameter> parameters_for(const std::vector<Parameter>& parameters,
                                      const std::vector<std::string>& shots) {
  std::vector<Parameter> out;
  for (const auto& p : parameters) {
    const std::string shot = split_per_shot_name(p.name).second;
    if (shot.empty() || std::find(shots.begin(), shots.end(), shot) != shots.end()) {
      out.push_back(p);
    }
  }
  return out;
}

// Internal coordinates of the joint fit's free parameters by name (at one point).
using InternalPoint = std::map<std::string, double>;
InternalPoint internal_point(const Problem& problem, const std::vector<double>& z) {
  InternalPoint out;
  for (int j = 0; j < problem.num_free(); ++j)
    out[problem.parameters()[problem.free_indices()[j]].name] = z[j];
  return out;
}

// The free parameters' internal coordinates: the joint fit's own where it has them (so that
// the forward runs' parameter values are the joint runs' to the bit, and their cache serves),
// else from the value.
std::vector<double> internal_of(const std::vector<Parameter>& parameters,
                                const InternalPoint& joint) {
  std::vector<double> z;
  for (const auto& p : parameters) {
    if (!p.free) continue;
    const auto it = joint.find(p.name);
    z.push_back(it != joint.end() ? it->second : p.to_internal(p.value));
  }
  return z;
}

// Each shot's median shear-break pressure at z, ascending (shots without shear breaks left out).
EnvelopeExtras shot_break_pressures(const Problem& problem, const double* z) {
  EnvelopeExtras extras;
  if (problem.num_shots() < 2) return extras;
  for (int s = 0; s < problem.num_shots(); ++s) {
    const SimulatedShot* shot = problem.shot_at(s, z);
    const auto record = shot ? shot->fracture_record() : std::nullopt;
    if (!record || record->shear_pressures_Pa.empty()) continue;
    extras.pressures_Pa.emplace_back(problem.shots()[s].name,
                                     median_of(record->shear_pressures_Pa));
  }
  std::sort(extras.pressures_Pa.begin(), extras.pressures_Pa.end(),
            [](const auto& a, const auto& b) { return a.second < b.second; });
  return extras;
}

// Runs left of the budget, for the analyses after the fit.
struct Budget {
  int total = 0;
  int used = 0;
  int left() const { return std::max(0, total - used); }
};

// The uncertainty of a problem over `views` and `parameters` (values: the covariance point,
// `result` the values at the result) with the joint problem's runs; its own runs count in
// `budget`.
struct Assessed {
  bool ok = false;
  std::string message;
  Uncertainty uncertainty;
  std::vector<std::string> free_names;
};
Assessed assess(const Problem& joint, std::vector<ShotData> views,
                const std::vector<Parameter>& at_cov, const std::vector<Parameter>& at_result,
                const InternalPoint& z_cov, const InternalPoint& z_result, const Options& options,
                Budget* budget, const std::vector<const Problem*>& extra_runs = {}) {
  Assessed out;
  auto gauge_loss = make_loss(options.gauge_loss, options.loss_scale);
  auto dic_loss = make_loss(options.dic_loss, options.loss_scale);
  Problem sub(std::move(views), at_cov, options, std::numeric_limits<double>::infinity(),
              budget->left(), gauge_loss.get(), dic_loss.get());
  sub.adopt_runs(joint);
  for (const Problem* p : extra_runs) sub.adopt_runs(*p);
  for (const auto& p : at_cov) {
    if (p.free) out.free_names.push_back(p.name);
  }
  if (sub.num_free() == 0 || sub.num_residuals() == 0) {
    out.message = "no free parameter or no data";
    return out;
  }
  const std::vector<double> z = internal_of(at_cov, z_cov), zr = internal_of(at_result, z_result);
  // The result's runs first (cached), then the Jacobian at the covariance point.
  const bool ok = sub.evaluate(zr.data(), false) && sub.evaluate(z.data(), true);
  budget->used += sub.simulations();
  if (!ok) {
    out.message = "not computed: " + sub.error();
    return out;
  }
  const EnvelopeExtras extras = shot_break_pressures(sub, zr.data());
  out.uncertainty =
      compute_uncertainty(sub, z.data(), options, nullptr, nullptr, zr.data(), &extras);
  out.ok = true;
  return out;
}

SubsetAnalysis subset_analysis(const Problem& joint, const std::string& label,
                               const std::vector<std::string>& names,
                               const std::vector<Parameter>& at_cov,
                               const std::vector<Parameter>& at_result, const InternalPoint& z_cov,
                               const InternalPoint& z_result, const Options& options,
                               Budget* budget) {
  SubsetAnalysis a;
  a.label = label;
  a.shots = names;
  const std::vector<Parameter> pc = parameters_for(at_cov, names);
  const std::vector<Parameter> pr = parameters_for(at_result, names);
  std::vector<const ForwardModel*> models;
  std::vector<const Measurements*> data;
  for (const auto& n : names) {
    for (const auto& v : joint.shots()) {
      if (v.name != n) continue;
      models.push_back(v.model);
      data.push_back(v.data);
    }
  }
  Assessed r =
      assess(joint, shot_views(names, models, data, pc), pc, pr, z_cov, z_result, options, budget);
  a.free_names = r.free_names;
  a.computed = r.ok;
  a.message = r.ok ? r.uncertainty.message : r.message;
  if (!r.ok) return a;
  a.singular_values = r.uncertainty.singular_values;
  a.sd = r.uncertainty.sd;
  a.unidentified = r.uncertainty.unidentified;
  a.derived = r.uncertainty.derived;
  return a;
}

// The target's sd in an uncertainty: a free parameter's, or a derived quantity's (NaN when not
// determined); `found` false when the name is neither.
double target_sd(const Uncertainty& u, const std::vector<std::string>& free_names,
                 const std::string& target, bool* found) {
  *found = true;
  for (std::size_t j = 0; j < free_names.size() && j < u.sd.size(); ++j) {
    if (free_names[j] == target) return u.sd[j];
  }
  for (const auto& d : u.derived) {
    if (d.name == target) return d.determined ? d.sd : NAN;
  }
  *found = false;
  return NAN;
}

// Fills the layout's values with the simulation `shot` as it would be measured (gauges through
// the incident-bar superposition, DIC through the placement of `local`).
void simulate_measurements(const SimulatedShot& shot, const std::vector<Parameter>& local,
                           Measurements* m) {
  for (auto& g : m->gauges) {
    g.value.resize(g.time_s.size());
    for (std::size_t k = 0; k < g.time_s.size(); ++k)
      g.value[k] = as_measured(shot, g, g.time_s[k]);
  }
  for (auto& d : m->dic) {
    const Placement pl = placement_of(local, d);
    const auto frames = static_cast<Eigen::Index>(d.frame_time_s.size());
    const auto points = static_cast<Eigen::Index>(d.x_px.size());
    d.u_px.resize(frames, points);
    d.v_px.resize(frames, points);
    if (d.valid.rows() != frames || d.valid.cols() != points) d.valid.setOnes(frames, points);
    for (Eigen::Index f = 0; f < frames; ++f) {
      for (Eigen::Index q = 0; q < points; ++q) {
        const double x = pl.offset_x + (d.x_px[q] - d.centre_px.x) * pl.pixel_m;
        const double y = pl.offset_y - (d.y_px[q] - d.centre_px.y) * pl.pixel_m;
        double ux = 0.0, uy = 0.0;
        shot.displacement(x, y, d.frame_time_s[f] + pl.time_offset, &ux, &uy);
        d.u_px(f, q) = ux / pl.pixel_m;
        d.v_px(f, q) = -uy / pl.pixel_m;
      }
    }
  }
}

// Experiment design (MultiShotOptions::candidates): each candidate is simulated at the
// covariance point of the joint fit, its measurements taken as that simulation (noise-free:
// the expected data if the estimate were the truth, with the layout's noise levels), and the
// joint problem with it added is assessed as a fit would be; the predicted sd are that
// problem's. The candidates' start runs go in one parallel batch.
DesignSummary design(const Problem& joint, const std::vector<std::string>& per_shot_bases,
                     const std::vector<Parameter>& shared_start,
                     const std::vector<Parameter>& at_cov, const std::vector<Parameter>& at_result,
                     const InternalPoint& z_cov, const InternalPoint& z_result,
                     const Uncertainty& current, const std::vector<std::string>& free_names,
                     const MultiShotOptions& options, Budget* budget) {
  DesignSummary out;
  out.target = options.design_target;
  bool found = false;
  out.current_sd = target_sd(current, free_names, options.design_target, &found);
  const Options& fo = options.fit;
  // The candidates' own per-shot parameters: copies of the shared list's per-shot bases.
  auto with_candidate = [&](const std::vector<Parameter>& p, const std::string& name) {
    std::vector<Parameter> out_p = p;
    for (const auto& base : per_shot_bases) {
      const Parameter* q = find_parameter(shared_start, base);
      if (!q) continue;
      Parameter c = *q;
      c.name = per_shot_name(base, name);
      out_p.push_back(c);
    }
    return out_p;
  };
  std::vector<std::unique_ptr<Measurements>> data;  // the candidates' simulated measurements
  std::vector<std::string> names;
  std::vector<const ForwardModel*> models;
  std::vector<const Measurements*> data_ptrs;
  std::vector<Parameter> all_cov = at_cov;  // with every candidate's per-shot parameters
  for (const auto& c : options.candidates) {
    data.push_back(std::make_unique<Measurements>(c.layout));
    names.push_back(c.name);
    models.push_back(c.model);
    data_ptrs.push_back(data.back().get());
    all_cov = with_candidate(all_cov, c.name);
  }
  auto gauge_loss = make_loss(fo.gauge_loss, fo.loss_scale);
  auto dic_loss = make_loss(fo.dic_loss, fo.loss_scale);
  // The candidates alone, for their runs at the estimate: one batch.
  Problem runs(shot_views(names, models, data_ptrs, all_cov), all_cov, fo,
               std::numeric_limits<double>::infinity(), budget->left(), gauge_loss.get(),
               dic_loss.get());
  const std::vector<double> z_all = internal_of(all_cov, z_cov);
  const bool ran = runs.prefetch({z_all});
  budget->used += runs.simulations();
  out.simulations += runs.simulations();
  for (std::size_t i = 0; i < options.candidates.size(); ++i) {
    const DesignCandidate& c = options.candidates[i];
    DesignRank rank;
    rank.candidate = c.name;
    const SimulatedShot* shot = ran ? runs.shot_at(static_cast<int>(i), z_all.data()) : nullptr;
    if (!shot) {
      rank.message =
          ran ? "the candidate's run at the estimate failed" : "not run: " + runs.error();
      out.ranking.push_back(rank);
      continue;
    }
    if (const auto record = shot->fracture_record();
        record && !record->shear_pressures_Pa.empty()) {
      const auto [lo, hi] =
          std::minmax_element(record->shear_pressures_Pa.begin(), record->shear_pressures_Pa.end());
      rank.pressure_min_Pa = *lo;
      rank.pressure_max_Pa = *hi;
    }
    simulate_measurements(*shot, runs.local_parameters(static_cast<int>(i), all_cov),
                          data[i].get());
    // The joint shots with this candidate.
    std::vector<std::string> ext_names;
    std::vector<const ForwardModel*> ext_models;
    std::vector<const Measurements*> ext_data;
    for (const auto& v : joint.shots()) {
      ext_names.push_back(v.name);
      ext_models.push_back(v.model);
      ext_data.push_back(v.data);
    }
    ext_names.push_back(c.name);
    ext_models.push_back(c.model);
    ext_data.push_back(data[i].get());
    const std::vector<Parameter> pc = with_candidate(at_cov, c.name);
    const std::vector<Parameter> pr = with_candidate(at_result, c.name);
    const int before = budget->used;
    Assessed a = assess(joint, shot_views(ext_names, ext_models, ext_data, pc), pc, pr, z_cov,
                        z_result, fo, budget, {&runs});
    out.simulations += budget->used - before;
    if (!a.ok) {
      rank.message = a.message;
      out.ranking.push_back(rank);
      continue;
    }
    rank.ok = true;
    rank.free_names = a.free_names;
    rank.sd = a.uncertainty.sd;
    rank.derived = a.uncertainty.derived;
    bool has = false;
    rank.target_sd = target_sd(a.uncertainty, a.free_names, options.design_target, &has);
    rank.message = has ? a.uncertainty.message : "the target is not among the candidate's results";
    out.ranking.push_back(rank);
  }
  std::stable_sort(out.ranking.begin(), out.ranking.end(),
                   [](const DesignRank& a, const DesignRank& b) {
                     const double x = std::isfinite(a.target_sd) ? a.target_sd : INFINITY;
                     const double y = std::isfinite(b.target_sd) ? b.target_sd : INFINITY;
                     return x < y;
                   });
  out.computed = true;
  std::ostringstream msg;
  msg << options.candidates.size() << " candidate(s) assessed with " << out.simulations
      << " simulations; predicted sd of " << options.design_target
      << " from the Jacobian of each candidate simulated at the estimate";
  if (!found) msg << " (the target is not determined by the shots fitted)";
  out.message = msg.str();
  return out;
}

bool valid_shot_name(const std::string& name) {
  return !name.empty() && name.find_first_of("@,/") == std::string::npos;
}

}  // namespace
}  // namespace detail

std::string per_shot_name(const std::string& parameter, const std::string& shot) {
  return parameter + "@" + shot;
}

std::pair<std::string, std::string> split_per_shot_name(const std::string& name) {
  const auto at = name.find('@');
  if (at == std::string::npos) return {name, ""};
  return {name.substr(0, at), name.substr(at + 1)};
}

bool MultiShotOptions::validate(std::string* error) const {
  if (!fit.validate(error)) return false;
  if (fit.staged) {
    *error = "MultiShotOptions: a staged fit is not supported with several shots";
    return false;
  }
  if (analysis_simulations < 0) {
    *error = "MultiShotOptions::analysis_simulations must not be negative";
    return false;
  }
  std::set<std::string> seen;
  for (const auto& n : per_shot) {
    if (n.empty() || n.find('@') != std::string::npos || !seen.insert(n).second) {
      *error = "MultiShotOptions::per_shot: '" + n + "' is empty, holds '@' or is given twice";
      return false;
    }
  }
  std::set<std::string> cand;
  for (const auto& c : candidates) {
    if (!detail::valid_shot_name(c.name) || !cand.insert(c.name).second || !c.model) {
      *error = "MultiShotOptions::candidates: '" + c.name +
               "' needs a unique name without '@', ',' or '/' and a model";
      return false;
    }
  }
  if (!candidates.empty() && design_target.empty()) {
    *error = "MultiShotOptions::design_target: name the constant whose sd the design reduces";
    return false;
  }
  return true;
}

std::vector<Parameter> expand_per_shot(const std::vector<Parameter>& parameters,
                                       const std::vector<std::string>& shot_names,
                                       const std::vector<std::string>& per_shot) {
  std::vector<Parameter> out;
  for (const auto& p : parameters) {
    if (std::find(per_shot.begin(), per_shot.end(), p.name) == per_shot.end()) out.push_back(p);
  }
  for (const auto& name : per_shot) {
    const Parameter* p = find_parameter(parameters, name);
    if (!p) {
      throw data::InputError("--per-shot: '" + name +
                             "' is not a parameter of these shots (fit it, or give its start)");
    }
    for (const auto& s : shot_names) {
      Parameter q = *p;
      q.name = per_shot_name(name, s);
      out.push_back(q);
    }
  }
  return out;
}

MultiShotSummary calibrate_shots(const std::vector<ShotInput>& shots,
                                 const std::vector<Parameter>& parameters,
                                 const MultiShotOptions& options,
                                 const ProgressCallback& progress) {
  const auto t0 = detail::Clock::now();
  MultiShotSummary out;
  auto done = [&](Termination t, const std::string& msg) {
    out.termination = t;
    out.message = msg;
    out.joint.termination = t;
    out.joint.message = msg;
    out.joint.wall_time_s = std::chrono::duration<double>(detail::Clock::now() - t0).count();
    return out;
  };
  for (const auto& s : shots) out.shot_names.push_back(s.name);
  std::string why;
  if (!options.validate(&why)) return done(Termination::invalid_start, "invalid options: " + why);
  if (shots.empty()) return done(Termination::invalid_start, "no shot");
  std::set<std::string> names;
  for (const auto& s : shots) {
    if (!detail::valid_shot_name(s.name) || !names.insert(s.name).second) {
      return done(Termination::invalid_start,
                  "shot name '" + s.name + "' is empty, holds '@', ',' or '/', or is given twice");
    }
    if (!s.model) return done(Termination::invalid_start, "shot " + s.name + " has no model");
    for (const auto& g : s.measurements.gauges) {
      if (!(g.noise_sd > 0.0) || g.time_s.size() != g.value.size()) {
        return done(Termination::invalid_start, "shot " + s.name + ": gauge series " + g.name +
                                                    " needs matching time/value and a positive "
                                                    "noise");
      }
    }
    for (const auto& d : s.measurements.dic) {
      if (!(d.noise_sd_px > 0.0) || !(d.pixel_size_m > 0.0)) {
        return done(Termination::invalid_start,
                    "shot " + s.name + ": DIC data need a positive noise and pixel size");
      }
    }
    if (s.measurements.gauges.empty() && s.measurements.dic.empty()) {
      return done(Termination::invalid_start, "shot " + s.name + " has neither pulses nor DIC");
    }
  }
  for (const auto& c : options.candidates) {
    if (names.count(c.name)) {
      return done(Termination::invalid_start,
                  "design candidate '" + c.name + "' has the name of a shot");
    }
  }
  std::vector<Parameter> expanded;
  try {
    expanded = expand_per_shot(parameters, out.shot_names, options.per_shot);
  } catch (const data::InputError& e) {
    return done(Termination::invalid_start, e.what());
  }
  for (const auto& p : expanded) {
    const std::string shot = split_per_shot_name(p.name).second;
    if (!shot.empty() && !names.count(shot)) {
      return done(Termination::invalid_start,
                  "parameter " + p.name + " names shot '" + shot + "', which is not given");
    }
  }
  out.joint.start = expanded;
  out.joint.parameters = expanded;
  for (const auto& p : expanded) {
    if (p.free) out.joint.free_names.push_back(p.name);
  }
  if (!detail::check_start(expanded, &why)) return done(Termination::invalid_start, why);

  std::vector<const ForwardModel*> models;
  std::vector<const Measurements*> data;
  for (const auto& s : shots) {
    models.push_back(s.model);
    data.push_back(&s.measurements);
  }
  const std::vector<detail::ShotData> views =
      detail::shot_views(out.shot_names, models, data, expanded);

  detail::Budget budget;
  budget.total = options.fit.max_simulations + options.analysis_simulations;
  detail::StageHooks hooks;
  hooks.envelope_at = detail::shot_break_pressures;
  // Everything after the fit needs the fit's runs: per-shot figures, subsets and the design.
  std::vector<Parameter> at_result;
  hooks.at_result = [&](detail::Problem& problem, const std::vector<double>& zf,
                        const std::vector<double>& zcov) {
    budget.used = problem.simulations();
    at_result = problem.parameters_at(zf.data());
    std::vector<double> all_pressures;
    for (int s = 0; s < problem.num_shots(); ++s) {
      ShotFit fit;
      fit.name = problem.shots()[s].name;
      const SimulatedShot* shot = problem.shot_at(s, zf.data());
      if (const auto record = shot ? shot->fracture_record() : std::nullopt) {
        fit.tensile_breaks = record->tension;
        fit.shear_breaks = record->shear;
        const auto& p = record->shear_pressures_Pa;
        if (!p.empty()) {
          fit.shear_pressure_min_Pa = *std::min_element(p.begin(), p.end());
          fit.shear_pressure_max_Pa = *std::max_element(p.begin(), p.end());
          fit.shear_pressure_median_Pa = detail::median_of(p);
          all_pressures.insert(all_pressures.end(), p.begin(), p.end());
        }
      }
      out.shots.push_back(fit);
    }
    out.shear_breaks = static_cast<int>(all_pressures.size());
    if (!all_pressures.empty()) {
      out.shear_pressure_min_Pa = *std::min_element(all_pressures.begin(), all_pressures.end());
      out.shear_pressure_max_Pa = *std::max_element(all_pressures.begin(), all_pressures.end());
    }
    if (zcov.empty()) return;  // no Jacobian: nothing to analyse
    const std::vector<Parameter> at_cov = problem.parameters_at(zcov.data());
    const detail::InternalPoint z_cov = detail::internal_point(problem, zcov);
    const detail::InternalPoint z_result = detail::internal_point(problem, zf);
    if (options.subsets && problem.num_shots() > 1) {
      for (const auto& left_out : out.shot_names) {
        std::vector<std::string> rest;
        for (const auto& n : out.shot_names) {
          if (n != left_out) rest.push_back(n);
        }
        out.subsets.push_back(detail::subset_analysis(problem, "without " + left_out, rest, at_cov,
                                                      at_result, z_cov, z_result, options.fit,
                                                      &budget));
      }
      for (const auto& only : out.shot_names) {
        out.subsets.push_back(detail::subset_analysis(problem, "only " + only, {only}, at_cov,
                                                      at_result, z_cov, z_result, options.fit,
                                                      &budget));
      }
    }
    if (!options.candidates.empty()) {
      // The joint uncertainty is not yet in `out`: assess the joint problem itself (cached).
      detail::Budget none = budget;
      const detail::Assessed joint = detail::assess(problem, problem.shots(), at_cov, at_result,
                                                    z_cov, z_result, options.fit, &none);
      budget.used = none.used;
      out.design = detail::design(problem, options.per_shot, parameters, at_cov, at_result, z_cov,
                                  z_result, joint.uncertainty, joint.free_names, options, &budget);
    }
  };
  const detail::StageOutcome stage = detail::run_stage(
      views, expanded, options.fit, std::numeric_limits<double>::infinity(),
      options.fit.max_simulations, 1, 0, t0, progress, &out.joint.iterations, hooks);
  Summary& j = out.joint;
  j.parameters = stage.parameters;
  j.initial_cost = stage.initial_cost;
  j.final_cost = stage.final_cost;
  j.num_residuals = stage.num_residuals;
  j.simulations = std::max(stage.simulations, budget.used);
  j.failed_simulations = stage.failed;
  j.uncertainty = stage.uncertainty;
  j.blocks = stage.blocks;
  for (auto& fit : out.shots) {
    const std::string prefix = fit.name + "/";
    for (const auto& b : stage.blocks) {
      if (b.name.rfind(prefix, 0) != 0) continue;
      BlockReport r = b;
      r.name = b.name.substr(prefix.size());
      fit.blocks.push_back(r);
    }
  }
  std::ostringstream msg;
  msg << shots.size() << " shots; " << stage.message;
  if (!out.subsets.empty() || out.design.computed) {
    msg << "; analysis after the fit: " << j.simulations - stage.simulations << " simulations";
  }
  return done(stage.termination, msg.str());
}

}  // namespace kolsky::calibrate
