// `kolsky tradeoff`, the measurements (tradeoff.h; docs/tradeoff.md).
#include "kolsky/pipelines/tradeoff.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>

#include "kolsky/bar/bar_coupling.h"
#include "kolsky/data/error.h"
#include "kolsky/dic/correlate.h"
#include "kolsky/dic/speckle.h"
#include "kolsky/run/scenario_run.h"

namespace kolsky::pipelines {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return in ? a + " " + b + " " + c : std::string("unknown");
}

class Clock {
 public:
  Clock() : wall_(std::chrono::steady_clock::now()), cpu_(run::process_cpu_s()) {}
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_).count();
  }
  double cpu_s() const { return run::process_cpu_s() - cpu_; }

 private:
  std::chrono::steady_clock::time_point wall_;
  double cpu_;
};

std::string mm(double m) {
  std::ostringstream s;
  s << m * 1e3 << " mm";
  return s.str();
}

// The reflected and transmitted records at the gauges for face times t_k = k * interval,
// k = 0 .. n-1: the incident gauge with the incident wave removed, and the transmitted gauge.
void gauge_records(const data::BarSetup& bars, const bar::FaceWaves& faces, double interval_s,
                   int n, std::vector<double>* reflected, std::vector<double>* transmitted) {
  bar::FaceWaves only_reflected = faces;
  std::fill(only_reflected.incident.begin(), only_reflected.incident.end(), 0.0);
  const double delay_i = bars.incident.gauge_distance_m / bars.incident.wave_speed_m_s();
  const double delay_t = bars.transmitted.gauge_distance_m / bars.transmitted.wave_speed_m_s();
  std::vector<double> ti(static_cast<std::size_t>(n)), tt(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    ti[static_cast<std::size_t>(k)] = k * interval_s + delay_i;
    tt[static_cast<std::size_t>(k)] = k * interval_s + delay_t;
  }
  *reflected = bar::gauge_signals(bars, only_reflected, ti).incident_gauge;
  *transmitted = bar::gauge_signals(bars, faces, tt).transmitted_gauge;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double sum_squared_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return s;
}

ElementSizeRun run_element_size(const data::Scenario& base, double h_m, const TradeoffOptions& o,
                                const std::string& label) {
  ElementSizeRun row;
  row.element_size_m = h_m;
  const data::Scenario s = data::override_scenario(
      base, {{"mesh.max_element_size_mm", h_m * 1e3}, {"output.end_time_us", o.end_time_s * 1e6}});
  run::RunOptions opt;
  opt.output_times_s.emplace();  // no frames: only the bar records and the crack list are used
  opt.fracture = true;
  opt.face_contact = false;  // broken pairs only
  opt.num_threads = o.num_threads;
  opt.interrupt = o.interrupt;
  if (o.run_progress) {
    opt.progress_interval_steps = 200;
    opt.progress = [&](double t, double end) { o.run_progress(label, t, end); };
  }
  const run::ScenarioRun chain = run::run_scenario(s, opt);
  const solver::SimulationResult& r = chain.result;
  row.mesh_wall_s = chain.prepared.wall_s;
  row.blocks = chain.prepared.model.num_blocks;
  row.semi_springs = chain.prepared.model.num_springs();
  row.wall_s = chain.wall_s;
  row.cpu_s = chain.cpu_s;
  row.ok = r.ok();
  row.message = r.message;
  row.time_step_s = r.time_step_s;
  row.steps = r.steps;
  row.broken_springs = static_cast<int>(r.cracks.size());
  for (const auto& c : r.cracks) {
    if (c.mode == solver::FractureMode::tension) ++row.tension_breaks;
    if (c.mode == solver::FractureMode::shear) ++row.shear_breaks;
  }
  row.crack_initiation_s = r.cracks.empty() ? kNaN : r.cracks.front().time_s;
  if (row.ok) {
    const int n = static_cast<int>(std::floor(o.end_time_s / o.gauge_compare_interval_s)) + 1;
    gauge_records(s.bars, r.face_waves, o.gauge_compare_interval_s, n, &row.reflected_record,
                  &row.transmitted_record);
    row.peak_reflected_strain = max_abs(row.reflected_record);
    row.peak_transmitted_strain = max_abs(row.transmitted_record);
  }
  return row;
}

// A speckle pair with the exact field, as tradeoff.h describes.
struct SpecklePair {
  cv::Mat reference, deformed;
  dic::DisplacementField field;
};

