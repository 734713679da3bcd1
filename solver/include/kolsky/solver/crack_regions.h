#pragma once
// Crack regions T1-T5 of the study (PAPER.md "What the study reports", Fig. 9; docs/study.md
// "Crack regions"): a geometric classification of broken springs by the specimen's three
// features on the loading diameter, in the order the load meets them: the perpendicular
// crack-like flaw, the hole, the inclined crack-like flaw.
//
// With x_p, x_h, x_i the x of the three features' centres (specimen frame, x from the incident
// toward the transmitted bar), a broken spring at reference position (x, y) lies in
//   T1  x <  x_p                       loading (incident) end to the perpendicular flaw
//   T2  x_p <= x < x_h, d_p <= d_h     from the perpendicular flaw toward the hole
//   T3  x_p <= x < x_h, d_p >  d_h     from the hole back toward the perpendicular flaw
//   T4  x_h <= x < x_i                 hole to inclined flaw
//   T5  x >= x_i                       inclined flaw to the transmitted end
// d_p, d_h the distances to the boundaries of the perpendicular flaw and of the hole. T2 and T3
// share the ligament between the two features; which one a spring belongs to is the feature it
// is nearer to. The classification uses positions only, not the order in which springs broke.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "kolsky/data/specimen.h"
#include "kolsky/solver/fracture.h"
#include "kolsky/solver/model.h"

namespace kolsky::solver {

inline constexpr int kNumCrackRegions = 5;
// "T1" .. "T5" for region index 0 .. 4.
std::string crack_region_name(int region);

struct CrackRegionOptions {
  // Names of the features in the scenario ([[specimen.slot]] and [[specimen.ellipse]]).
  std::string perpendicular_flaw = "perpendicular_flaw";
  std::string hole = "hole";
  std::string inclined_flaw = "inclined_flaw";

  // False, with a message, for an empty name.
  bool validate(std::string* message) const;
};

// The features located in a specimen.
struct CrackRegionGeometry {
  double perpendicular_x_m = 0.0, hole_x_m = 0.0, inclined_x_m = 0.0;
  // Closed polygons of the three features.
  std::vector<data::Point2> perpendicular_boundary, hole_boundary, inclined_boundary;
};

// Throws data::InputError when a named feature is missing, is of the wrong kind (the flaws
// must be slots, the hole an ellipse or a slot), or the three are not in the order
// perpendicular flaw, hole, inclined flaw along +x.
CrackRegionGeometry crack_region_geometry(const data::Specimen& specimen,
                                          const CrackRegionOptions& options = {});

// Region index 0 .. 4 (T1 .. T5) of a point.
int crack_region(const CrackRegionGeometry& geometry, data::Point2 p);

struct CrackRegionCounts {
  std::array<int, kNumCrackRegions> tension{};  // broken springs per region, by mode
  std::array<int, kNumCrackRegions> shear{};
  std::array<double, kNumCrackRegions> first_time_s{};  // NaN where none broke

