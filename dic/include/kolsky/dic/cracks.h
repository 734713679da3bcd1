#pragma once
// Cracks measured from DIC (issue 22, point 3; docs/dic.md "Cracks"). The crack sites of the
// discontinuity pass (CrackSite: where a subset was found split by a jump) are chained into
// paths; along each path, the opening (normal) and sliding (tangential) displacement across
// the crack is measured from the two sides' fields, with an uncertainty from the two sides'
// point scatter. Over a sequence, paths are followed from frame to frame (CrackTracker): each
// crack's initiation is the first frame where it opens beyond a threshold set from the
// measured noise, and its tips are recorded per frame. Image coordinates in px of the first
// reference (x right, y down).
#include <optional>
#include <string>
#include <vector>

#include "kolsky/dic/correlate.h"
#include "kolsky/dic/speckle.h"

namespace kolsky::dic {

struct CrackOptions {
  // Sites closer than this (0: 2 grid steps + 1 px) and with normals within link_angle_deg of
  // each other belong to one crack; a crack needs min_sites sites.
  double link_distance_px = 0.0;
  double link_angle_deg = 40.0;
  int min_sites = 3;
  // Path vertices every vertex_spacing_px along the crack (0: one grid step).
  double vertex_spacing_px = 0.0;
  // The two sides' fields at a vertex are fitted (constant plus gradient) over the valid
  // points within side_reach_px of the vertex on each side (0: 2 subset radii), and within
  // half of that along the crack.
  double side_reach_px = 0.0;
  // A crack has initiated when some vertex's jump exceeds both initiation_sigma standard
  // deviations of its measurement and min_initiation_jump_px.
  double initiation_sigma = 3.0;
  double min_initiation_jump_px = 0.1;
  // A path continues a track when its mean distance to the track's last path is below this
  // (0: 2 grid steps + subset radius / 2).
  double match_distance_px = 0.0;
  bool validate(std::string* error) const;
};

struct CrackVertex {
  double x_px = 0, y_px = 0;
  double tangent_x = 1, tangent_y = 0;  // along the path, in vertex order
  // Left-side field minus right-side field (left: the side the normal n = (-t_y, t_x) points
  // to), resolved along n (opening, positive when the faces separate) and along t (sliding).
  double opening_px = 0, sliding_px = 0;
  double opening_sd_px = 0, sliding_sd_px = 0;
  bool measured = false;  // false when a side had too few valid points to fit
};

struct CrackPath {
  std::vector<CrackVertex> vertices;
  double length_px = 0.0;
  int sites = 0;
  // Largest |jump| over the measured vertices and its standard deviation there.
  double max_jump_px = 0.0;
  double max_jump_sd_px = 0.0;
};

// Chains `sites` (in the coordinates of `grid`) into paths and measures them on the field
// `point` (displacement of each grid point, nullopt where invalid). subset_radius_px sets the
// default reaches. Throws std::invalid_argument when options.validate() fails.
std::vector<CrackPath> measure_cracks(const Grid& grid,
                                      const std::vector<std::optional<Displacement>>& point,
                                      const std::vector<CrackSite>& sites, int subset_radius_px,
                                      const CrackOptions& options = {});

// One crack followed over frames.
struct CrackTrack {
  int id = 0;  // 1-based, in order of first appearance
  int first_frame = 0;
  std::optional<int> initiation_frame;  // first frame it opened beyond its threshold
  std::optional<double> initiation_time_s;
  double threshold_px = 0.0;  // the jump it had to exceed at initiation
  struct Seen {
    int frame = 0;
    double time_s = 0.0;
    CrackPath path;
  };
  std::vector<Seen> history;
};

class CrackTracker {
 public:
  CrackTracker(const Grid& grid, int subset_radius_px, const CrackOptions& options = {});
  // Adds the paths of one frame (frame numbers increasing; time_s may be NaN when unknown).
  // Returns the track id of each path.
  std::vector<int> add(int frame, double time_s, const std::vector<CrackPath>& paths);
  const std::vector<CrackTrack>& tracks() const { return tracks_; }

 private:
  double match_distance_px_ = 0.0;
  CrackOptions options_;
  std::vector<CrackTrack> tracks_;
};

// Mean distance from the vertices of `a` to the polyline of `b` (px).
double mean_path_distance(const CrackPath& a, const CrackPath& b);
// Largest distance from the vertices of `a` to the polyline of `b` (px).
double max_path_distance(const CrackPath& a, const CrackPath& b);

}  // namespace kolsky::dic