SpecklePair speckle_pair(const TradeoffOptions& o) {
  dic::SpeckleOptions s;
  s.x_min_px = s.y_min_px = -32;
  s.x_max_px = s.y_max_px = o.dic_image_px + 32;
  s.spot_sigma_px = 1.2;
  s.spots_per_px2 = 0.12;
  s.background = 0.1;
  s.contrast = 0.8;
  s.seed = 7;
  const dic::SpecklePattern pattern(s);
  dic::RenderOptions r;
  r.width_px = r.height_px = o.dic_image_px;
  r.supersampling = 3;
  r.noise_std = o.dic_noise_fraction;
  r.bit_depth = o.dic_bit_depth;
  SpecklePair p;
  p.field = dic::fields::sum(
      dic::fields::translation(o.dic_translation_u_px, o.dic_translation_v_px),
      dic::fields::sinusoid(o.dic_sine_u_px, o.dic_sine_v_px, o.dic_wavelength_px, M_PI / 6));
  r.noise_seed = 11;
  p.reference = dic::render_speckle(pattern, r, {}, o.num_threads);
  r.noise_seed = 12;
  p.deformed = dic::render_speckle(pattern, r, p.field, o.num_threads);
  return p;
}

DicRun run_dic(const SpecklePair& pair, dic::Interpolation interpolation, int radius,
               const TradeoffOptions& o) {
  DicRun run;
  run.interpolation = interpolation;
  run.subset_radius_px = radius;
  run.spacing_px = o.dic_spacing_px;
  dic::Options d;
  d.subset_radius_px = radius;
  d.spacing_px = o.dic_spacing_px;
  d.interpolation = interpolation;
  d.num_threads = o.num_threads;
  const dic::Correlator correlator(pair.reference,
                                   dic::whole_frame_roi(o.dic_image_px, o.dic_image_px), d);
  const Clock clock;
  const dic::FrameResult result = correlator.correlate(pair.deformed);
  run.wall_s = clock.wall_s();
  run.cpu_s = clock.cpu_s();
  const auto& grid = correlator.grid();
  run.points = static_cast<int>(grid.size());
  run.valid_points = static_cast<int>(result.field.valid_count());
  double sum2 = 0.0;
  for (std::size_t k = 0; k < result.field.solution.size(); ++k) {
    const auto& sol = result.field.solution[k];
    if (!sol || sol->truncated_at_roi || sol->truncated_at_discontinuity) continue;
    const dic::Displacement exact = pair.field(grid.x_px[k], grid.y_px[k]);
    const double e2 = std::pow(sol->p.u - exact.u, 2) + std::pow(sol->p.v - exact.v, 2);
    sum2 += e2;
    run.max_error_px = std::max(run.max_error_px, std::sqrt(e2));
    ++run.compared_points;
  }
  run.rms_error_px = run.compared_points > 0 ? std::sqrt(sum2 / run.compared_points) : kNaN;
  run.points_per_s = run.wall_s > 0 ? run.valid_points / run.wall_s : kNaN;
  run.points_per_cpu_s = run.cpu_s > 0 ? run.valid_points / run.cpu_s : kNaN;
  return run;
}

}  // namespace

const char* tradeoff_termination_name(TradeoffTermination t) {
  switch (t) {
    case TradeoffTermination::success:
      return "success";
    case TradeoffTermination::partial:
      return "partial";
    case TradeoffTermination::failed:
      return "failed";
    case TradeoffTermination::interrupted:
      return "interrupted";
  }
  return "unknown";
}

TradeoffOptions TradeoffOptions::quick() {
  TradeoffOptions o;
  o.element_sizes_m = {4e-3, 3e-3, 2e-3};
  o.end_time_s = 80e-6;
  o.subset_radii_px = {10, 16};
  o.dic_image_px = 256;
  o.dic_spacing_px = 8;
  return o;
}

bool TradeoffOptions::validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    *error = m;
    return false;
  };
  if (element_sizes_m.size() < 2) return fail("at least two element sizes are needed");
  for (double h : element_sizes_m) {
    if (!(h > 0.0)) return fail("element sizes must be positive");
  }
  {
    auto sorted = element_sizes_m;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
      return fail("element sizes must be distinct");
  }
  if (!(end_time_s > 0.0)) return fail("the end time must be positive");
  if (!(gauge_compare_interval_s > 0.0) || gauge_compare_interval_s > end_time_s)
    return fail("the gauge comparison interval must be positive and below the end time");
  if (subset_radii_px.empty() || interpolations.empty())
    return fail("at least one subset radius and one interpolation are needed");
  for (int r : subset_radii_px) {
    if (r < 3 || 2 * r + 1 >= dic_image_px)
      return fail("subset radius " + std::to_string(r) + " px does not fit the " +
                  std::to_string(dic_image_px) + " px image (3 <= R < image / 2)");
  }
  if (dic_image_px < 32) return fail("the DIC image must be at least 32 px");
  if (dic_spacing_px < 1) return fail("the DIC spacing must be at least 1 px");
  if (!(dic_noise_fraction >= 0.0)) return fail("the DIC noise must not be negative");
  if (!(dic_wavelength_px > 0.0)) return fail("the DIC wavelength must be positive");
  if (num_threads < 1) return fail("--threads must be at least 1");
  return true;
}

