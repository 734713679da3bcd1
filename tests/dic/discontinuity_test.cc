// DIC at cracks (issue 22, points 1 and 2): for every class of discontinuity (opening with a
// gap, closed sliding, mixed, inclined, a tip inside the frame, more noise, bicubic) no valid
// point is more than 0.1 px from its own side's displacement, at least 80 % of the points 3 px
// or more from the crack keep a correct displacement, and points farther than R + 3 px lose
// nothing. Each case is also run with the discontinuity pass switched off, which must leave
// silently wrong points (so the case tests the pass and not just an easy image).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "crack_cases.h"

namespace kolsky::dic {
namespace {

using testing::CrackCase;

constexpr double kMinRecoveredFraction = 0.8;  // issue 22, point 2

CrackCase make(const std::string& name, double angle_deg, double opening, double sliding) {
  return testing::crack_through_frame(name, angle_deg, opening, sliding);
}

struct Outcome {
  testing::CrackScore on, off;
};

Outcome run_case(const CrackCase& c, Interpolation interpolation = Interpolation::biquintic) {
  const testing::CrackImages images = testing::render_crack_case(c);
  Options o = testing::crack_case_options(interpolation);
  const Roi roi = whole_frame_roi(c.size_px, c.size_px);
  Outcome out;
  {
    const Correlator correlator(images.reference, roi, o);
    const FrameResult r = correlator.correlate(images.deformed);
    out.on = testing::score_crack_case(c, correlator.grid(), r.field, o.subset_radius_px, true);
  }
  o.resolve_discontinuities = false;
  {
    const Correlator correlator(images.reference, roi, o);
    const FrameResult r = correlator.correlate(images.deformed);
    out.off = testing::score_crack_case(c, correlator.grid(), r.field, o.subset_radius_px);
  }
  std::printf(
      "%-28s with the pass: %3d wrong (worst %.3f px), recovered %3d / %3d (%.0f %%), far lost "
      "%d of %d, %d discontinuity | without: %3d wrong (worst %.3f px), recovered %.0f %%\n",
      c.name.c_str(), out.on.silent_wrong, out.on.worst_error_px, out.on.near_recovered,
      out.on.near_points, 100.0 * out.on.recovered_fraction(), out.on.far_lost, out.on.far_points,
      out.on.flagged_discontinuity, out.off.silent_wrong, out.off.worst_error_px,
      100.0 * out.off.recovered_fraction());
  return out;
}

// Returns the silently wrong points without the pass (each test asserts that its cases have
// some, so that it fails with the pass switched off).
int expect_resolved(const Outcome& r) {
  EXPECT_EQ(r.on.silent_wrong, 0);
  EXPECT_GE(r.on.recovered_fraction(), kMinRecoveredFraction);
  EXPECT_EQ(r.on.far_lost, 0);
  EXPECT_GT(r.on.far_points, 200);
  return r.off.silent_wrong;
}

TEST(Discontinuity, SmallOpeningWithGap) {
  int wrong_without = expect_resolved(run_case(make("opening 0.5 px, 0 deg", 0.0, 0.5, 0.0)));
  wrong_without += expect_resolved(run_case(make("opening 0.8 px, 90 deg", 90.0, 0.8, 0.0)));
  EXPECT_GT(wrong_without, 0);
}

TEST(Discontinuity, ClosedSlidingCrack) {
  int wrong_without = expect_resolved(run_case(make("sliding 1.2 px, 0 deg", 0.0, 0.0, 1.2)));
  wrong_without += expect_resolved(run_case(make("sliding 0.5 px, 90 deg", 90.0, 0.0, 0.5)));
  EXPECT_GT(wrong_without, 0);
}

TEST(Discontinuity, InclinedMixedMode) {
  int wrong_without = expect_resolved(run_case(make("mixed 0.6 + 0.6 px, 30 deg", 30.0, 0.6, 0.6)));
  wrong_without += expect_resolved(run_case(make("opening 1.0 px, 135 deg", 135.0, 1.0, 0.0)));
  wrong_without += expect_resolved(run_case(make("sliding 0.8 px, 60 deg", 60.0, 0.0, -0.8)));
  EXPECT_GT(wrong_without, 0);
}

TEST(Discontinuity, WideOpening) {
  // A 2 px gap: the pass must not spoil what the truncation already handled.
  expect_resolved(run_case(make("opening 2.0 + slide 1.0, 0 deg", 0.0, 2.0, 1.0)));
}

TEST(Discontinuity, TipInsideTheFrame) {
  CrackCase c = make("opening 1.0 px, tip at centre", 20.0, 1.0, 0.0);
  c.has_tip = true;
  c.tip_along_px = 10.0;
  int wrong_without = expect_resolved(run_case(c));
  CrackCase s = make("sliding 1.2 px, tip at centre", -70.0, 0.0, 1.2);
  s.has_tip = true;
  s.tip_along_px = -5.0;
  wrong_without += expect_resolved(run_case(s));
  EXPECT_GT(wrong_without, 0);
}

TEST(Discontinuity, StrainedBackgroundAndMoreNoise) {
  CrackCase c = make("opening 0.7 px, strain, 2 % noise", 10.0, 0.7, 0.2);
  c.background_strain = 0.004;
  c.noise = 0.02;
  int wrong_without = expect_resolved(run_case(c));
  CrackCase s = make("sliding 0.6 px, strain, 2 % noise", 100.0, 0.0, 0.6);
  s.background_strain = -0.003;
  s.noise = 0.02;
  s.speckle_seed = 21;
  wrong_without += expect_resolved(run_case(s));
  EXPECT_GT(wrong_without, 0);
}

TEST(Discontinuity, BicubicInterpolation) {
  EXPECT_GT(expect_resolved(
                run_case(make("sliding 1.0 px, bicubic", 45.0, 0.0, 1.0), Interpolation::bicubic)),
            0);
}

TEST(Discontinuity, IntactFieldIsUntouched) {
  // No crack: the pass flags nothing and changes no point.
  CrackCase c = make("intact, strain", 0.0, 0.0, 0.0);
  c.background_strain = 0.003;
  const Outcome r = run_case(c);
  EXPECT_EQ(r.on.silent_wrong, 0);
  EXPECT_EQ(r.on.flagged_discontinuity, 0);
}

// The table of docs/validation.md ("DIC at cracks"): 48 cases drawn at random over the classes
// of issue 22 (opening with a gap, closed sliding, mixed; any angle; full length or a tip;
// 0.5-2 px; 1 or 2 % noise; other speckles), with and without the pass. Run by hand:
//   build/tests/kolsky_dic_tests --gtest_filter='DiscontinuitySweep.*'
//   --gtest_also_run_disabled_tests
void sweep(void (*speckle)(CrackCase&)) {
  std::uint64_t state = 2026;
  auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  const char* kinds[3] = {"opening", "sliding", "mixed"};
  struct Total {
    int cases = 0, wrong_on = 0, wrong_off = 0, near = 0, recovered_on = 0, recovered_off = 0,
        far = 0, far_lost = 0;
  } totals[3][2];  // kind x tip
  for (int n = 0; n < 48; ++n) {
    const int kind = n % 3;
    const bool tip = (n / 3) % 2 == 1;
    const double magnitude = 0.5 + 1.5 * uniform();
    const double angle = 180.0 * uniform();
    const double opening = kind == 0 ? magnitude : kind == 1 ? 0.0 : magnitude / std::sqrt(2.0);
    const double sliding = kind == 0 ? 0.0
                                     : (uniform() < 0.5 ? -1.0 : 1.0) *
                                           (kind == 1 ? magnitude : magnitude / std::sqrt(2.0));
    char name[96];
    std::snprintf(name, sizeof name, "%s %.2f px %3.0f deg%s", kinds[kind], magnitude, angle,
                  tip ? " tip" : "");
    CrackCase c = make(name, angle, opening, sliding);
    c.x0_px = 118.0 + 20.0 * uniform();
    c.y0_px = 118.0 + 20.0 * uniform();
    c.noise = uniform() < 0.3 ? 0.02 : 0.01;
    c.background_strain = 0.006 * (uniform() - 0.5);
    c.speckle_seed = 100 + n;
    if (tip) {
      c.has_tip = true;
      c.tip_along_px = 30.0 * (uniform() - 0.5);
    }
    speckle(c);
    if (const char* only = std::getenv("KOLSKY_SWEEP_CASE"); only && std::atoi(only) != n) continue;
    const Outcome r = run_case(c);
    Total& t = totals[kind][tip];
    ++t.cases;
    t.wrong_on += r.on.silent_wrong;
    t.wrong_off += r.off.silent_wrong;
    t.near += r.on.near_points;
    t.recovered_on += r.on.near_recovered;
    t.recovered_off += r.off.near_recovered;
    t.far += r.on.far_points;
    t.far_lost += r.on.far_lost;
    EXPECT_EQ(r.on.silent_wrong, 0) << name;
    EXPECT_GE(r.on.recovered_fraction(), kMinRecoveredFraction) << name;
    EXPECT_EQ(r.on.far_lost, 0) << name;
  }
  std::printf(
      "\n| class | cases | silently wrong, before | after | recovered (3 px to R + 3), before | "
      "after | far points lost |\n|---|---|---|---|---|---|---|\n");
  for (int kind = 0; kind < 3; ++kind) {
    for (int tip = 0; tip < 2; ++tip) {
      const Total& t = totals[kind][tip];
      std::printf("| %s%s | %d | %d | %d | %.1f %% | %.1f %% | %d of %d |\n", kinds[kind],
                  tip ? ", tip in the frame" : "", t.cases, t.wrong_off, t.wrong_on,
                  100.0 * t.recovered_off / std::max(1, t.near),
                  100.0 * t.recovered_on / std::max(1, t.near), t.far_lost, t.far);
    }
  }
}

TEST(DiscontinuitySweep, DISABLED_Table) {
  sweep([](CrackCase&) {});
}

// The same cases on a coarser, sparser speckle (spots of sigma 1.6 px at 0.06 per px^2, about
// 2.5 times the default's size, 12-bit): the pass is weaker there (docs/validation.md).
TEST(DiscontinuitySweep, DISABLED_TableCoarseSpeckle) {
  sweep([](CrackCase& c) {
    c.spot_sigma_px = 1.6;
    c.spots_per_px2 = 0.06;
    c.bit_depth = 12;
  });
}

}  // namespace
}  // namespace kolsky::dic