  int total(int region) const { return tension[region] + shear[region]; }
  int total() const;
};

CrackRegionCounts count_crack_regions(const CrackRegionGeometry& geometry,
                                      const std::vector<CrackEvent>& cracks);

// Crack length per region, which unlike the counts does not scale with the element size: a
// broken semi-spring stands for half of its edge (Model::edge_length; the two semi-springs of
// an edge sit on its two halves), placed by the event's position as in count_crack_regions().
// `open_m` takes those whose weight at the end (SimulationResult::spring_weight, 1 - damage) is
// 0: fully open cracks with no cohesion left; the rest still carry a cohesive traction.
struct CrackRegionLengths {
  std::array<double, kNumCrackRegions> broken_m{};
  std::array<double, kNumCrackRegions> open_m{};
};
// Throws std::invalid_argument when `final_weight` does not hold one weight per semi-spring of
// `model` or an event's spring is not one of its semi-springs.
CrackRegionLengths crack_region_lengths(const CrackRegionGeometry& geometry, const Model& model,
                                        const std::vector<CrackEvent>& cracks,
                                        const std::vector<float>& final_weight);

// Open cracks: the connected chains of fully open edges (both semi-springs at weight 0 at the
// end: no cohesion left along the whole edge) joined at shared mesh vertices, so that a branched
// crack is one crack and two chains that share no vertex are two. A crack's length is the sum of
// its edges' reference lengths; it belongs to the region holding the largest part of that
// length (each edge placed by its midpoint as crack_region() places a point; ties to the lower
// region). Only cracks at least `min_length_m` long count (isolated open edges are damage, not
// a crack). Unlike CrackRegionLengths this separates one crack from another.
// Coalescence (PAPER.md's shielding and "T2 no longer stops at the hole"): a crack reaches a
// feature when one of its vertices lies within `link_reach_m` of the feature's boundary
// (CrackRegionGeometry's polygons, so a feature removed from the mesh keeps its outline); a crack
// that reaches two features links them. A chain cannot cross the hole (no edges there): cracks
// on its two sides that end at the hole are two cracks, each linking the hole to a flaw, unless
// they share a vertex on its boundary. So with the hole, flaw to flaw counts only a crack that
// passes beside the hole (or one joined at its boundary), not coalescence through it.
struct OpenCrackLinks {
  int perpendicular_hole = 0;      // cracks that reach the perpendicular flaw and the hole
  int hole_inclined = 0;           // the hole and the inclined flaw
  int perpendicular_inclined = 0;  // both flaws: flaw-to-flaw coalescence by one crack
};
struct OpenCracks {
  std::array<int, kNumCrackRegions> count{};         // cracks per region
  std::array<double, kNumCrackRegions> longest_m{};  // the longest one's length, 0 when none
  OpenCrackLinks links;
  // Length of all fully open edges per region (each by its midpoint), whatever their chain's
  // length: unlike the counts it never falls as cracks join.
  std::array<double, kNumCrackRegions> open_length_m{};
};
// Throws std::invalid_argument when `final_weight` does not hold one weight per semi-spring of
// `model`, or `min_length_m` or `link_reach_m` is negative or not finite.
OpenCracks open_cracks(const CrackRegionGeometry& geometry, const Model& model,
                       const std::vector<float>& final_weight, double min_length_m,
                       double link_reach_m);

// open_cracks() at each of `times_s` (ascending; s), as the cracks grow through the run: at time
// t the open edges are those whose two semi-springs' open times (SimulationResult::
// spring_open_time_s: when the weight reached 0) are both at or before t. At the end of the run
// these are open_cracks()'s from the final weights. Throws std::invalid_argument as
// open_crack_link_times() does, and when `times_s` is not in ascending order.
std::vector<OpenCracks> open_crack_history(const CrackRegionGeometry& geometry, const Model& model,
                                           const std::vector<double>& open_time_s,
                                           const std::vector<double>& times_s, double min_length_m,
                                           double link_reach_m);

// When the links first form, as the open cracks grow through the run: an edge is open from the
// later of its two semi-springs' open times (SimulationResult::spring_open_time_s: when the
// weight reached 0), and a link forms when a crack of the edges open by then first reaches both
// features (as in open_cracks()) at a length of at least `min_length_m`. At the end of the run
// these are open_cracks()'s cracks, so a link counted there has a finite time here, and one
// that never formed +infinity.
struct OpenCrackLinkTimes {
  double perpendicular_hole_s = std::numeric_limits<double>::infinity();
  double hole_inclined_s = std::numeric_limits<double>::infinity();
  double perpendicular_inclined_s = std::numeric_limits<double>::infinity();
};
// Throws std::invalid_argument when `open_time_s` does not hold one time per semi-spring of
// `model`, or `min_length_m` or `link_reach_m` is negative or not finite.
OpenCrackLinkTimes open_crack_link_times(const CrackRegionGeometry& geometry, const Model& model,
                                         const std::vector<double>& open_time_s,
                                         double min_length_m, double link_reach_m);

// The open cracks themselves, as open_cracks() and open_crack_history() chain them, for code that
// has the mesh as tables rather than a Model (the case file's /simulation/mesh and /springs, e.g.
// the comparison with DIC's cracks): edge e joins mesh vertices edge_vertices[e] and is
// reference-long edge_length_m[e]; its semi-springs 2 e and 2 e + 1 opened at open_time_s (as
// SimulationResult::spring_open_time_s: +infinity for never). At `time_s` the open edges are
// those whose two semi-springs both opened at or before it; they are joined at shared vertices
// (a branched crack is one chain), and only chains at least `min_length_m` long are kept, in
// the order of their smallest edge. `formed_s` is when the chain first held a connected part
// of open edges at least `min_length_m` long (the edges' open times, as
// open_crack_link_times() grows cracks): its initiation as a crack, at or before `time_s`.
struct OpenCrackChain {
  std::vector<int> edges;  // ascending
  double length_m = 0.0;
  double formed_s = 0.0;
};
// Throws std::invalid_argument when the table sizes disagree (one length and two open times per
// edge), a vertex is negative, or `min_length_m` is negative or not finite.
std::vector<OpenCrackChain> open_crack_chains(const std::vector<std::array<int, 2>>& edge_vertices,
                                              const std::vector<double>& edge_length_m,
                                              const std::vector<double>& open_time_s, double time_s,
                                              double min_length_m);

}  // namespace kolsky::solver
