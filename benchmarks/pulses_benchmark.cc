// Gauge analysis of a 1,000,000-sample record per channel with dispersion correction
// (issue 3). Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "kolsky/bar/bar_coupling.h"
#include "kolsky/bar/dispersion.h"
#include "kolsky/bar/pulse_analysis.h"

namespace {
using namespace kolsky;

data::BarSetup bars() {
  data::Bar b;
  b.diameter_m = 0.020;
  b.youngs_modulus_Pa = 200e9;
  b.poisson_ratio = 0.29;
  b.density_kg_m3 = 7850.0;
  data::BarSetup s{b, b};
  s.incident.gauge_distance_m = 0.6;
  s.transmitted.gauge_distance_m = 0.4;
  return s;
}

double trapezoid(double t) {
  const double rise = 20e-6, plateau = 150e-6, a = 5e-4, pi = 3.14159265358979323846;
  if (t <= 0.0) return 0.0;
  if (t < rise) return a * 0.5 * (1.0 - std::cos(pi * t / rise));
  if (t < rise + plateau) return a;
  const double u = t - rise - plateau;
  return u < rise ? a * 0.5 * (1.0 + std::cos(pi * u / rise)) : 0.0;
}

// A shot with a linear elastic specimen (3/4 transmission), 1e6 samples at 1 ns.
bar::GaugeStrains shot(std::size_t samples) {
  const auto b = bars();
  bar::FaceWaves w;
  w.dt_s = 0.05e-6;
  for (double t = 0.0; t < 400e-6; t += w.dt_s) {
    const double ei = trapezoid(t);
    w.incident.push_back(ei);
    w.transmitted.push_back(0.75 * ei);
    w.reflected.push_back(-0.25 * ei);
  }
  std::vector<double> times(samples);
  const double dt = 1e-9;
  for (std::size_t k = 0; k < samples; ++k) times[k] = -300e-6 + static_cast<double>(k) * dt;
  const auto g = bar::gauge_signals(b, w, times);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-6);
  bar::GaugeStrains out;
  out.start_s = times.front();
  out.dt_s = dt;
  for (std::size_t k = 0; k < samples; ++k) {
    out.incident.push_back(-g.incident_gauge[k] + noise(rng));
    out.transmitted.push_back(-g.transmitted_gauge[k] + noise(rng));
  }
  return out;
}

void BM_PulsesDispersion(benchmark::State& state) {
  const auto g = shot(static_cast<std::size_t>(state.range(0)));
  const auto b = bars();
  const auto spec = bar::cylinder_section(0.010, 0.005);
  bar::PulseOptions opt;
  opt.dispersion_correction = state.range(1) != 0;
  opt.dispersion_amplitude = state.range(1) == 2;  // 2: phase and amplitude (M1 factor)
  opt.num_threads = static_cast<int>(state.range(2));
  for (auto _ : state) {
    const auto r = bar::analyze_pulses(b, spec, g, opt);
    if (r.termination != bar::PulseTermination::success) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.summary.peak_stress_Pa);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_PulsesDispersion)
    ->Args({1000000, 1, 1})
    ->Args({1000000, 2, 1})
    ->Args({1000000, 1, 2})
    ->Args({1000000, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_DispersionTable(benchmark::State& state) {
  for (auto _ : state) {
    bar::DispersionTable t(0.29);
    benchmark::DoNotOptimize(t.phase_velocity_ratio(0.1));
  }
}
BENCHMARK(BM_DispersionTable)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
