#pragma once
// Specimen geometry: a disc or rectangle outline minus flaws. SI units, specimen frame:
// origin at the outline's centre, x along the loading axis (incident -> transmitted bar),
// y across it; angles counter-clockwise from +x.
#include <string>
#include <variant>
#include <vector>

namespace kolsky::data {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

enum class OutlineShape { disc, rectangle };

struct Outline {
  OutlineShape shape = OutlineShape::disc;
  double diameter_m = 0.0;  // disc
  double length_m = 0.0;    // rectangle, along x (the loading axis)
  double height_m = 0.0;    // rectangle, along y
  // Extent of the specimen along the loading axis: L_s of Eqs. (12)-(13).
  double loaded_length_m() const;
};

enum class SlotEnds { rounded, square };

// A straight crack-like flaw: a slot of given length (tip to tip) and width.
struct SlotFlaw {
  std::string name;
  Point2 centre_m;
  double length_m = 0.0;
  double width_m = 0.0;
  double angle_rad = 0.0;  // of the slot's long axis to the loading axis
  SlotEnds ends = SlotEnds::rounded;
};

// An elliptical hole with full axes axis_1 (along the rotated x) and axis_2.
struct EllipseFlaw {
  std::string name;
  Point2 centre_m;
  double axis_1_m = 0.0;
  double axis_2_m = 0.0;
  double angle_rad = 0.0;
};

using Flaw = std::variant<SlotFlaw, EllipseFlaw>;

struct Specimen {
  Outline outline;
  double thickness_m = 0.0;
  std::vector<Flaw> flaws;

  double area_m2() const;  // outline area without flaws
  // Cross-section A_s used in Eq. (11): thickness times the outline's extent across the load
  // (diameter for a disc, height for a rectangle).
  double cross_section_m2() const;
};

const std::string& flaw_name(const Flaw& flaw);

}  // namespace kolsky::data
