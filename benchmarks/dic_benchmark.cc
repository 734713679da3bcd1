// DIC speed (issue 6): a 924 x 768 speckle pair, subset radius 15, spacing 5, whole-frame ROI,
// biquintic and bicubic on 2 threads; and error against time over subset radius and
// interpolation (the speed-accuracy trade-off). Figures go to docs/performance.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>

#include "kolsky/dic/correlate.h"
#include "kolsky/dic/speckle.h"

namespace {

using namespace kolsky::dic;

constexpr int kWidth = 924, kHeight = 768;

// CPU time of the whole process (all threads), s: with a loaded machine, CPU time per point is
// the figure that does not depend on what else runs.
double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Pair {
  cv::Mat reference, deformed;
  DisplacementField field;
};

// The benchmark's speckle (about 3 px spots) over the frame with margin, and its rendering:
// 3 x 3 supersampling, 1 % noise, 10-bit (the Kirana's depth).
const SpecklePattern& benchmark_speckle() {
  static const SpecklePattern pattern = [] {
    SpeckleOptions s;
    s.x_min_px = s.y_min_px = -64;
    s.x_max_px = kWidth + 64;
    s.y_max_px = kHeight + 64;
    s.spot_sigma_px = 0.9;
    s.spots_per_px2 = 0.15;
    s.background = 0.1;
    s.contrast = 0.8;
    return SpecklePattern(s);
  }();
  return pattern;
}

RenderOptions benchmark_rendering() {
  RenderOptions r;
  r.width_px = kWidth;
  r.height_px = kHeight;
  r.supersampling = 3;
  r.noise_std = 0.01;
  r.bit_depth = 10;
  return r;
}

// Sub-pixel translation plus 0.5 % stretch.
const Pair& pair() {
  static const Pair p = [] {
    const SpecklePattern& pattern = benchmark_speckle();
    RenderOptions r = benchmark_rendering();
    Pair out;
    out.field = fields::sum(fields::translation(2.35, -1.4),
                            fields::homogeneous_strain(0.005, -0.002, 0.0, 462, 384));
    out.reference = render_speckle(pattern, r, {}, 2);
    r.noise_seed = 2;
    out.deformed = render_speckle(pattern, r, out.field, 2);
    return out;
  }();
  return p;
}

void correlate_pair(benchmark::State& state, Interpolation interpolation, int radius, int spacing,
                    int threads) {
  const Pair& p = pair();
  Options o;
  o.subset_radius_px = radius;
  o.spacing_px = spacing;
  o.interpolation = interpolation;
  o.num_threads = threads;
  const auto setup0 = std::chrono::steady_clock::now();
  const Correlator c(p.reference, whole_frame_roi(kWidth, kHeight), o);
  const double setup_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup0).count();
  double valid = 0, sum2 = 0, seconds = 0, cpu_seconds = 0;
  int n = 0, iterations = 0;
  FrameResult last;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = process_cpu_s();
    const FrameResult r = c.correlate(p.deformed);
    cpu_seconds += process_cpu_s() - cpu0;
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++iterations;
    valid = static_cast<double>(r.field.valid_count());
    sum2 = 0;
    n = 0;
    for (std::size_t k = 0; k < r.field.solution.size(); ++k) {
      const auto& s = r.field.solution[k];
      if (!s || s->truncated_at_roi) continue;
      const Displacement d = p.field(c.grid().x_px[k], c.grid().y_px[k]);
      sum2 += std::pow(s->p.u - d.u, 2) + std::pow(s->p.v - d.v, 2);
      ++n;
    }
    benchmark::DoNotOptimize(r);
    last = r;
  }
  // A frame of a sequence after the first: seeds carried from the previous frame's field (no
  // NCC search), timed outside the loop (three runs, the fastest).
  double carried_s = 0.0;
  if (iterations > 0) {
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      const FrameResult r = c.correlate(p.deformed, &last.field);
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      carried_s = rep == 0 ? dt : std::min(carried_s, dt);
      benchmark::DoNotOptimize(r);
    }
  }
  state.counters["points"] = valid;
  state.counters["points_per_s"] =
      benchmark::Counter(valid, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rms_error_px"] = n ? std::sqrt(sum2 / n) : 0.0;
  state.counters["frame_s"] = benchmark::Counter(
      1.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  // Wall time of a 180-frame sequence against one reference (the Kirana's 180 frames): the
  // reference's setup (B-spline gradients, units), one frame with NCC seeds, and 179 frames with
  // seeds carried from the previous frame; no image reading, no reference update. And the CPU
  // time (all threads) per valid point of the first frame.
  state.counters["setup_s"] = setup_s;
  state.counters["carried_frame_s"] = carried_s;
  state.counters["seq180_s"] =
      iterations ? setup_s + seconds / iterations + 179.0 * carried_s : 0.0;
  state.counters["cpu_us_per_point"] =
      iterations && valid > 0 ? 1e6 * cpu_seconds / iterations / valid : 0.0;
}

void BM_Pair_Biquintic_R15_S5(benchmark::State& s) {
  correlate_pair(s, Interpolation::biquintic, 15, 5, static_cast<int>(s.range(0)));
}
void BM_Pair_Bicubic_R15_S5(benchmark::State& s) {
  correlate_pair(s, Interpolation::bicubic, 15, 5, static_cast<int>(s.range(0)));
}
BENCHMARK(BM_Pair_Biquintic_R15_S5)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Pair_Bicubic_R15_S5)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Trade-off: subset radius x interpolation, spacing 10, 2 threads.
void BM_Tradeoff(benchmark::State& s) {
  correlate_pair(s, s.range(1) ? Interpolation::biquintic : Interpolation::bicubic,
                 static_cast<int>(s.range(0)), 10, 2);
}
BENCHMARK(BM_Tradeoff)
    ->ArgsProduct({{8, 12, 15, 20, 24}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The discontinuity pass's cost (issue 22, point 6): the same 924 x 768 pair, intact or with
// three cracks (a 0.8 px opening across the frame, a closed 1.2 px slide at 60 degrees, a
// 1 px mixed crack whose jump tapers to a tip mid-frame), biquintic R 15, spacing 5, 2 threads,
// with the pass off (0) and on (1). Valid points per second of wall time, CPU per point.
const Pair& cracked_pair() {
  static const Pair p = [] {
    const Pair& intact = pair();
    auto jump = [](double x0, double y0, double angle, double opening, double sliding, bool tip,
                   double tip_along) {
      const double tx = std::cos(angle), ty = std::sin(angle), nx = -ty, ny = tx;
      return [=](double x, double y) {
        const double s = (x - x0) * tx + (y - y0) * ty, d = (x - x0) * nx + (y - y0) * ny;
        if (d <= 0.0) return Displacement{};
        double f = 1.0;
        if (tip) {
          const double t = std::clamp((tip_along - s) / 100.0, 0.0, 1.0);
          f = t * t * (3.0 - 2.0 * t);
        }
        return Displacement{f * (opening * nx + sliding * tx), f * (opening * ny + sliding * ty)};
      };
    };
    Pair out;
    out.field = fields::sum(
        intact.field,
        fields::sum(jump(0.0, 200.3, 0.0, 0.8, 0.0, false, 0.0),
                    fields::sum(jump(600.0, 500.0, 60.0 * M_PI / 180.0, 0.0, 1.2, false, 0.0),
                                jump(150.0, 600.0, -0.3, 0.7, 0.7, true, 250.0))));
    const SpecklePattern& pattern = benchmark_speckle();
    RenderOptions r = benchmark_rendering();
    out.reference = intact.reference;
    r.noise_seed = 3;
    out.deformed = render_speckle(pattern, r, out.field, 2);
    return out;
  }();
  return p;
}

void discontinuity_pass(benchmark::State& state, const Pair& p) {
  Options o;
  o.subset_radius_px = 15;
  o.spacing_px = 5;
  o.num_threads = 2;
  o.resolve_discontinuities = state.range(0) != 0;
  const Correlator c(p.reference, whole_frame_roi(kWidth, kHeight), o);
  double valid = 0, cpu_seconds = 0;
  int iterations = 0;
  Summary summary;
  for (auto _ : state) {
    const double cpu0 = process_cpu_s();
    const FrameResult r = c.correlate(p.deformed);
    cpu_seconds += process_cpu_s() - cpu0;
    ++iterations;
    valid = static_cast<double>(r.field.valid_count());
    summary = r.summary;
    benchmark::DoNotOptimize(r);
  }
  state.counters["points"] = valid;
  state.counters["points_per_s"] =
      benchmark::Counter(valid, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cpu_us_per_point"] =
      iterations && valid > 0 ? 1e6 * cpu_seconds / iterations / valid : 0.0;
  state.counters["split"] = summary.points_split;
  state.counters["invalidated"] = summary.points_invalidated;
  state.counters["discontinuity"] =
      summary.status_counts[static_cast<int>(PointStatus::discontinuity)];
}
void BM_DiscontinuityPassIntact(benchmark::State& s) { discontinuity_pass(s, pair()); }
void BM_DiscontinuityPassCracked(benchmark::State& s) { discontinuity_pass(s, cracked_pair()); }
BENCHMARK(BM_DiscontinuityPassIntact)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DiscontinuityPassCracked)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
