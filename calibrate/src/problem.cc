#include "problem.h"

#include <ceres/loss_function.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <sstream>

namespace kolsky::calibrate::detail {
namespace {

double value_or(const std::vector<Parameter>& p, const std::string& name, double fallback) {
  const Parameter* q = find_parameter(p, name);
  return q ? q->value : fallback;
}

}  // namespace

double as_measured(const SimulatedShot& shot, const GaugeSeries& series, double t) {
  const double d = series.incident_overlap_s;
  const double value = shot.gauge(series.channel, t);
  if (!(d > 0.0)) return value;
  switch (series.channel) {
    case GaugeChannel::incident:
      return value + shot.gauge(GaugeChannel::reflected, t - d);
    case GaugeChannel::reflected:
      return value + shot.gauge(GaugeChannel::incident, t + d);
    case GaugeChannel::transmitted:
    case GaugeChannel::stress:  // not corrected (docs/calibration.md)
      break;
  }
  return value;
}

Placement placement_of(const std::vector<Parameter>& p, const DicSeries& dic) {
  Placement out;
  out.offset_x = value_or(p, "offset_x", 0.0);
  out.offset_y = value_or(p, "offset_y", 0.0);
  out.pixel_m = dic.pixel_size_m * value_or(p, "pixel_scale", 1.0);
  out.time_offset = value_or(p, "time_offset", 0.0);
  return out;
}

ShotData whole_problem_shot(const ForwardModel& model, const Measurements& data,
                            const std::vector<Parameter>& parameters) {
  ShotData shot;
  shot.model = &model;
  shot.data = &data;
  for (int i = 0; i < static_cast<int>(parameters.size()); ++i) {
    shot.parameters.push_back(i);
    shot.local_names.push_back(parameters[i].name);
  }
  return shot;
}

Problem::Problem(const ForwardModel& model, const Measurements& measurements,
                 std::vector<Parameter> parameters, const Options& options, double max_time_s,
                 int simulation_budget, const ceres::LossFunction* gauge_loss,
                 const ceres::LossFunction* dic_loss)
    : Problem(std::vector<ShotData>{whole_problem_shot(model, measurements, parameters)},
              std::move(parameters), options, max_time_s, simulation_budget, gauge_loss, dic_loss) {
}

Problem::Problem(std::vector<ShotData> shots, std::vector<Parameter> parameters,
                 const Options& options, double max_time_s, int simulation_budget,
                 const ceres::LossFunction* gauge_loss, const ceres::LossFunction* dic_loss)
    : shots_(std::move(shots)),
      parameters_(std::move(parameters)),
      options_(options),
      budget_(simulation_budget) {
  for (int i = 0; i < static_cast<int>(parameters_.size()); ++i) {
    if (parameters_[i].free) free_.push_back(i);
  }
  rows_.resize(shots_.size());
  row_offset_.push_back(0);
  for (int s = 0; s < num_shots(); ++s) {
    const ShotData& shot = shots_[s];
    for (std::size_t k = 0; k < shot.parameters.size(); ++k) {
      if (parameters_[shot.parameters[k]].role == Role::simulation) {
        rows_[s].sim_params.push_back(shot.parameters[k]);
        rows_[s].sim_names.push_back(shot.local_names[k]);
      }
    }
    add_shot_blocks(s, max_time_s, gauge_loss, dic_loss);
    row_offset_.push_back(num_residuals_);
  }
  // Balancing: every block's expected share of the cost is N_total / B.
  if (options_.balance_blocks && !blocks_.empty()) {
    const double per_block = static_cast<double>(num_residuals_) / blocks_.size();
    for (auto& b : blocks_) b.weight = std::sqrt(per_block / b.count);
  }
}

void Problem::add_shot_blocks(int s, double max_time_s, const ceres::LossFunction* gauge_loss,
                              const ceres::LossFunction* dic_loss) {
  const Measurements& data = *shots_[s].data;
  ShotRows& rows = rows_[s];
  const std::string prefix = shots_[s].name.empty() ? "" : shots_[s].name + "/";
  // Gauge blocks: samples inside the window and before max_time_s.
  for (int g = 0; g < static_cast<int>(data.gauges.size()); ++g) {
    const GaugeSeries& series = data.gauges[g];
    GaugeRows gr;
    gr.series = g;
    for (int k = 0; k < static_cast<int>(series.time_s.size()); ++k) {
      const double t = series.time_s[k];
      if (t >= series.window_start_s && t <= series.window_end_s && t <= max_time_s) {
        gr.samples.push_back(k);
      }
    }
    if (gr.samples.empty()) continue;
    BlockLayout b;
    b.name = prefix + series.name;
    b.shot = s;
    b.offset = num_residuals_;
    b.count = static_cast<int>(gr.samples.size());
    b.group = b.count;
    b.noise_sd = series.noise_sd;
    b.loss = gauge_loss;
    num_residuals_ += b.count;
    rows.gauge_blocks.push_back(static_cast<int>(blocks_.size()));
    blocks_.push_back(b);
    rows.gauge_rows.push_back(std::move(gr));
  }
  // DIC block: valid points of frames before max_time_s (at the start time offset).
  if (!data.dic.empty()) {
    const DicSeries& d = data.dic.front();
    const double t_off = placement_of(local_parameters(s, parameters_), d).time_offset;
    for (int f = 0; f < static_cast<int>(d.frame_time_s.size()); ++f) {
      if (d.frame_time_s[f] + t_off > max_time_s) continue;
      for (int q = 0; q < static_cast<int>(d.x_px.size()); ++q) {
        if (d.valid(f, q) == 0) continue;
        rows.dic_rows.frame.push_back(f);
        rows.dic_rows.point.push_back(q);
      }
    }
    if (!rows.dic_rows.frame.empty()) {
      BlockLayout b;
      b.name = prefix + "dic";
      b.shot = s;
      b.offset = num_residuals_;
      b.count = 2 * static_cast<int>(rows.dic_rows.frame.size());
      b.group = 2;
      b.noise_sd = d.noise_sd_px;
      b.dic = true;
      b.loss = dic_loss;
      num_residuals_ += b.count;
      rows.dic_block = static_cast<int>(blocks_.size());
      blocks_.push_back(b);
    }
  }
}

std::vector<Parameter> Problem::local_parameters(int s, const std::vector<Parameter>& p) const {
  std::vector<Parameter> out;
  const ShotData& shot = shots_[s];
  out.reserve(shot.parameters.size());
  for (std::size_t k = 0; k < shot.parameters.size(); ++k) {
    out.push_back(p[shot.parameters[k]]);
    out.back().name = shot.local_names[k];
  }
  return out;
}

void Problem::adopt_runs(const Problem& other) {
  for (const auto& [key, result] : other.cache_) {
    if (shot_of(key) >= 0 && !cache_.count(key)) cache_[key] = result;
  }
}

int Problem::shot_of(const Key& key) const {
  for (int s = 0; s < num_shots(); ++s) {
    if (shots_[s].name == key.first && rows_[s].sim_params.size() == key.second.size()) return s;
  }
  return -1;
}

std::vector<double> Problem::start_internal() const {
  std::vector<double> z;
  for (int i : free_) z.push_back(parameters_[i].to_internal(parameters_[i].value));
  return z;
}

std::vector<Parameter> Problem::parameters_at(const double* z) const {
  std::vector<Parameter> p = parameters_;
  for (int j = 0; j < num_free(); ++j) p[free_[j]].value = p[free_[j]].from_internal(z[j]);
  return p;
}

Problem::Key Problem::key_of(int s, const std::vector<Parameter>& p) const {
  Key key;
  key.first = shots_[s].name;
  for (int i : rows_[s].sim_params) key.second.push_back(p[i].value);
  return key;
}

ParameterValues Problem::values_of_key(int s, const Key& key) const {
  ParameterValues v;
  for (std::size_t i = 0; i < key.second.size(); ++i) v[rows_[s].sim_names[i]] = key.second[i];
  return v;
}

bool Problem::run_all(const std::vector<Key>& keys) {
  std::vector<Key> todo;
  for (const Key& k : keys) {
    if (!cache_.count(k) && std::find(todo.begin(), todo.end(), k) == todo.end()) {
      todo.push_back(k);
    }
  }
  if (todo.empty()) return true;              // all cached: nothing is evicted either
  if (cache_.size() > 64u * shots_.size()) {  // runs of earlier iterations are not reused
    // Except the runs of the last Jacobian's point and of the best point: the uncertainty may be
    // computed at either, and the Eq. (5) envelope check reads that run's fracture record.
    std::vector<Key> keep = keys;
    for (int s = 0; s < num_shots(); ++s) {
      if (!z_j_.empty()) keep.push_back(key_of(s, parameters_at(z_j_.data())));
      if (!best_z_.empty()) keep.push_back(key_of(s, parameters_at(best_z_.data())));
    }
    // Several shots: also the finite-difference runs of the last Jacobian, which the analysis
    // of subsets and the experiment design reuse (the single-shot fit keeps what it always
    // kept, so that its run counts stay as they were).
    if (num_shots() > 1) keep.insert(keep.end(), j_keys_.begin(), j_keys_.end());
    for (auto it = cache_.begin(); it != cache_.end();) {
      it = std::find(keep.begin(), keep.end(), it->first) == keep.end() ? cache_.erase(it)
                                                                        : std::next(it);
    }
  }
  if (options_.interrupt && options_.interrupt->load()) {
    interrupted_ = true;
    error_ = "interrupted";
    return false;
  }
  if (simulations_ + static_cast<int>(todo.size()) > budget_) {
    budget_hit_ = true;
    std::ostringstream msg;
    msg << "simulation budget reached: " << simulations_ << " used, " << todo.size()
        << " more needed, budget " << budget_;
    error_ = msg.str();
    return false;
  }
  const int n = static_cast<int>(todo.size());
  std::vector<ForwardResult> results(n);
  std::vector<ParameterValues> values(n);
  std::vector<const ForwardModel*> models(n);
  for (int i = 0; i < n; ++i) {
    const int s = shot_of(todo[i]);
    values[i] = values_of_key(s, todo[i]);
    models[i] = shots_[s].model;
  }
  const int threads = std::max(1, std::min(options_.num_threads, n));
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < n; ++i) {
    try {
      results[i] = models[i]->run(values[i]);
    } catch (const std::exception& e) {
      results[i] = ForwardResult{ForwardStatus::failed, e.what(), nullptr};
    } catch (...) {
      results[i] = ForwardResult{ForwardStatus::failed, "unknown exception", nullptr};
    }
  }
  simulations_ += n;
  for (int i = 0; i < n; ++i) {
    if (!results[i].ok()) {
      ++failed_;
      if (results[i].message.empty()) results[i].message = "forward run failed";
    }
    cache_[todo[i]] = std::move(results[i]);
  }
  return true;
}

