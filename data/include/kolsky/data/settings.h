#pragma once
// Mesh, camera and output settings of a scenario. SI units.
#include <string>
#include <vector>

#include "kolsky/data/specimen.h"

namespace kolsky::data {

enum class PlaneModel { plane_stress, plane_strain };

struct MeshSettings {
  double max_element_size_m = 1e-3;
  // Element size at flaw boundaries, <= 0 for none; grows to max_element_size_m over
  // flaw_refinement_distance_m.
  double flaw_refinement_size_m = 0.0;
  double flaw_refinement_distance_m = 0.0;
  PlaneModel plane = PlaneModel::plane_stress;
  // Multipliers on the continuum-matched spring stiffness (docs/solver.md).
  double spring_normal_stiffness_factor = 1.0;
  double spring_shear_stiffness_factor = 1.0;
  // Semi-spring position: fraction of the edge from its vertex toward the edge centre.
  double semi_spring_fraction = 0.05;
};

// Camera filming the specimen face. Image x to the right along +x of the specimen frame,
// image y downward (specimen y upward).
struct Camera {
  double frame_rate_Hz = 5e5;
  int frame_count = 180;
  double first_frame_time_s = 0.0;  // time of frame 0 on the gauge clock (t = 0 at arrival)
  double pixel_size_m = 1e-4;       // object-space size of one pixel
  int width_px = 924;
  int height_px = 768;
  Point2 specimen_centre_px{462.0, 384.0};  // where the specimen frame's origin sits
  int bit_depth = 10;
  double noise_fraction = 0.01;  // Gaussian noise std as a fraction of full scale

  double frame_time_s(int frame) const { return first_frame_time_s + frame / frame_rate_Hz; }
};

// A stress path (the study's Figs. 7 and 8; docs/scenario-format.md `[[stress_path]]`): `count`
// points evenly spaced by arc length along `polyline_m`, or, when `from_flaw` names a slot,
// along that slot's long axis from tip to tip (Points 1 and `count` at the tips), shifted by
// `offset_m` along the slot's normal (-sin a, cos a).
struct StressPathSpec {
  std::string name;
  std::vector<Point2> polyline_m;  // empty when from_flaw is set
  std::string from_flaw;
  double offset_m = 0.0;
  int count = 11;
};

struct OutputSettings {
  double end_time_s = 0.0;
  std::vector<double> extra_times_s;  // written besides the camera frame times
  double gauge_sample_interval_s = 1e-7;
};

}  // namespace kolsky::data
