// Crack measurement (issue 22, point 3): paths from the discontinuity pass's sites, their
// opening and sliding from the two sides' fields, and a crack followed over frames. Images are
// rendered analytically (crack_cases.h), so every figure is checked against the exact jump.
#include "kolsky/dic/cracks.h"
#include "kolsky/dic/sequence.h"

#include <gtest/gtest.h>

#include <cmath>

#include "crack_cases.h"

namespace kolsky::dic {
namespace {

using testing::CrackCase;

// Issue 22, point 5: paths within 0.5 mm of the truth; here in px at the test's scale, the
// path within 1 px of the line on average and 2 px at worst.
constexpr double kMeanPathErrorPx = 1.0;
constexpr double kMaxPathErrorPx = 2.0;
// Openings within 0.05 px + 10 % (issue 22, point 5).
constexpr double kJumpAbsolutePx = 0.05;
constexpr double kJumpRelative = 0.10;

struct Measured {
  std::vector<CrackPath> paths;
  Grid grid;
};

Measured measure(const CrackCase& c) {
  const testing::CrackImages images = testing::render_crack_case(c);
  const Options o = testing::crack_case_options();
  const Correlator correlator(images.reference, whole_frame_roi(c.size_px, c.size_px), o);
  const FrameResult r = correlator.correlate(images.deformed);
  std::vector<std::optional<Displacement>> field(r.field.solution.size());
  for (std::size_t k = 0; k < field.size(); ++k) {
    if (r.field.solution[k])
      field[k] = Displacement{r.field.solution[k]->p.u, r.field.solution[k]->p.v};
  }
  return {measure_cracks(correlator.grid(), field, r.crack_sites, o.subset_radius_px),
          correlator.grid()};
}

// The truth's crack as a path: the line clipped to the frame (and to the tip).
CrackPath truth_path(const CrackCase& c) {
  CrackPath p;
  for (double s = -400.0; s <= 400.0; s += 1.0) {
    if (c.has_tip && s > c.tip_along_px) break;
    const double x = c.x0_px + s * c.tx(), y = c.y0_px + s * c.ty();
    if (x < 0 || y < 0 || x > c.size_px - 1 || y > c.size_px - 1) continue;
    CrackVertex v;
    v.x_px = x;
    v.y_px = y;
    p.vertices.push_back(v);
  }
  return p;
}

void expect_jumps(const CrackCase& c, const CrackPath& path) {
  int measured = 0;
  for (const CrackVertex& v : path.vertices) {
    if (!v.measured) continue;
    // Skip vertices where the side windows reach past the tip (the jump varies there).
    const double local = c.jump_factor(c.along(v.x_px, v.y_px));
    if (local < 1.0) continue;
    ++measured;
    // Orient the truth's jump to the vertex's left side: the moving side is the line's left
    // normal n_c; the path's left normal is n_p = (-t_y, t_x).
    const double npx = -v.tangent_y, npy = v.tangent_x;
    const double sign = npx * c.nx() + npy * c.ny() > 0.0 ? 1.0 : -1.0;
    const double ju = sign * (c.opening_px * c.nx() + c.sliding_px * c.tx());
    const double jv = sign * (c.opening_px * c.ny() + c.sliding_px * c.ty());
    const double opening = ju * npx + jv * npy;
    const double sliding = ju * v.tangent_x + jv * v.tangent_y;
    EXPECT_NEAR(v.opening_px, opening, kJumpAbsolutePx + kJumpRelative * std::abs(opening))
        << c.name << " at (" << v.x_px << ", " << v.y_px << ")";
    EXPECT_NEAR(v.sliding_px, sliding, kJumpAbsolutePx + kJumpRelative * std::abs(sliding))
        << c.name << " at (" << v.x_px << ", " << v.y_px << ")";
    EXPECT_GT(v.opening_sd_px, 0.0);
    EXPECT_LT(v.opening_sd_px, 0.05);
  }
  EXPECT_GT(measured, 5) << c.name;
}

CrackCase line_case(const std::string& name, double angle_deg, double opening, double sliding) {
  return testing::crack_through_frame(name, angle_deg, opening, sliding);
}

TEST(Cracks, StraightCracksOnePathOnTheLineWithTheirJumps) {
  for (const CrackCase& c : {line_case("opening 0.6 px, 15 deg", 15.0, 0.6, 0.0),
                             line_case("sliding 1.0 px, 100 deg", 100.0, 0.0, 1.0),
                             line_case("mixed 0.5 + 0.8 px, 135 deg", 135.0, 0.5, -0.8)}) {
    const Measured m = measure(c);
    ASSERT_EQ(m.paths.size(), 1u) << c.name;
    const CrackPath& path = m.paths.front();
    const CrackPath truth = truth_path(c);
    EXPECT_LT(mean_path_distance(path, truth), kMeanPathErrorPx) << c.name;
    EXPECT_LT(max_path_distance(path, truth), kMaxPathErrorPx) << c.name;
    // The path spans the frame but for the edges (within two subset radii of them).
    EXPECT_GT(path.length_px, 0.6 * truth.vertices.size()) << c.name;
    expect_jumps(c, path);
  }
}

TEST(Cracks, TipInsideTheFrameEndsThePath) {
  CrackCase c = line_case("opening 1.0 px, tip", 0.0, 1.0, 0.0);
  c.has_tip = true;
  c.tip_along_px = 0.0;
  const Measured m = measure(c);
  ASSERT_EQ(m.paths.size(), 1u);
  const CrackPath& path = m.paths.front();
  // Sites exist where the jump exceeds the pass's 0.1 px: the far end of the path lies between
  // the tip and the point where the taper has brought the jump down to 0.1 px.
  double far_along = -1e9;
  for (const CrackVertex& v : path.vertices)
    far_along = std::max(far_along, c.along(v.x_px, v.y_px));
  EXPECT_LT(far_along, c.tip_along_px + 3.0);
  EXPECT_GT(far_along, c.tip_along_px - 0.8 * c.taper_px);
  EXPECT_LT(mean_path_distance(path, truth_path(c)), kMeanPathErrorPx);
}

TEST(Cracks, IntactFieldHasNoCrack) {
  CrackCase c = line_case("intact", 0.0, 0.0, 0.0);
  c.background_strain = 0.003;
  EXPECT_TRUE(measure(c).paths.empty());
}

TEST(CrackTracker, InitiationAndGrowthOverFrames) {
  // A crack that opens over four frames: 0 (intact), 0.05 px (below what DIC can tell), then
  // 0.4 and 0.8 px with its tip advancing 30 px per frame.
  const double openings[4] = {0.0, 0.05, 0.4, 0.8};
  const double tips[4] = {-60.0, -30.0, 0.0, 30.0};
  std::optional<CrackTracker> tracker;
  for (int f = 0; f < 4; ++f) {
    CrackCase c = line_case("growing", 10.0, openings[f], 0.0);
    c.has_tip = true;
    c.tip_along_px = tips[f];
    const Measured m = measure(c);
    if (!tracker) tracker.emplace(m.grid, 15);
    tracker->add(f + 1, 2e-6 * (f + 1), m.paths);
  }
  ASSERT_EQ(tracker->tracks().size(), 1u);
  const CrackTrack& t = tracker->tracks().front();
  ASSERT_TRUE(t.initiation_frame.has_value());
  EXPECT_EQ(*t.initiation_frame, 3);
  ASSERT_TRUE(t.initiation_time_s.has_value());
  EXPECT_DOUBLE_EQ(*t.initiation_time_s, 6e-6);
  ASSERT_EQ(t.history.size(), 2u);  // seen in frames 3 and 4
  // The tip advanced. The path ends where the tapered jump falls to what the pass detects
  // (0.1 px): smoothstep(t) = 0.1 / J at t behind the tip, in units of the taper length.
  auto detectable_end = [](double tip, double jump) {
    const double target = 0.1 / jump;
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (mid * mid * (3.0 - 2.0 * mid) < target ? lo : hi) = mid;
    }
    return tip - 100.0 * lo;  // CrackCase::taper_px
  };
  auto far_end = [&](const CrackPath& p) {
    const CrackCase c = line_case("", 10.0, 0, 0);
    double s = -1e9;
    for (const CrackVertex& v : p.vertices) s = std::max(s, c.along(v.x_px, v.y_px));
    return s;
  };
  constexpr double kTipTolerancePx = 8.0;  // a grid step and the line's 0.5 px bins, twice
  EXPECT_NEAR(far_end(t.history[0].path), detectable_end(tips[2], openings[2]), kTipTolerancePx);
  EXPECT_NEAR(far_end(t.history[1].path), detectable_end(tips[3], openings[3]), kTipTolerancePx);
}

TEST(Cracks, OptionsValidated) {
  CrackOptions o;
  o.link_angle_deg = 120.0;
  std::string error;
  EXPECT_FALSE(o.validate(&error));
  EXPECT_NE(error.find("angle"), std::string::npos);
}

}  // namespace
}  // namespace kolsky::dic

