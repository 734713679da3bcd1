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

Problem::Problem(const ForwardModel& model, const Measurements& measurements,
                 std::vector<Parameter> parameters, const Options& options, double max_time_s,
                 int simulation_budget, const ceres::LossFunction* gauge_loss,
                 const ceres::LossFunction* dic_loss)
    : model_(model),
      data_(measurements),
      parameters_(std::move(parameters)),
      options_(options),
      budget_(simulation_budget) {
  for (int i = 0; i < static_cast<int>(parameters_.size()); ++i) {
    if (parameters_[i].free) free_.push_back(i);
    if (parameters_[i].role == Role::simulation) sim_names_.push_back(parameters_[i].name);
  }
  // Gauge blocks: samples inside the window and before max_time_s.
  for (int g = 0; g < static_cast<int>(data_.gauges.size()); ++g) {
    const GaugeSeries& s = data_.gauges[g];
    GaugeRows rows;
    rows.series = g;
    for (int k = 0; k < static_cast<int>(s.time_s.size()); ++k) {
      const double t = s.time_s[k];
      if (t >= s.window_start_s && t <= s.window_end_s && t <= max_time_s) {
        rows.samples.push_back(k);
      }
    }
    if (rows.samples.empty()) continue;
    BlockLayout b;
    b.name = s.name;
    b.offset = num_residuals_;
    b.count = static_cast<int>(rows.samples.size());
    b.group = b.count;
    b.noise_sd = s.noise_sd;
    b.loss = gauge_loss;
    num_residuals_ += b.count;
    blocks_.push_back(b);
    gauge_rows_.push_back(std::move(rows));
  }
  // DIC block: valid points of frames before max_time_s (at the start time offset).
  if (!data_.dic.empty()) {
    const DicSeries& d = data_.dic.front();
    const double t_off = placement_of(parameters_, d).time_offset;
    for (int f = 0; f < static_cast<int>(d.frame_time_s.size()); ++f) {
      if (d.frame_time_s[f] + t_off > max_time_s) continue;
      for (int q = 0; q < static_cast<int>(d.x_px.size()); ++q) {
        if (d.valid(f, q) == 0) continue;
        dic_rows_.frame.push_back(f);
        dic_rows_.point.push_back(q);
      }
    }
    if (!dic_rows_.frame.empty()) {
      BlockLayout b;
      b.name = "dic";
      b.offset = num_residuals_;
      b.count = 2 * static_cast<int>(dic_rows_.frame.size());
      b.group = 2;
      b.noise_sd = d.noise_sd_px;
      b.dic = true;
      b.loss = dic_loss;
      num_residuals_ += b.count;
      blocks_.push_back(b);
    }
  }
  // Balancing: every block's expected share of the cost is N_total / B.
  if (options_.balance_blocks && !blocks_.empty()) {
    const double per_block = static_cast<double>(num_residuals_) / blocks_.size();
    for (auto& b : blocks_) b.weight = std::sqrt(per_block / b.count);
  }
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

Problem::Key Problem::key_of(const std::vector<Parameter>& p) const {
  Key key;
  for (const auto& q : p) {
    if (q.role == Role::simulation) key.push_back(q.value);
  }
  return key;
}

ParameterValues Problem::values_of_key(const Key& key) const {
  ParameterValues v;
  for (std::size_t i = 0; i < key.size(); ++i) v[sim_names_[i]] = key[i];
  return v;
}

bool Problem::run_all(const std::vector<Key>& keys) {
  std::vector<Key> todo;
  for (const Key& k : keys) {
    if (!cache_.count(k) && std::find(todo.begin(), todo.end(), k) == todo.end()) {
      todo.push_back(k);
    }
  }
  if (todo.empty()) return true;  // all cached: nothing is evicted either
  if (cache_.size() > 64) {       // runs of earlier iterations are not reused
    // Except the runs of the last Jacobian's point and of the best point: the uncertainty may be
    // computed at either, and the Eq. (5) envelope check reads that run's fracture record.
    std::vector<Key> keep = keys;
    if (!z_j_.empty()) keep.push_back(key_of(parameters_at(z_j_.data())));
    if (!best_z_.empty()) keep.push_back(key_of(parameters_at(best_z_.data())));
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
  for (int i = 0; i < n; ++i) values[i] = values_of_key(todo[i]);
  const int threads = std::max(1, std::min(options_.num_threads, n));
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < n; ++i) {
    try {
      results[i] = model_.run(values[i]);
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

bool Problem::residuals_for(const SimulatedShot& shot, const std::vector<Parameter>& p,
                            Eigen::VectorXd* r) const {
  r->resize(num_residuals_);
  int row = 0;
  for (std::size_t b = 0; b < gauge_rows_.size(); ++b) {
    const GaugeSeries& s = data_.gauges[gauge_rows_[b].series];
    const double scale = blocks_[b].weight / s.noise_sd;
    for (int k : gauge_rows_[b].samples) {
      (*r)(row++) = scale * (as_measured(shot, s, s.time_s[k]) - s.value[k]);
    }
  }
  if (!dic_rows_.frame.empty()) {
    const DicSeries& d = data_.dic.front();
    const BlockLayout& b = blocks_.back();
    const double scale = b.weight / d.noise_sd_px;
    const Placement pl = placement_of(p, d);
    for (std::size_t i = 0; i < dic_rows_.frame.size(); ++i) {
      const int f = dic_rows_.frame[i];
      const int q = dic_rows_.point[i];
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

const SimulatedShot* Problem::shot_at(const double* z) const {
  const auto it = cache_.find(key_of(parameters_at(z)));
  return it != cache_.end() && it->second.ok() ? it->second.shot.get() : nullptr;
}

bool Problem::prefetch(const std::vector<std::vector<double>>& points) {
  std::vector<Key> keys;
  for (const auto& z : points) keys.push_back(key_of(parameters_at(z.data())));
  return run_all(keys);
}

bool Problem::evaluate(const double* z, bool jacobian) {
  const int n = num_free();
  const std::vector<double> zv(z, z + n);
  if (zv == z_r_ && (!jacobian || zv == z_j_)) return true;
  if (zv == z_j_) {  // the Jacobian's point, evaluated again after a trial step
    r_ = r_j_;
    z_r_ = zv;
    return true;
  }
  const std::vector<Parameter> base = parameters_at(z);
  const Key base_key = key_of(base);

  // Perturbed points per free parameter: internal coordinates of the two sides (or one).
  struct Column {
    double z_lo = 0.0, z_hi = 0.0;  // difference between these two points
    bool lo_is_base = false, hi_is_base = false;
    Key key_lo, key_hi;
  };
  std::vector<Column> cols;
  std::vector<Key> keys = {base_key};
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
      c.key_lo = key_of(parameters_at(zz.data()));
      zz[j] = c.z_hi;
      c.key_hi = key_of(parameters_at(zz.data()));
      if (q.role == Role::simulation) {
        if (!c.lo_is_base) keys.push_back(c.key_lo);
        if (!c.hi_is_base) keys.push_back(c.key_hi);
      }
    }
  }
  if (!run_all(keys)) return false;
  const ForwardResult& b = cached(base_key);
  if (!b.ok()) {
    error_ = "forward run failed: " + b.message;
    return false;
  }
  Eigen::VectorXd r;
  if (!residuals_for(*b.shot, base, &r)) {
    mark_failed(base_key);
    error_ = "forward run failed: " + cached(base_key).message;
    return false;
  }
  r_ = r;
  z_r_ = zv;
  const double c0 = cost(r_);
  if (best_z_.empty() || c0 < best_cost_) {
    best_z_ = zv;
    best_cost_ = c0;
  }
  if (!jacobian) return true;

  j_.resize(num_residuals_, n);
  for (int j = 0; j < n; ++j) {
    Column& c = cols[j];
    auto side = [&](double zj, const Key& key, bool is_base, Eigen::VectorXd* out) {
      if (is_base) {
        *out = r_;
        return true;
      }
      const ForwardResult& fr = cached(key);
      if (!fr.ok()) return false;
      std::vector<double> zz = zv;
      zz[j] = zj;
      if (residuals_for(*fr.shot, parameters_at(zz.data()), out)) return true;
      mark_failed(key);
      return false;
    };
    Eigen::VectorXd r_lo, r_hi;
    bool lo = side(c.z_lo, c.key_lo, c.lo_is_base, &r_lo);
    bool hi = side(c.z_hi, c.key_hi, c.hi_is_base, &r_hi);
    // A failed side of a central difference falls back to the one-sided difference.
    if (lo && !hi && !c.lo_is_base) {
      r_hi = r_;
      c.z_hi = z[j];
      hi = true;
    } else if (hi && !lo && !c.hi_is_base) {
      r_lo = r_;
      c.z_lo = z[j];
      lo = true;
    }
    if (!lo || !hi) {
      const Parameter& q = parameters_[free_[j]];
      std::ostringstream msg;
      msg << "forward runs failed on both sides of the finite difference in " << q.name << " at "
          << q.from_internal(z[j]) << " " << q.unit << ": "
          << cached(lo ? c.key_hi : c.key_lo).message;
      error_ = msg.str();
      return false;
    }
    j_.col(j) = (r_hi - r_lo) / (c.z_hi - c.z_lo);
  }
  z_j_ = zv;
  r_j_ = r_;
  return true;
}

}  // namespace kolsky::calibrate::detail