TradeoffResult run_tradeoff(const data::Scenario& scenario, const TradeoffOptions& o) {
  std::string error;
  if (!o.validate(&error)) throw data::InputError("", 0, "tradeoff", error);
  auto say = [&](const std::string& line) {
    if (o.progress) o.progress(line);
  };
  TradeoffResult out;
  out.scenario_name = scenario.name;
  out.num_threads = o.num_threads;
  out.gauge_compare_interval_s = o.gauge_compare_interval_s;
  out.end_time_s = o.end_time_s;
  out.load_before = load_average();

  // (a) Element sizes, each with fracture on.
  const std::size_t ref = static_cast<std::size_t>(
      std::min_element(o.element_sizes_m.begin(), o.element_sizes_m.end()) -
      o.element_sizes_m.begin());
  auto interrupted = [&] { return o.interrupt && o.interrupt->load(); };
  auto stop = [&](const std::string& where) {
    out.termination = TradeoffTermination::interrupted;
    out.message = "interrupted " + where + " (" + std::to_string(out.solver.size()) +
                  " solver runs, " + std::to_string(out.dic.size()) + " DIC cases done)";
    out.load_after = load_average();
    return out;
  };
  for (std::size_t k = 0; k < o.element_sizes_m.size(); ++k) {
    if (interrupted()) return stop("before the element size " + mm(o.element_sizes_m[k]));
    const std::string label = "solver " + mm(o.element_sizes_m[k]) + " (" + std::to_string(k + 1) +
                              " of " + std::to_string(o.element_sizes_m.size()) + ")";
    say("solver: element size " + mm(o.element_sizes_m[k]) + " (" + std::to_string(k + 1) + " of " +
        std::to_string(o.element_sizes_m.size()) + ")");
    out.solver.push_back(run_element_size(scenario, o.element_sizes_m[k], o, label));
    if (interrupted() && !out.solver.back().ok) {
      out.solver.pop_back();  // stopped part way: not a measurement
      return stop("during the element size " + mm(o.element_sizes_m[k]));
    }
    const auto& r = out.solver.back();
    std::ostringstream line;
    line << "solver: " << mm(r.element_size_m) << ": " << r.blocks << " blocks, " << r.steps
         << " steps, " << r.wall_s << " s wall, " << r.cpu_s << " s CPU"
         << (r.ok ? "" : ", FAILED: " + r.message);
    say(line.str());
  }
  ElementSizeRun& reference = out.solver[ref];
  reference.reference = true;
  int failed = 0;
  for (auto& r : out.solver) {
    if (!r.ok) {
      ++failed;
      r.reflected_error = r.transmitted_error = r.gauge_error = kNaN;
      r.crack_initiation_difference_s = kNaN;
      continue;
    }
    if (!reference.ok) continue;
    const double n = static_cast<double>(r.reflected_record.size());
    const double sr = sum_squared_difference(r.reflected_record, reference.reflected_record);
    const double st = sum_squared_difference(r.transmitted_record, reference.transmitted_record);
    const double pr = reference.peak_reflected_strain, pt = reference.peak_transmitted_strain;
    r.reflected_error = pr > 0 ? std::sqrt(sr / n) / pr : kNaN;
    r.transmitted_error = pt > 0 ? std::sqrt(st / n) / pt : kNaN;
    const double peak = std::max(pr, pt);
    r.gauge_error = peak > 0 ? std::sqrt((sr + st) / (2 * n)) / peak : kNaN;
    r.crack_initiation_difference_s = r.crack_initiation_s - reference.crack_initiation_s;
  }

  // (b) DIC: subset radius x interpolation on one generated pair.
  say("dic: rendering the speckle pair (" + std::to_string(o.dic_image_px) + " px)");
  const SpecklePair pair = speckle_pair(o);
  for (const auto interpolation : o.interpolations) {
    for (int radius : o.subset_radii_px) {
      if (interrupted()) return stop("between DIC cases");
      out.dic.push_back(run_dic(pair, interpolation, radius, o));
      const auto& d = out.dic.back();
      std::ostringstream line;
      line << "dic: " << dic::interpolation_name(interpolation) << ", R = " << radius
           << " px: " << d.valid_points << " points, RMS error " << d.rms_error_px << " px, "
           << d.points_per_s << " points/s";
      say(line.str());
    }
  }
  out.load_after = load_average();
  if (!reference.ok) {
    out.termination = TradeoffTermination::failed;
    out.message =
        "the reference run (" + mm(reference.element_size_m) + ") failed: " + reference.message;
  } else if (failed > 0) {
    out.termination = TradeoffTermination::partial;
    out.message =
        std::to_string(failed) + " of " + std::to_string(out.solver.size()) + " solver runs failed";
  } else {
    out.termination = TradeoffTermination::success;
    out.message = std::to_string(out.solver.size()) + " element sizes and " +
                  std::to_string(out.dic.size()) + " DIC cases measured";
  }
  return out;
}

}  // namespace kolsky::pipelines
