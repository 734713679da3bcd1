#pragma once
// Point-in-region tests and boundary polygons of the specimen, shared by mesher, DIC masks,
// synthetic images and scenario validation.
#include <vector>

#include "kolsky/data/specimen.h"

namespace kolsky::data {

// Closed boundary polygon (counter-clockwise, first point not repeated) approximating the flaw
// with chord error no larger than max_chord_error_m.
std::vector<Point2> flaw_polygon(const Flaw& flaw, double max_chord_error_m);
std::vector<Point2> outline_polygon(const Outline& outline, double max_chord_error_m);

bool inside_outline(const Outline& outline, Point2 p);
bool inside_flaw(const Flaw& flaw, Point2 p);
// In the material: inside the outline and outside every flaw.
bool inside_material(const Specimen& specimen, Point2 p);

bool polygons_intersect(const std::vector<Point2>& a, const std::vector<Point2>& b);

}  // namespace kolsky::data
