// Calibration cost (issue 7): the elastic twin experiment on a coarse CDEM scene (a 10 mm x
// 20 mm rectangle at 1.5 mm, about 230 blocks, 110 us), fitting the specimen modulus from a
// start 30 % off with gauges and DIC. Reports simulations used and wall time, for 1 and 2
// concurrent forward runs. The strength twin experiment (tests/calibrate/cdem_strength_test.cc):
// a 30 mm granite disc at 3 mm (206 blocks) broken by a 20 MPa pulse, 66 us, fitting the
// tensile strength from 25 % below (BM_StrengthTwin) and from 25 % above, with and without the
// threshold scan (BM_StrengthTwinFromAbove). The shear twin
// (tests/calibrate/cdem_shear_twin_test.cc): the same disc under 50 MPa with Eq. (4) shear
// breaking, tau0 and the tensile strength from 25 % below (BM_ShearTwin). Figures go to
// docs/performance.md.
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <random>
#include <string>

#include "disc_twin.h"  // tests/support: the twins' measurements, shared with the tests
#include "kolsky/calibrate/calibrator.h"
#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/calibrate/multi_shot.h"
#include "multi_shot_twins.h"

namespace {

using namespace kolsky;
using namespace kolsky::calibrate;

constexpr double kTrueModulus = 44.9e9;

data::Scenario scene() {
  data::Scenario s;
  data::Bar b;
  b.length_m = 2.0;
  b.diameter_m = 0.075;
  b.youngs_modulus_Pa = 210e9;
  b.poisson_ratio = 0.3;
  b.density_kg_m3 = 7800.0;
  b.gauge_distance_m = 0.5;
  s.bars = {b, b};
  s.specimen.outline.shape = data::OutlineShape::rectangle;
  s.specimen.outline.length_m = 0.01;
  s.specimen.outline.height_m = 0.02;
  s.specimen.thickness_m = 0.02;
  s.material.density_kg_m3 = 3310.0;
  s.material.youngs_modulus_Pa = kTrueModulus;
  s.material.poisson_ratio = 0.22;
  s.material.tensile_strength_Pa = 12.8e6;
  s.loading.shape = data::PulseShape::trapezoid;
  s.loading.peak_Pa = 20e6;
  s.loading.duration_s = 100e-6;
  s.loading.rise_s = 40e-6;
  s.mesh.max_element_size_m = 1.5e-3;
  s.output.end_time_s = 110e-6;
  return s;
}

struct Twin {
  std::shared_ptr<const CdemForwardModel> model;
  Measurements data;
  std::vector<Parameter> start;
};

const Twin& twin() {
  static const Twin t = [] {
    Twin w;
    const data::Scenario s = scene();
    CdemOptions copt;
    const CdemForwardModel probe(s, copt);
    copt.time_step_s = 0.9 * probe.stable_time_step_s({{"youngs_modulus", 1.6 * kTrueModulus}});
    w.model = std::make_shared<CdemForwardModel>(s, probe.mesh(), copt);
    const ForwardResult truth = w.model->run({{"youngs_modulus", kTrueModulus}});
    std::mt19937 rng(5);
    std::normal_distribution<double> gn(0.0, 1e-6), dn(0.0, 0.02);
    for (GaugeChannel c : {GaugeChannel::reflected, GaugeChannel::transmitted}) {
      GaugeSeries g;
      g.name = channel_name(c);
      g.channel = c;
      for (double time = -10e-6; time <= 110e-6; time += 0.5e-6) {
        g.time_s.push_back(time);
        g.value.push_back(truth.shot->gauge(c, time) + gn(rng));
      }
      g.window_end_s = 110e-6;
      g.noise_sd = baseline_noise_sd(g.time_s, g.value, 0.0);
      w.data.gauges.push_back(g);
    }
    DicSeries d;
    d.centre_px = s.camera.specimen_centre_px;
    d.pixel_size_m = s.camera.pixel_size_m;
    for (int i = 0; i < 5; ++i) {
      for (int j = 0; j < 9; ++j) {
        d.x_px.push_back(d.centre_px.x + (-4e-3 + 2e-3 * i) / d.pixel_size_m);
        d.y_px.push_back(d.centre_px.y - (-8e-3 + 2e-3 * j) / d.pixel_size_m);
      }
    }
    const int frames = 50, n = static_cast<int>(d.x_px.size());
    d.u_px.resize(frames, n);
    d.v_px.resize(frames, n);
    d.valid.setOnes(frames, n);
    for (int f = 0; f < frames; ++f) {
      d.frame_time_s.push_back(s.camera.frame_time_s(f));
      for (int q = 0; q < n; ++q) {
        double ux = 0, uy = 0;
        truth.shot->displacement((d.x_px[q] - d.centre_px.x) * d.pixel_size_m,
                                 -(d.y_px[q] - d.centre_px.y) * d.pixel_size_m, d.frame_time_s[f],
                                 &ux, &uy);
        d.u_px(f, q) = ux / d.pixel_size_m + dn(rng);
        d.v_px(f, q) = -uy / d.pixel_size_m + dn(rng);
      }
    }
    d.noise_sd_px = dic_noise_sd_px(d);
    w.data.dic.push_back(d);
    w.start = default_parameters(s);
    for (auto& q : w.start) q.free = q.name == "youngs_modulus";
    find_parameter(w.start, "youngs_modulus")->value = 1.3 * kTrueModulus;
    return w;
  }();
  return t;
}

Summary& last_summary() {
  static Summary s;
  return s;
}

// Calibrates `t` from its start with `opt`; counters: blocks, simulations, iterations, wall
// time, the relative error of `parameter` against `truth` (as `error_counter`). The summary is
// kept in last_summary().
void run_twin_with(benchmark::State& state, const Twin& t, const char* parameter, double truth,
                   const Options& opt, const char* error_counter) {
  Summary& s = last_summary();
  for (auto _ : state) {
    s = kolsky::calibrate::calibrate(*t.model, t.data, t.start, opt);
    benchmark::DoNotOptimize(s.final_cost);
  }
  const double value = find_parameter(s.parameters, parameter)->value;
  state.counters["blocks"] = static_cast<double>(t.model->mesh().triangles.size());
  state.counters["simulations"] = s.simulations;
  state.counters["iterations"] = static_cast<double>(s.iterations.size());
  state.counters["wall_s"] = s.wall_time_s;
  state.counters["s_per_sim"] = s.wall_time_s / s.simulations;
  state.counters[error_counter] = 100.0 * (value / truth - 1.0);
  state.counters["converged"] = s.converged() ? 1 : 0;
}

// The same on state.range(0) threads with a budget.
void run_twin(benchmark::State& state, const Twin& t, const char* parameter, double truth,
              int budget, const char* error_counter) {
  Options opt;
  opt.num_threads = static_cast<int>(state.range(0));
  opt.max_simulations = budget;
  run_twin_with(state, t, parameter, truth, opt, error_counter);
}

void BM_ElasticTwin(benchmark::State& state) {
  run_twin(state, twin(), "youngs_modulus", kTrueModulus, 60, "E_error_pct");
}
BENCHMARK(BM_ElasticTwin)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// One forward run of the same scene, for the cost per simulation.
void BM_ForwardRun(benchmark::State& state) {
  const Twin& t = twin();
  for (auto _ : state) {
    auto r = t.model->run({{"youngs_modulus", kTrueModulus}});
    benchmark::DoNotOptimize(r.shot);
  }
}
BENCHMARK(BM_ForwardRun)->Unit(benchmark::kMillisecond)->UseRealTime();

// The strength twin (same scene and data as tests/calibrate/cdem_strength_test.cc, seed 17).
constexpr double kTrueStrength = 12.8e6;
constexpr double kStrengthWindow = 66e-6;

data::Scenario disc_scene() {
  data::Scenario s = scene();
  s.specimen.outline.shape = data::OutlineShape::disc;
  s.specimen.outline.diameter_m = 0.03;
  s.specimen.thickness_m = 0.015;
  s.material.tensile_strength_Pa = kTrueStrength;
  s.material.strength = data::LinearPressureStrength{1e9, 0.0};
  s.mesh.max_element_size_m = 3e-3;
  s.output.end_time_s = kStrengthWindow;
  s.output.gauge_sample_interval_s = 1e-7;
  return s;
}

// A fracture twin of scene `s`: breaking on, one fixed step, truth run at the scene's constants,
// noisy gauges (1e-6) and DIC (0.02 px, 3 mm grid inside the disc, every 2 us) to `window`.
Twin make_fracture_twin(const data::Scenario& s, double window, unsigned seed) {
  Twin w;
  CdemOptions copt;
  copt.fracture = true;
  const CdemForwardModel probe(s, copt);
  copt.time_step_s = 0.9 * probe.stable_time_step_s({});
  w.model = std::make_shared<CdemForwardModel>(s, probe.mesh(), copt);
  const ForwardResult truth = w.model->run({});
  w.data = testing::disc_twin_data(s, *truth.shot, seed, window, 1e-6, 0.02);
  w.start = default_parameters(s);
  return w;
}

// The strength twin with its tensile strength free from `factor` times the truth.
Twin strength_twin_start(double factor) {
  static const Twin base = make_fracture_twin(disc_scene(), kStrengthWindow, 17);
  Twin w = base;
  for (auto& q : w.start) q.free = q.name == "tensile_strength";
  find_parameter(w.start, "tensile_strength")->value = factor * kTrueStrength;
  find_parameter(w.start, "tensile_strength")->lower = 1e6;
  find_parameter(w.start, "tensile_strength")->upper = 1e8;
  return w;
}

const Twin& strength_twin() {
  static const Twin t = strength_twin_start(0.75);
  return t;
}

void BM_StrengthTwin(benchmark::State& state) {
  run_twin(state, strength_twin(), "tensile_strength", kTrueStrength, 40, "ft_error_pct");
}
BENCHMARK(BM_StrengthTwin)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// The strength twin from 25 % above the truth: the threshold scan before Ceres
// (Options::threshold_scan_points, docs/calibration.md); Arg(0) of the second argument runs the
// plain fit without it, for comparison.
void BM_StrengthTwinFromAbove(benchmark::State& state) {
  Twin t = strength_twin_start(1.25);
  Options opt;
  opt.num_threads = static_cast<int>(state.range(0));
  opt.max_simulations = 40;
  opt.threshold_scan_points = static_cast<int>(state.range(1));
  run_twin_with(state, t, "tensile_strength", kTrueStrength, opt, "ft_error_pct");
}
BENCHMARK(BM_StrengthTwinFromAbove)
    ->Args({1, 3})
    ->Args({2, 3})
    ->Args({2, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// The shear twin (tests/calibrate/cdem_shear_twin_test.cc, seed 17): a 30 mm granite disc at
// 3 mm under a 50 MPa pulse, Eq. (4) tau0 = 30 MPa, alpha = 0.6, f_t = 12.8 MPa, G_I = 50 and
// G_II = 500 J/m^2, 62 us; tau0 and tensile_strength free from 25 % below, gauges and DIC.
constexpr double kTrueTau0 = 30e6;
constexpr double kShearWindow = 62e-6;

const Twin& shear_twin() {
  static const Twin t = [] {
    data::Scenario s = disc_scene();
    s.material.strength = data::LinearPressureStrength{kTrueTau0, 0.6};
    s.material.fracture_energy_I_J_m2 = 50.0;
    s.material.fracture_energy_II_J_m2 = 500.0;
    s.loading.peak_Pa = 50e6;
    s.output.end_time_s = kShearWindow;
    Twin w = make_fracture_twin(s, kShearWindow, 17);
    for (auto& q : w.start) q.free = q.name == "tensile_strength" || q.name == "tau0";
    for (const char* name : {"tensile_strength", "tau0"}) {
      Parameter* q = find_parameter(w.start, name);
      const double truth = name == std::string("tau0") ? kTrueTau0 : kTrueStrength;
      q->value = 0.75 * truth;
      q->lower = truth / 10.0;
      q->upper = truth * 10.0;
    }
    return w;
  }();
  return t;
}

void BM_ShearTwin(benchmark::State& state) {
  const Twin& t = shear_twin();
  Options opt;
  opt.num_threads = static_cast<int>(state.range(0));
  opt.max_simulations = 80;
  run_twin_with(state, t, "tau0", kTrueTau0, opt, "tau0_error_pct");
  state.counters["ft_error_pct"] =
      100.0 *
      (find_parameter(last_summary().parameters, "tensile_strength")->value / kTrueStrength - 1.0);
}
BENCHMARK(BM_ShearTwin)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// One forward run of the strength twin's scene, with breaking.
void BM_ForwardRunWithFracture(benchmark::State& state) {
  const Twin& t = strength_twin();
  for (auto _ : state) {
    auto r = t.model->run({{"tensile_strength", kTrueStrength}});
    benchmark::DoNotOptimize(r.shot);
  }
}
BENCHMARK(BM_ForwardRunWithFracture)->Unit(benchmark::kMillisecond)->UseRealTime();

// Forward runs timed: the wall time spent inside run() summed over every run (concurrent runs
// add up), so that its ratio to the fit's wall time times the threads is the share in runs.
class TimedModel : public ForwardModel {
 public:
  explicit TimedModel(const ForwardModel& inner) : inner_(inner) {}
  ForwardResult run(const ParameterValues& p) const override {
    const auto t0 = std::chrono::steady_clock::now();
    ForwardResult r = inner_.run(p);
    const auto ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    total_ns_ += ns;
    return r;
  }
  double total_s() const { return 1e-9 * static_cast<double>(total_ns_.load()); }

 private:
  const ForwardModel& inner_;
  mutable std::atomic<long long> total_ns_{0};
};

// The three-shot twin of tests/calibrate/multi_shot_test.cc (seed 17, issue 26): the shear
// twin's disc with Eq. (5) at 40, 50 and 60 MPa, a, b, k and f_t shared from 25 % off, a time
// offset per shot; the subsets' analysis from the fit's runs. Counters: simulations, and the
// share of the fit's thread time spent in forward runs (the part MPI ranks would spread).
void BM_ThreeShotTwin(benchmark::State& state) {
  constexpr double kLoads[] = {40e6, 50e6, 60e6};
  constexpr double kOffsets[] = {0.5e-6, -0.3e-6, 0.8e-6};
  std::vector<data::Scenario> scenes;
  std::vector<std::unique_ptr<CdemForwardModel>> models;
  std::vector<std::unique_ptr<TimedModel>> timed;
  std::vector<ShotInput> shots;
  for (std::size_t i = 0; i < std::size(kLoads); ++i) {
    scenes.push_back(testing::fracture_twin_scene(kLoads[i]));
    models.push_back(std::make_unique<CdemForwardModel>(testing::breaking_disc_model(scenes[i])));
    timed.push_back(std::make_unique<TimedModel>(*models[i]));
    const ForwardResult truth = models[i]->run({});
    ShotInput s;
    s.name = "disc-" + std::to_string(static_cast<int>(kLoads[i] / 1e6));
    s.model = timed[i].get();
    s.measurements = testing::offset_twin_data(scenes[i], *truth.shot, 17u + 101u * i, kOffsets[i]);
    shots.push_back(std::move(s));
  }
  const testing::TwinEnvelope env = testing::twin_envelope(scenes[0]);
  std::vector<Parameter> p = default_parameters(scenes[0]);
  for (auto& q : p) {
    q.free = q.name == "a" || q.name == "b" || q.name == "k" || q.name == "tensile_strength" ||
             q.name == "time_offset";
  }
  for (const char* name : {"a", "b"}) {
    find_parameter(p, name)->typical = 0.01;
    find_parameter(p, name)->fd_step = 0.2;
  }
  find_parameter(p, "a")->value = env.a + 0.25 * (env.a + env.b);
  find_parameter(p, "k")->value = env.k * 1.25;
  Parameter* ft = find_parameter(p, "tensile_strength");
  ft->value = 1.25 * testing::kTwinStrength;
  ft->lower = testing::kTwinStrength / 10.0;
  ft->upper = testing::kTwinStrength * 10.0;
  MultiShotOptions o;
  o.fit.num_threads = static_cast<int>(state.range(0));
  o.fit.max_simulations = 400;
  o.per_shot = {"time_offset"};
  MultiShotSummary m;
  for (auto _ : state) m = calibrate_shots(shots, p, o);
  double runs_s = 0.0;
  for (const auto& t : timed) runs_s += t->total_s();
  state.counters["simulations"] = m.joint.simulations;
  state.counters["wall_s"] = m.joint.wall_time_s;
  state.counters["forward_share"] = runs_s / (m.joint.wall_time_s * o.fit.num_threads);
  state.counters["ft_error_pct"] =
      100.0 *
      (find_parameter(m.joint.parameters, "tensile_strength")->value / testing::kTwinStrength -
       1.0);
}
BENCHMARK(BM_ThreeShotTwin)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
