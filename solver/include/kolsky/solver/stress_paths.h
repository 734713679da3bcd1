#pragma once
// Stress sampled along polylines (the study's Figs. 7 and 8, docs/fracture.md "Stress paths"):
// N points evenly spaced by arc length along a polyline in the specimen frame; at each point
// the stress of the block containing it (blocks are constant-strain) gives
//   maximum principal stress  sigma_1 = (s_xx + s_yy) / 2 + R,
//   maximum shear stress      tau_max = R = sqrt(((s_xx - s_yy) / 2)^2 + s_xy^2),
// the in-plane values (Eq. 3 with sigma_1, sigma_3 the in-plane principal stresses), tension
// positive. A point in no block (in a flaw) takes the block whose centroid is nearest.
#include <string>
#include <vector>

#include "kolsky/data/specimen.h"
#include "kolsky/solver/model.h"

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

}  // namespace kolsky::solver
