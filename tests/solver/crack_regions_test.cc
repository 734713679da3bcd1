// Crack regions T1-T5 (crack_regions.h, docs/study.md "Crack regions") on hand-made crack
// records: broken springs placed by hand at positions whose region follows from the rule; crack
// lengths per region against the interior edge length of the mesh's triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/solver/crack_regions.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "solver_test_util.h"
#include "test_support.h"

namespace kolsky::solver {
namespace {

data::Specimen study_specimen(const char* scene) {
  return data::load_scenario(kolsky::testing::scenario_dir() / "study" / scene).specimen;
}

CrackEvent crack(double x_mm, double y_mm, double time_us, FractureMode mode) {
  CrackEvent c;
  c.x_m = x_mm * 1e-3;
  c.y_m = y_mm * 1e-3;
  c.time_s = time_us * 1e-6;
  c.mode = mode;
  return c;
}

struct Placed {
  double x_mm, y_mm;
  int region;  // 0..4 = T1..T5
};

// Specimen III (flaw centres -18 and +18 mm, hole 10 x 6 mm at the centre, slots 15 x 1 mm).
const Placed kPlaced[] = {
    {-30.0, 0.0, 0},  // between the incident end and the perpendicular flaw
    {-19.0, 7.0, 0},  // beside the flaw, incident side
    {-18.0, 9.0, 1},  // just beyond the upper tip, x on the flaw's centre line: T2
    {-16.0, 4.0, 1},  // 1.5 mm from the flaw face, 11 mm from the hole
    {-10.0, 0.0, 2},  // flaw face at -17.5 (7.5 mm), hole vertex at -5 (5 mm): nearer the hole
    {-13.0, 0.0, 1},  // 4.5 mm from the flaw face, 8 mm from the hole
    {-6.0, 0.0, 2},   // 1 mm from the hole, 11.5 mm from the flaw
    {-3.0, 3.5, 2},   // just outside the hole's upper edge
    {0.0, -5.0, 3},   // below the hole centre: x = x_hole belongs to T4
    {10.0, 2.0, 3},   // ligament between the hole and the inclined flaw
    {18.0, 10.0, 4},  // on the inclined flaw's centre line and beyond
    {33.0, -1.0, 4},  // near the transmitted end
};

TEST(CrackRegions, HandPlacedSpringsFallInTheirRegions) {
  const CrackRegionGeometry g = crack_region_geometry(study_specimen("specimen-III-100MPa.toml"));
  EXPECT_NEAR(g.perpendicular_x_m, -0.018, 1e-12);
  EXPECT_NEAR(g.hole_x_m, 0.0, 1e-12);
  EXPECT_NEAR(g.inclined_x_m, 0.018, 1e-12);
  for (const auto& p : kPlaced) {
    EXPECT_EQ(crack_region(g, {p.x_mm * 1e-3, p.y_mm * 1e-3}), p.region)
        << "(" << p.x_mm << ", " << p.y_mm << ")";
  }
  // The T2 / T3 split is the equidistance line: on the axis between the flaw face (-17.5) and
  // the hole vertex (-5), at x = -11.25.
  EXPECT_EQ(crack_region(g, {-11.3e-3, 0.0}), 1);
  EXPECT_EQ(crack_region(g, {-11.2e-3, 0.0}), 2);
}

TEST(CrackRegions, CountsByModeAndFirstTimePerRegion) {
  const CrackRegionGeometry g = crack_region_geometry(study_specimen("specimen-I-100MPa.toml"));
  const std::vector<CrackEvent> record = {
      crack(-30, 0, 20, FractureMode::tension), crack(-31, 1, 21, FractureMode::shear),
      crack(-16, 6, 35, FractureMode::tension), crack(-6, 0, 50, FractureMode::tension),
      crack(30, 0, 25, FractureMode::tension),  crack(31, 2, 26, FractureMode::tension),
      crack(32, 2, 27, FractureMode::shear),
  };
  const CrackRegionCounts c = count_crack_regions(g, record);
  EXPECT_EQ(c.tension[0], 1);
  EXPECT_EQ(c.shear[0], 1);
  EXPECT_EQ(c.total(1), 1);
  EXPECT_EQ(c.total(2), 1);
  EXPECT_EQ(c.total(3), 0);
  EXPECT_EQ(c.tension[4], 2);
  EXPECT_EQ(c.shear[4], 1);
  EXPECT_EQ(c.total(), 7);
  EXPECT_NEAR(c.first_time_s[0], 20e-6, 1e-15);
  EXPECT_NEAR(c.first_time_s[1], 35e-6, 1e-15);
  EXPECT_NEAR(c.first_time_s[2], 50e-6, 1e-15);
  EXPECT_TRUE(std::isnan(c.first_time_s[3]));
  EXPECT_NEAR(c.first_time_s[4], 25e-6, 1e-15);
  EXPECT_EQ(crack_region_name(0), "T1");
  EXPECT_EQ(crack_region_name(4), "T5");
}

TEST(CrackRegions, MissingOrMisplacedFeaturesAreRefused) {
  const data::Specimen s = study_specimen("specimen-II-100MPa.toml");
  CrackRegionOptions o;
  o.hole = "no_such_hole";
  EXPECT_THROW(crack_region_geometry(s, o), data::InputError);
  o = {};
  o.perpendicular_flaw = "hole";  // an ellipse, not a slot
  EXPECT_THROW(crack_region_geometry(s, o), data::InputError);
  o = {};
  std::swap(o.perpendicular_flaw, o.inclined_flaw);  // wrong order along x
  EXPECT_THROW(crack_region_geometry(s, o), data::InputError);
  o = {};
  o.hole.clear();
  std::string message;
  EXPECT_FALSE(o.validate(&message));
  EXPECT_FALSE(message.empty());
  EXPECT_THROW(crack_region_geometry(s, o), data::InputError);
}

// Every semi-spring broken: the lengths add up to the mesh's interior edge length, found here
// from the triangles' vertices (an edge shared by two triangles is interior), with half of them
// fully open by their final weight; the regions split the total by the events' positions.
TEST(CrackRegions, LengthsAddUpToTheInteriorEdgeLengthOfTheMesh) {
  const data::Scenario s =
      data::load_scenario(kolsky::testing::scenario_dir() / "study" / "specimen-III-100MPa.toml");
  data::MeshSettings ms = s.mesh;
  ms.max_element_size_m = 4e-3;
  const Mesh mesh = mesh_specimen(s.specimen, ms);
  const Model model = build_model(mesh, s.material, ms, s.specimen.thickness_m);
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i) {
      const int a = t[i], b = t[(i + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  double interior_m = 0.0;
  for (const auto& [edge, count] : uses) {
    if (count != 2) continue;
    const data::Point2 a = mesh.vertices[edge.first], b = mesh.vertices[edge.second];
    interior_m += std::hypot(b.x - a.x, b.y - a.y);
  }
  std::vector<CrackEvent> cracks;
  std::vector<float> weight(model.num_springs(), 1.0f);
  for (int sp = 0; sp < model.num_springs(); ++sp) {
    CrackEvent e = crack(0.0, 0.0, 1.0, FractureMode::tension);
    e.spring = sp;
    spring_position(model, sp, &e.x_m, &e.y_m);
    cracks.push_back(e);
    if (sp % 4 < 2) weight[sp] = 0.0f;  // both semi-springs of every other edge open
  }
  const CrackRegionGeometry g = crack_region_geometry(s.specimen);
  const CrackRegionLengths l = crack_region_lengths(g, model, cracks, weight);
  double broken = 0.0, open = 0.0;
  for (int k = 0; k < kNumCrackRegions; ++k) {
    EXPECT_GT(l.broken_m[k], 0.0) << crack_region_name(k);
    EXPECT_LE(l.open_m[k], l.broken_m[k]);
    broken += l.broken_m[k];
    open += l.open_m[k];
  }
  EXPECT_NEAR(broken, interior_m, 1e-12 * interior_m);
  double open_by_hand = 0.0;
  for (int e = 0; e < model.num_edges; e += 2) open_by_hand += model.edge_length[e];
  EXPECT_NEAR(open, open_by_hand, 1e-12 * interior_m);
  EXPECT_GT(open, 0.4 * broken);
  EXPECT_LT(open, 0.6 * broken);
  // One weight short, and an event of no semi-spring of the model: refused.
  weight.pop_back();
  EXPECT_THROW(crack_region_lengths(g, model, cracks, weight), std::invalid_argument);
  weight.push_back(1.0f);
  cracks.back().spring = model.num_springs();
  EXPECT_THROW(crack_region_lengths(g, model, cracks, weight), std::invalid_argument);
}

// Open cracks (open_cracks) on a structured 1 mm grid over the disc's extent, regions from
// Specimen III (flaw centres at x = -18 and +18 mm, hole at 0): straight chains of grid edges
// opened by hand, their lengths and regions known by construction.
// The structured 1 mm grid over the disc's extent (76 x 44 mm, centred on the disc).
Model disc_grid_model() {
  data::Material mat;
  mat.density_kg_m3 = 2650;
  mat.youngs_modulus_Pa = 60e9;
  mat.poisson_ratio = 0.25;
  data::MeshSettings ms;
  ms.max_element_size_m = 1e-3;
  return build_model(testing::square_grid(76, 44, 1e-3, -38e-3, -22e-3), mat, ms, 0.01);
}

// Calls f(edge, position of its midpoint along the line, mm) for the grid edges on the
// horizontal line y = y_mm from x_from_mm to x_to_mm (or, with `vertical`, on the line x = y_mm
// from x_from_mm to x_to_mm in y). Returns how many.
template <typename F>
int for_line_edges(const Model& m, double y_mm, double from_mm, double to_mm, bool vertical, F f) {
  int count = 0;
  for (int e = 0; e < m.num_edges; ++e) {
    const int a = 3 * m.edge_block_a[e] + m.edge_local_a[e];
    const int b = 3 * m.edge_block_a[e] + (m.edge_local_a[e] + 1) % 3;
    const double ax = (vertical ? m.y0[a] : m.x0[a]) * 1e3,
                 ay = (vertical ? m.x0[a] : m.y0[a]) * 1e3;
    const double bx = (vertical ? m.y0[b] : m.x0[b]) * 1e3,
                 by = (vertical ? m.x0[b] : m.y0[b]) * 1e3;
    if (std::abs(ay - y_mm) > 1e-9 || std::abs(by - y_mm) > 1e-9) continue;
    if (std::min(ax, bx) < from_mm - 1e-9 || std::max(ax, bx) > to_mm + 1e-9) continue;
    f(e, 0.5 * (ax + bx));
    ++count;
  }
  return count;
}

// Opens both semi-springs (weight 0) of the edges of for_line_edges().
int open_line(const Model& m, double y_mm, double from_mm, double to_mm, bool vertical,
              std::vector<float>* weight) {
  return for_line_edges(m, y_mm, from_mm, to_mm, vertical,
                        [&](int e, double) { (*weight)[2 * e] = (*weight)[2 * e + 1] = 0.0f; });
}

// Gives the edges of for_line_edges() on a horizontal line the open time time_us(x of the edge's
// midpoint, mm) (us) on both semi-springs.
template <typename F>
int open_line_at(const Model& m, double y_mm, double from_mm, double to_mm, F time_us,
                 std::vector<double>* open_time_s) {
  return for_line_edges(m, y_mm, from_mm, to_mm, false, [&](int e, double x) {
    (*open_time_s)[2 * e] = (*open_time_s)[2 * e + 1] = 1e-6 * time_us(x);
  });
}

TEST(CrackRegions, OpenCracksAreChainsOfFullyOpenEdgesPlacedByTheirLongestPart) {
  const CrackRegionGeometry g = crack_region_geometry(study_specimen("specimen-III-100MPa.toml"));
  const Model model = disc_grid_model();
  std::vector<float> weight(model.num_springs(), 1.0f);
  // T1: 10 mm along y = 15 mm, plus a 4 mm branch down from its middle (one crack of 14 mm).
  ASSERT_EQ(open_line(model, 15.0, -34.0, -24.0, false, &weight), 10);
  ASSERT_EQ(open_line(model, -29.0, 11.0, 15.0, true, &weight), 4);
  // T1 again: 3 mm along y = 13 mm, no vertex in common with the first (a second crack).
  ASSERT_EQ(open_line(model, 13.0, -34.0, -31.0, false, &weight), 3);
  // Across the T4 / T5 boundary (x = 18 mm): 2 mm in T4, 6 mm in T5, so T5's.
  ASSERT_EQ(open_line(model, 18.0, 16.0, 24.0, false, &weight), 8);
  // T5: 10 mm along y = -15 mm.
  ASSERT_EQ(open_line(model, -15.0, 24.0, 34.0, false, &weight), 10);
  // One isolated open edge beside the hole (T3), and a half-open edge in T2: one semi-spring
  // at weight 0 keeps the other's cohesion, so it is no part of an open crack.
  ASSERT_EQ(open_line(model, 0.0, -7.0, -6.0, false, &weight), 1);
  int half_open = -1;
  for (int e = 0; e < model.num_edges && half_open < 0; ++e) {
    const int a = 3 * model.edge_block_a[e] + model.edge_local_a[e];
    if (std::abs(model.x0[a] + 15e-3) < 1e-9 && std::abs(model.y0[a] - 8e-3) < 1e-9) half_open = e;
  }
  ASSERT_GE(half_open, 0);
  weight[2 * half_open] = 0.0f;
  ASSERT_EQ(crack_region(g, {-6.5e-3, 0.0}), 2);
  ASSERT_EQ(crack_region(g, {-15e-3, 8e-3}), 1);

  const OpenCracks c = open_cracks(g, model, weight, 2e-3, 0.0);
  const std::array<int, kNumCrackRegions> count{2, 0, 0, 0, 2};
  const std::array<double, kNumCrackRegions> longest{14e-3, 0.0, 0.0, 0.0, 10e-3};
  for (int k = 0; k < kNumCrackRegions; ++k) {
    EXPECT_EQ(c.count[k], count[k]) << crack_region_name(k);
    EXPECT_NEAR(c.longest_m[k], longest[k], 1e-12) << crack_region_name(k);
  }
  // The open length counts every fully open edge, however short its chain; not a half-open one.
  EXPECT_NEAR(c.open_length_m[2], 1e-3, 1e-12);
  EXPECT_EQ(c.open_length_m[1], 0.0);
  EXPECT_NEAR(c.open_length_m[0], 17e-3, 1e-12);
  // Without a minimum length the isolated edge is a crack of T3 too; the half-open one is not.
  const OpenCracks all = open_cracks(g, model, weight, 0.0, 0.0);
  EXPECT_EQ(all.count[1], 0);
  EXPECT_EQ(all.count[2], 1);
  EXPECT_NEAR(all.longest_m[2], 1e-3, 1e-12);
  EXPECT_EQ(all.count[0], 2);

  weight.pop_back();
  EXPECT_THROW(open_cracks(g, model, weight, 2e-3, 0.0), std::invalid_argument);
  weight.push_back(1.0f);
  EXPECT_THROW(open_cracks(g, model, weight, -1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(open_cracks(g, model, weight, 2e-3, -1e-3), std::invalid_argument);
}

TEST(CrackRegions, OpenCracksLinkTheFeaturesTheyReach) {
  // Specimen III: perpendicular flaw faces at x = -18.5 / -17.5 mm (|y| <= 7.5 mm), the hole
  // x^2 / 25 + y^2 / 9 = 1 (mm), the inclined flaw through (18, 0) at 60 deg, 1 mm wide.
  const CrackRegionGeometry g = crack_region_geometry(study_specimen("specimen-III-100MPa.toml"));
  const Model model = disc_grid_model();
  std::vector<float> weight(model.num_springs(), 1.0f);
  // Flaw to hole along y = 0: 0.5 mm from the flaw's face, ending on the hole's vertex; and along
  // y = 2 mm, ending 0.16 mm from the hole.
  ASSERT_EQ(open_line(model, 0.0, -17.0, -5.0, false, &weight), 12);
  ASSERT_EQ(open_line(model, 2.0, -17.0, -4.0, false, &weight), 13);
  // Hole to inclined flaw along y = -1 mm: 0.28 mm from the hole, 0.73 mm from the flaw's face.
  ASSERT_EQ(open_line(model, -1.0, 5.0, 16.0, false, &weight), 11);
  // Flaw to flaw along y = 6 mm, 3 mm above the hole: 0.5 and 0.77 mm from the two faces.
  ASSERT_EQ(open_line(model, 6.0, -17.0, 20.0, false, &weight), 37);
  // Reaching the perpendicular flaw only, and nothing (3.7 mm from the flaw's end).
  ASSERT_EQ(open_line(model, -5.0, -17.0, -12.0, false, &weight), 5);
  ASSERT_EQ(open_line(model, -10.0, -15.0, -8.0, false, &weight), 7);

  const OpenCracks c = open_cracks(g, model, weight, 2e-3, 1e-3);
  EXPECT_EQ(c.links.perpendicular_hole, 2);
  EXPECT_EQ(c.links.hole_inclined, 1);
  EXPECT_EQ(c.links.perpendicular_inclined, 1);
  // At 0.2 mm only the two flaw-to-hole cracks' ends at the hole are close enough: no link.
  const OpenCracks near = open_cracks(g, model, weight, 2e-3, 0.2e-3);
  EXPECT_EQ(near.links.perpendicular_hole, 0);
  EXPECT_EQ(near.links.hole_inclined, 0);
  EXPECT_EQ(near.links.perpendicular_inclined, 0);
  // A link is a crack: below the minimum length (all five are shorter than 40 mm) none counts.
  const OpenCracks long_only = open_cracks(g, model, weight, 40e-3, 1e-3);
  EXPECT_EQ(long_only.links.perpendicular_inclined, 0);
  EXPECT_EQ(long_only.links.perpendicular_hole, 0);
}

TEST(CrackRegions, OpenTimesGiveWhenLinksFormAndTheCracksAtAnyTime) {
  // The cracks of OpenCracksLinkTheFeaturesTheyReach, opening edge by edge.
  const CrackRegionGeometry g = crack_region_geometry(study_specimen("specimen-III-100MPa.toml"));
  const Model model = disc_grid_model();
  std::vector<double> open_s(model.num_springs(), std::numeric_limits<double>::infinity());
  // From the hole toward the perpendicular flaw, 1 us an edge: the last edge (midpoint -16.5 mm)
  // reaches the flaw at 11.5 us.
  ASSERT_EQ(open_line_at(
                model, 0.0, -17.0, -5.0, [](double x) { return -5.0 - x; }, &open_s),
            12);
  // From both ends toward the middle (x = 10.5 mm): two cracks, one at each feature, that become
  // one when the middle edge opens at 30 us.
  ASSERT_EQ(
      open_line_at(
          model, -1.0, 5.0, 16.0, [](double x) { return 30.0 - std::abs(x - 10.5); }, &open_s),
      11);
  // Left to right from the perpendicular flaw: the inclined flaw is reached by the last edge
  // (midpoint 19.5 mm) at 76.5 us.
  ASSERT_EQ(open_line_at(
                model, 6.0, -17.0, 20.0, [](double x) { return 40.0 + x + 17.0; }, &open_s),
            37);
  // A crack reaching one feature only, open early.
  ASSERT_EQ(open_line_at(
                model, -5.0, -17.0, -12.0, [](double) { return 1.0; }, &open_s),
            5);

  const OpenCrackLinkTimes t = open_crack_link_times(g, model, open_s, 2e-3, 1e-3);
  EXPECT_NEAR(t.perpendicular_hole_s, 11.5e-6, 1e-12);
  EXPECT_NEAR(t.hole_inclined_s, 30e-6, 1e-12);
  EXPECT_NEAR(t.perpendicular_inclined_s, 76.5e-6, 1e-12);
  // The same cracks at the end, as open_cracks() counts them from the final weights.
  std::vector<float> weight(model.num_springs(), 1.0f);
  for (int sp = 0; sp < model.num_springs(); ++sp) {
    if (std::isfinite(open_s[sp])) weight[sp] = 0.0f;
  }
  const OpenCracks c = open_cracks(g, model, weight, 2e-3, 1e-3);
  EXPECT_EQ(c.links.perpendicular_hole, 1);
  EXPECT_EQ(c.links.hole_inclined, 1);
  EXPECT_EQ(c.links.perpendicular_inclined, 1);
  // The history: nothing at 0; at 5 us the hole's end of the first crack (5 edges, T3: nearer
  // the hole) and the early crack by the perpendicular flaw (5 edges, T2), neither a link; at
  // 80 us the cracks of the final weights.
  const auto history = open_crack_history(g, model, open_s, {0.0, 5e-6, 80e-6}, 2e-3, 1e-3);
  ASSERT_EQ(history.size(), 3u);
  for (int k = 0; k < kNumCrackRegions; ++k) {
    EXPECT_EQ(history[0].count[k], 0) << crack_region_name(k);
    EXPECT_EQ(history[0].open_length_m[k], 0.0) << crack_region_name(k);
  }
  const std::array<int, kNumCrackRegions> count_5us{0, 1, 1, 0, 0};
  const std::array<double, kNumCrackRegions> length_5us{0.0, 5e-3, 5e-3, 0.0, 0.0};
  for (int k = 0; k < kNumCrackRegions; ++k) {
    EXPECT_EQ(history[1].count[k], count_5us[k]) << crack_region_name(k);
    EXPECT_NEAR(history[1].open_length_m[k], length_5us[k], 1e-12) << crack_region_name(k);
    EXPECT_EQ(history[2].count[k], c.count[k]) << crack_region_name(k);
    EXPECT_EQ(history[2].longest_m[k], c.longest_m[k]) << crack_region_name(k);
    EXPECT_EQ(history[2].open_length_m[k], c.open_length_m[k]) << crack_region_name(k);
  }
  EXPECT_EQ(history[1].links.perpendicular_hole, 0);
  EXPECT_EQ(history[2].links.perpendicular_hole, 1);
  EXPECT_EQ(history[2].links.hole_inclined, 1);
  EXPECT_EQ(history[2].links.perpendicular_inclined, 1);
  EXPECT_THROW(open_crack_history(g, model, open_s, {5e-6, 0.0}, 2e-3, 1e-3),
               std::invalid_argument);

  // At a minimum of 8 mm the same times: each half of the hole-to-flaw crack (5 mm) is too short
  // alone, the two joined by the middle edge (11 mm) are not.
  const OpenCrackLinkTimes long8 = open_crack_link_times(g, model, open_s, 8e-3, 1e-3);
  EXPECT_NEAR(long8.perpendicular_hole_s, 11.5e-6, 1e-12);
  EXPECT_NEAR(long8.hole_inclined_s, 30e-6, 1e-12);
  EXPECT_NEAR(long8.perpendicular_inclined_s, 76.5e-6, 1e-12);
  // Below the minimum length no link forms; bad input is refused.
  const OpenCrackLinkTimes none = open_crack_link_times(g, model, open_s, 40e-3, 1e-3);
  EXPECT_TRUE(std::isinf(none.perpendicular_hole_s));
  EXPECT_TRUE(std::isinf(none.hole_inclined_s));
  EXPECT_TRUE(std::isinf(none.perpendicular_inclined_s));
  open_s.pop_back();
  EXPECT_THROW(open_crack_link_times(g, model, open_s, 2e-3, 1e-3), std::invalid_argument);
  open_s.push_back(std::numeric_limits<double>::infinity());
  EXPECT_THROW(open_crack_link_times(g, model, open_s, 2e-3, -1.0), std::invalid_argument);
}

// The model's edges as mesh tables, as the case file holds them (/simulation/mesh, /springs).
std::vector<std::array<int, 2>> edge_vertex_table(const Model& m) {
  std::vector<std::array<int, 2>> out;
  for (int e = 0; e < m.num_edges; ++e) {
    const int a = 3 * m.edge_block_a[e] + m.edge_local_a[e];
    const int b = 3 * m.edge_block_a[e] + (m.edge_local_a[e] + 1) % 3;
    out.push_back({m.vertex[a], m.vertex[b]});
  }
  return out;
}

TEST(CrackRegions, OpenCrackChainsAreTheCountedCracksWithTheirEdgesAndFormingTimes) {
  // The cracks of OpenTimesGiveWhenLinksFormAndTheCracksAtAnyTime, opening edge by edge.
  const CrackRegionGeometry g = crack_region_geometry(study_specimen("specimen-III-100MPa.toml"));
  const Model model = disc_grid_model();
  std::vector<double> open_s(model.num_springs(), std::numeric_limits<double>::infinity());
  // 12 edges from the hole toward the flaw, 1 us apart from 0 us: two edges at 1 us.
  ASSERT_EQ(open_line_at(
                model, 0.0, -17.0, -5.0, [](double x) { return -5.5 - x; }, &open_s),
            12);
  // Two halves that join at 30 us: 5 edges each, from 25 us at the ends; two edges at 26 us.
  ASSERT_EQ(
      open_line_at(
          model, -1.0, 5.0, 16.0, [](double x) { return 30.0 - std::abs(x - 10.5); }, &open_s),
      11);
  // One isolated edge (damage, not a crack of two edges), and a half-open edge (one semi-spring).
  ASSERT_EQ(open_line_at(
                model, -10.0, -15.0, -14.0, [](double) { return 3.0; }, &open_s),
            1);
  int half = -1;
  for_line_edges(model, 10.0, -15.0, -14.0, false, [&](int e, double) { half = e; });
  ASSERT_GE(half, 0);
  open_s[2 * half] = 2e-6;
  const auto table = edge_vertex_table(model);
  // Two edges (the grid's edges are 1 mm to rounding, either side of it).
  constexpr double kMin = 1.5e-3;
  const std::vector<double> length(model.edge_length.begin(), model.edge_length.end());

  const auto at_end = open_crack_chains(table, length, open_s, 1.0, kMin);
  ASSERT_EQ(at_end.size(), 2u);
  EXPECT_EQ(at_end[0].edges.size() + at_end[1].edges.size(), 23u);
  for (const auto& c : at_end) {
    EXPECT_TRUE(std::is_sorted(c.edges.begin(), c.edges.end()));
    EXPECT_NEAR(c.length_m, 1e-3 * static_cast<double>(c.edges.size()), 1e-9);
    // 12 edges: two at 1 us; 11 edges: each half two at 26 us.
    EXPECT_NEAR(c.formed_s, c.edges.size() == 12 ? 1e-6 : 26e-6, 1e-12);
  }
  // At 27 us the first crack is whole and the two halves are two cracks of three edges.
  const auto at_27 = open_crack_chains(table, length, open_s, 27e-6, kMin);
  ASSERT_EQ(at_27.size(), 3u);
  std::multiset<std::size_t> sizes;
  for (const auto& c : at_27) sizes.insert(c.edges.size());
  EXPECT_EQ(sizes, (std::multiset<std::size_t>{3, 3, 12}));
  // The counts agree with open_cracks() at the end (the final weights from the open times).
  std::vector<float> weight(model.num_springs(), 1.0f);
  for (int sp = 0; sp < model.num_springs(); ++sp) {
    if (std::isfinite(open_s[sp])) weight[sp] = 0.0f;
  }
  const OpenCracks counted = open_cracks(g, model, weight, 2e-3, 1e-3);
  int total = 0;
  for (const int n : counted.count) total += n;
  EXPECT_EQ(total, 2);
  // Without a minimum the isolated edge is a crack too, formed when it opened.
  const auto all = open_crack_chains(table, length, open_s, 1.0, 0.0);
  ASSERT_EQ(all.size(), 3u);
  bool isolated = false;
  for (const auto& c : all) isolated |= c.edges.size() == 1 && std::abs(c.formed_s - 3e-6) < 1e-12;
  EXPECT_TRUE(isolated);
  // Bad tables.
  EXPECT_THROW(open_crack_chains(table, length, {0.0}, 1.0, kMin), std::invalid_argument);
  EXPECT_THROW(open_crack_chains(table, length, open_s, 1.0, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace kolsky::solver