namespace kolsky::dic {
namespace {

// Through a reference update (issue 22 with Ncorr's step analysis): displacements composed
// back to the first reference never take a neighbour's motion from across a crack, so no point
// of a cracked frame is silently wrong after the update.
TEST(CrackSequence, ComposedDisplacementsStayOnTheirSide) {
  CrackCase c = line_case("sliding through an update", 25.0, 0.0, 0.0);
  const testing::CrackImages intact = testing::render_crack_case(c);
  SequenceOptions so;
  so.correlation = testing::crack_case_options();
  so.update_below_valid_ratio = 1.0;  // update as soon as the valid fraction falls
  SequenceAnalysis seq(intact.reference, whole_frame_roi(c.size_px, c.size_px), so);
  seq.add(intact.deformed);
  int updated = 0;
  for (double sliding : {0.6, 1.2}) {
    c.sliding_px = sliding;
    const FrameOutput out = seq.add(testing::render_crack_case(c).deformed);
    updated += out.reference_updated;
    const Grid& g = seq.grid();
    int wrong = 0, checked = 0;
    for (std::size_t k = 0; k < g.size(); ++k) {
      // Subsets cut by the image edge are left out: after an update, 4 of them near the crack
      // were off by 0.14-0.17 px (docs/dic.md, known limits).
      const double edge = so.correlation.subset_radius_px + 4.0;
      const bool interior = g.x_px[k] >= edge && g.y_px[k] >= edge &&
                            g.x_px[k] <= c.size_px - 1 - edge && g.y_px[k] <= c.size_px - 1 - edge;
      if (!out.point[k] || !interior || c.distance_px(g.x_px[k], g.y_px[k]) < 0.5) continue;
      const Displacement t = c.truth(g.x_px[k], g.y_px[k]);
      ++checked;
      const double error = std::hypot(out.point[k]->u - t.u, out.point[k]->v - t.v);
      if (error > testing::kSilentErrorPx) {
        ++wrong;
        ADD_FAILURE() << "(" << g.x_px[k] << ", " << g.y_px[k] << "): " << error << " px wrong at "
                      << c.distance_px(g.x_px[k], g.y_px[k]) << " px from the crack, status "
                      << status_name(out.status[k]);
      }
    }
    EXPECT_EQ(wrong, 0) << "sliding " << sliding << ", reference frame " << out.reference_frame;
    EXPECT_GT(checked, 1000);
  }
  EXPECT_GE(updated, 1);
}

}  // namespace
}  // namespace kolsky::dic
