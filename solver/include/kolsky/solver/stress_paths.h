#pragma once
// Stress sampled along polylines (the study's Figs. 7 and 8, docs/fracture.md "Stress paths"):
// N points evenly spaced by arc length along a polyline in the specimen frame; at each point
// the stress of the block containing it (blocks are constant-strain) gives
//   maximum principal stress  sigma_1 = (s_xx + s_yy) / 2 + R,
//   maximum shear stress      tau_max = R = sqrt(((s_xx - s_yy) / 2)^2 + s_xy^2),
// the in-plane values (Eq. 3 with sigma_1, sigma_3 the in-plane principal stresses), tension
// positive. A point in no block (in a flaw) takes the block whose centroid is nearest.
#include <filesystem>
#include <string>
#include <vector>

#include "kolsky/data/case_transaction.h"
#include "kolsky/data/settings.h"
#include "kolsky/data/specimen.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"

namespace kolsky::solver {

struct StressPath {
  std::string name;
  std::vector<data::Point2> points;  // the sample points (m)
  std::vector<int> block;            // block sampled at each point
};

// `count` >= 2 points evenly spaced by arc length from the polyline's first vertex to its
// last. Throws data::InputError for fewer than two vertices, a zero-length polyline or
// count < 2.
std::vector<data::Point2> points_along(const std::vector<data::Point2>& polyline, int count);

// The path along one face of slot `slot`, tip to tip, offset from the slot's axis by half
// its width plus `clearance_m` on the side of +normal (normal = (-sin a, cos a)) when side > 0,
// else on the other side. Points 1 and `count` lie abreast of the two tips.
std::vector<data::Point2> slot_face_polyline(const data::SlotFlaw& slot, int side,
                                             double clearance_m);

// Locates the points of a path in the model's reference configuration.
StressPath locate_path(const Model& model, std::string name,
                       const std::vector<data::Point2>& points);

struct PathSample {
  std::vector<double> max_principal_Pa;
  std::vector<double> max_shear_Pa;
};

// Samples the block stresses (per block, Pa) at the path's points.
PathSample sample_path(const StressPath& path, const double* sxx, const double* syy,
                       const double* sxy);

// The sample points of a scenario's `[[stress_path]]`: `spec.count` points by arc length along
// its polyline, or along the named slot's long axis from tip to tip (Point 1 at the tip at
// centre - L/2 (cos a, sin a), Point N at the other), shifted by spec.offset_m along the slot's
// normal (-sin a, cos a). Throws data::InputError for an unknown slot.
std::vector<data::Point2> stress_path_points(const data::StressPathSpec& spec,
                                             const data::Specimen& specimen);

// One path sampled at every output frame. Row f of the F x N matrices (row-major in the
// vectors: value of frame f at point k is [f * N + k]) belongs to frame_time_s[f].
struct StressPathSeries {
  std::string name;
  std::vector<data::Point2> points;  // m
  std::vector<int> block;
  std::vector<double> frame_time_s;  // requested frame times
  std::vector<double> max_principal_Pa;
  std::vector<double> max_shear_Pa;

  int num_points() const { return static_cast<int>(points.size()); }
  int num_frames() const { return static_cast<int>(frame_time_s.size()); }
  double max_principal(int frame, int point) const {
    return max_principal_Pa[static_cast<std::size_t>(frame) * points.size() + point];
  }
  double max_shear(int frame, int point) const {
    return max_shear_Pa[static_cast<std::size_t>(frame) * points.size() + point];
  }
};

// Samples every path at every frame, from the frames' block stresses (sample_path).
std::vector<StressPathSeries> sample_stress_paths(const std::vector<StressPath>& paths,
                                                  const std::vector<Frame>& frames);

// Locates and samples the scenario's paths in a finished run.
std::vector<StressPathSeries> scenario_stress_paths(const std::vector<data::StressPathSpec>& specs,
                                                    const data::Specimen& specimen,
                                                    const Model& model,
                                                    const std::vector<Frame>& frames);

// The largest sigma_1 and the largest tau_max of one path over the frames whose time is before
// `before_s` (all frames for +inf), and where each sits: the point (1..N, as the study numbers
// them, Point 1 at the path's first vertex) and the frame time. Ties go to the earlier frame,
// then the lower point. With no frame in the window, `frames` is 0, the points 0 and the values
// NaN.
struct StressPathPeak {
  int frames = 0;  // frames in the window
  double max_principal_Pa = 0.0, principal_time_s = 0.0;
  int principal_point = 0;
  double max_shear_Pa = 0.0, shear_time_s = 0.0;
  int shear_point = 0;
};
StressPathPeak stress_path_peak(const StressPathSeries& series, double before_s);

// Distance from q to the polyline through the path's points (m).
double distance_to_path(const StressPathSeries& series, data::Point2 q);

// The time of the first crack whose reference position lies within `distance_m` of the path
// (distance_to_path), +inf when none does. The window before it is the path's pre-failure
// window (docs/study.md "Stress paths before failure").
double first_crack_near_path(const StressPathSeries& series, const std::vector<CrackEvent>& cracks,
                             double distance_m);

// How far the rock on the far side of a path's flaw lies from the path: for a `from_flaw`
// path, |offset| plus the slot's half width (its far face); 0 for a polyline. Throws
// data::InputError for an unknown slot.
double stress_path_flaw_reach_m(const data::StressPathSpec& spec, const data::Specimen& specimen);

// Writes /simulation/stress_paths/<name>/{points_m, frame_time_s, max_principal_stress_Pa,
// max_shear_stress_Pa} (docs/case-file.md) into an existing case file, after
// write_simulation_case (which replaces /simulation). Nothing is written for no paths.
void write_stress_paths_case(const std::filesystem::path& case_path,
                             const std::vector<StressPathSeries>& series);
// The same inside a transaction, after write_simulation_case(transaction, ...).
void write_stress_paths_case(data::CaseTransaction& transaction,
                             const std::vector<StressPathSeries>& series);

// One CSV per path, DIR/<name>.csv: time_s, point (1..N), x_mm, y_mm, max_principal_MPa,
// max_shear_MPa; one row per frame and point. Creates DIR. Returns the files written.
std::vector<std::filesystem::path> write_stress_paths_csv(
    const std::filesystem::path& dir, const std::vector<StressPathSeries>& series);

}  // namespace kolsky::solver