std::vector<double> Problem::restore_jacobian_point() {
  if (!z_j_.empty()) {
    r_ = r_j_;
    z_r_ = z_j_;
  }
  return z_j_;
}

void Problem::mark_failed(const Key& key) {
  ForwardResult& fr = cache_.at(key);
  if (fr.status == ForwardStatus::failed) return;
  fr.status = ForwardStatus::failed;
  fr.message = "the run gave non-finite values";
  ++failed_;
}

bool Problem::residuals_for(int s, const SimulatedShot& shot, const std::vector<Parameter>& p,
                            Eigen::VectorXd* r) const {
  const Measurements& data = *shots_[s].data;
  const ShotRows& rows = rows_[s];
  r->resize(row_count(s));
  int row = 0;
  for (std::size_t b = 0; b < rows.gauge_rows.size(); ++b) {
    const GaugeSeries& series = data.gauges[rows.gauge_rows[b].series];
    const double scale = blocks_[rows.gauge_blocks[b]].weight / series.noise_sd;
    for (int k : rows.gauge_rows[b].samples) {
      (*r)(row++) = scale * (as_measured(shot, series, series.time_s[k]) - series.value[k]);
    }
  }
  if (rows.dic_block >= 0) {
    const DicSeries& d = data.dic.front();
    const BlockLayout& b = blocks_[rows.dic_block];
    const double scale = b.weight / d.noise_sd_px;
    const Placement pl = placement_of(local_parameters(s, p), d);
    for (std::size_t i = 0; i < rows.dic_rows.frame.size(); ++i) {
      const int f = rows.dic_rows.frame[i];
      const int q = rows.dic_rows.point[i];
      const double x = pl.offset_x + (d.x_px[q] - d.centre_px.x) * pl.pixel_m;
      const double y = pl.offset_y - (d.y_px[q] - d.centre_px.y) * pl.pixel_m;
      double ux = 0.0, uy = 0.0;
      shot.displacement(x, y, d.frame_time_s[f] + pl.time_offset, &ux, &uy);
      (*r)(row++) = scale * (ux / pl.pixel_m - d.u_px(f, q));
      (*r)(row++) = scale * (-uy / pl.pixel_m - d.v_px(f, q));
    }
  }
  return r->allFinite();
}

double Problem::cost(const Eigen::VectorXd& r) const {
  double c = 0.0;
  for (const auto& b : blocks_) {
    for (int start = b.offset; start < b.offset + b.count; start += b.group) {
      const double s = r.segment(start, b.group).squaredNorm();
      if (b.loss) {
        double rho[3];
        b.loss->Evaluate(s, rho);
        c += 0.5 * rho[0];
      } else {
        c += 0.5 * s;
      }
    }
  }
  return c;
}

Eigen::VectorXd Problem::unweighted(const Eigen::VectorXd& r) const {
  Eigen::VectorXd u = r;
  for (const auto& b : blocks_) u.segment(b.offset, b.count) /= b.weight;
  return u;
}

const SimulatedShot* Problem::shot_at(const double* z) const { return shot_at(0, z); }

const SimulatedShot* Problem::shot_at(int s, const double* z) const {
  const auto it = cache_.find(key_of(s, parameters_at(z)));
  return it != cache_.end() && it->second.ok() ? it->second.shot.get() : nullptr;
}

bool Problem::runs_cached_at(const double* z) const {
  for (int s = 0; s < num_shots(); ++s) {
    if (!shot_at(s, z)) return false;
  }
  return true;
}

std::optional<FractureRecord> Problem::fracture_record_at(const double* z) const {
  std::optional<FractureRecord> merged;
  for (int s = 0; s < num_shots(); ++s) {
    const SimulatedShot* shot = shot_at(s, z);
    const auto record = shot ? shot->fracture_record() : std::nullopt;
    if (!record) return std::nullopt;
    if (!merged) {
      merged = record;
      continue;
    }
    merged->tension += record->tension;
    merged->shear += record->shear;
    for (auto [mine, theirs] : {std::pair{&merged->first_tension_s, &record->first_tension_s},
                                std::pair{&merged->first_shear_s, &record->first_shear_s}}) {
      if (*theirs && (!*mine || **theirs < **mine)) *mine = *theirs;
    }
    merged->shear_pressures_Pa.insert(merged->shear_pressures_Pa.end(),
                                      record->shear_pressures_Pa.begin(),
                                      record->shear_pressures_Pa.end());
    if (!(merged->envelope_pressure_scale_Pa > 0.0)) {
      merged->envelope_pressure_scale_Pa = record->envelope_pressure_scale_Pa;
      merged->envelope_stress_scale_Pa = record->envelope_stress_scale_Pa;
    }
  }
  return merged;
}

bool Problem::prefetch(const std::vector<std::vector<double>>& points) {
  std::vector<Key> keys;
  for (const auto& z : points) {
    const std::vector<Parameter> p = parameters_at(z.data());
    for (int s = 0; s < num_shots(); ++s) keys.push_back(key_of(s, p));
  }
  return run_all(keys);
}

bool Problem::evaluate(const double* z, bool jacobian) {
  const int n = num_free();
  const int shots = num_shots();
  const std::vector<double> zv(z, z + n);
  if (zv == z_r_ && (!jacobian || zv == z_j_)) return true;
  if (zv == z_j_) {  // the Jacobian's point, evaluated again after a trial step
    r_ = r_j_;
    z_r_ = zv;
    return true;
  }
  const std::vector<Parameter> base = parameters_at(z);
  std::vector<Key> base_keys(shots);
  for (int s = 0; s < shots; ++s) base_keys[s] = key_of(s, base);

  // Which shots see each free parameter, and whether through their simulation.
  auto sees = [&](int s, int j, bool* simulation) {
    const auto& list = shots_[s].parameters;
    if (std::find(list.begin(), list.end(), free_[j]) == list.end()) return false;
    *simulation = parameters_[free_[j]].role == Role::simulation;
    return true;
  };
  // Perturbed points per free parameter: internal coordinates of the two sides (or one), and
  // the runs of each shot there.
  struct Column {
    double z_lo = 0.0, z_hi = 0.0;  // difference between these two points
    bool lo_is_base = false, hi_is_base = false;
    std::vector<Key> key_lo, key_hi;  // per shot
  };
  std::vector<Column> cols;
  std::vector<Key> keys = base_keys;
  if (jacobian) {
    cols.resize(n);
    for (int j = 0; j < n; ++j) {
      const Parameter& q = parameters_[free_[j]];
      const double h = q.fd_step;
      const double lo_bound = q.internal_lower(), hi_bound = q.internal_upper();
      Column& c = cols[j];
      const bool up_ok = z[j] + h <= hi_bound;
      const bool down_ok = z[j] - h >= lo_bound;
      if (options_.central_differences && up_ok && down_ok) {
        c.z_lo = z[j] - h;
        c.z_hi = z[j] + h;
      } else if (up_ok) {
        c.z_lo = z[j];
        c.z_hi = z[j] + h;
        c.lo_is_base = true;
      } else {
        c.z_lo = z[j] - h;
        c.z_hi = z[j];
        c.hi_is_base = true;
      }
      std::vector<double> zz = zv;
      zz[j] = c.z_lo;
      const std::vector<Parameter> p_lo = parameters_at(zz.data());
      zz[j] = c.z_hi;
      const std::vector<Parameter> p_hi = parameters_at(zz.data());
      for (int s = 0; s < shots; ++s) {
        c.key_lo.push_back(key_of(s, p_lo));
        c.key_hi.push_back(key_of(s, p_hi));
        bool simulation = false;
        if (!sees(s, j, &simulation) || !simulation) continue;
        if (!c.lo_is_base) keys.push_back(c.key_lo[s]);
        if (!c.hi_is_base) keys.push_back(c.key_hi[s]);
      }
    }
  }
  if (!run_all(keys)) return false;
  Eigen::VectorXd r(num_residuals_);
  for (int s = 0; s < shots; ++s) {
    const ForwardResult& b = cached(base_keys[s]);
    if (!b.ok()) {
      error_ = "forward run failed: " + name_prefix(s) + b.message;
      return false;
    }
    Eigen::VectorXd rs;
    if (!residuals_for(s, *b.shot, base, &rs)) {
      mark_failed(base_keys[s]);
      error_ = "forward run failed: " + name_prefix(s) + cached(base_keys[s]).message;
      return false;
    }
    r.segment(row_offset(s), row_count(s)) = rs;
  }
  r_ = r;
  z_r_ = zv;
  const double c0 = cost(r_);
  if (best_z_.empty() || c0 < best_cost_) {
    best_z_ = zv;
    best_cost_ = c0;
  }
  if (!jacobian) return true;

  j_.setZero(num_residuals_, n);
  for (int j = 0; j < n; ++j) {
    Column& c = cols[j];
    std::vector<int> seen;  // shots whose rows depend on parameter j
    for (int s = 0; s < shots; ++s) {
      bool simulation = false;
      if (sees(s, j, &simulation)) seen.push_back(s);
    }
    const Key* failed_key = nullptr;
    // The rows of every shot that sees j at one side; false when a run there failed.
    auto side = [&](double zj, const std::vector<Key>& key, bool is_base,
                    std::vector<Eigen::VectorXd>* out) {
      out->assign(seen.size(), Eigen::VectorXd());
      if (is_base) {
        for (std::size_t i = 0; i < seen.size(); ++i)
          (*out)[i] = r_.segment(row_offset(seen[i]), row_count(seen[i]));
        return true;
      }
      std::vector<double> zz = zv;
      zz[j] = zj;
      const std::vector<Parameter> p = parameters_at(zz.data());
      for (std::size_t i = 0; i < seen.size(); ++i) {
        const int s = seen[i];
        const ForwardResult& fr = cached(key[s]);
        if (!fr.ok()) {
          failed_key = &key[s];
          return false;
        }
        if (!residuals_for(s, *fr.shot, p, &(*out)[i])) {
          mark_failed(key[s]);
          failed_key = &key[s];
          return false;
        }
      }
      return true;
    };
    std::vector<Eigen::VectorXd> r_lo, r_hi;
    bool lo = side(c.z_lo, c.key_lo, c.lo_is_base, &r_lo);
    const Key* lo_failed = failed_key;
    bool hi = side(c.z_hi, c.key_hi, c.hi_is_base, &r_hi);
    // A failed side of a central difference falls back to the one-sided difference.
    if (lo && !hi && !c.lo_is_base) {
      side(z[j], c.key_hi, true, &r_hi);
      c.z_hi = z[j];
      hi = true;
    } else if (hi && !lo && !c.hi_is_base) {
      side(z[j], c.key_lo, true, &r_lo);
      c.z_lo = z[j];
      lo = true;
    }
    if (!lo || !hi) {
      const Parameter& q = parameters_[free_[j]];
      std::ostringstream msg;
      msg << "forward runs failed on both sides of the finite difference in " << q.name << " at "
          << q.from_internal(z[j]) << " " << q.unit << ": "
          << cached(*(lo ? failed_key : lo_failed)).message;
      error_ = msg.str();
      return false;
    }
    for (std::size_t i = 0; i < seen.size(); ++i) {
      j_.block(row_offset(seen[i]), j, row_count(seen[i]), 1) =
          (r_hi[i] - r_lo[i]) / (c.z_hi - c.z_lo);
    }
  }
  z_j_ = zv;
  r_j_ = r_;
  j_keys_ = keys;
  return true;
}

std::string Problem::name_prefix(int s) const {
  return shots_[s].name.empty() ? std::string() : "shot " + shots_[s].name + ": ";
}

}  // namespace kolsky::calibrate::detail
