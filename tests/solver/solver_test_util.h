#pragma once
// Inputs shared by the solver tests: built in code, SI units.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "kolsky/data/bars.h"
#include "kolsky/data/material.h"
#include "kolsky/data/settings.h"
#include "kolsky/data/specimen.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"

namespace kolsky::solver::testing {

inline data::Material granite() {
  data::Material m;
  m.name = "granite";
  m.density_kg_m3 = 3310.0;
  m.youngs_modulus_Pa = 44.9e9;
  m.poisson_ratio = 0.22;
  m.tensile_strength_Pa = 12.8e6;
  return m;
}

inline data::Specimen rectangle(double length_m, double height_m, double thickness_m) {
  data::Specimen s;
  s.outline.shape = data::OutlineShape::rectangle;
  s.outline.length_m = length_m;
  s.outline.height_m = height_m;
  s.thickness_m = thickness_m;
  return s;
}

inline data::Specimen disc(double diameter_m, double thickness_m) {
  data::Specimen s;
  s.outline.shape = data::OutlineShape::disc;
  s.outline.diameter_m = diameter_m;
  s.thickness_m = thickness_m;
  return s;
}

// A structured mesh of nx x ny squares of side h from (x0, y0), two triangles each (the
// diagonal from the lower left corner), counter-clockwise.
inline Mesh square_grid(int nx, int ny, double h, double x0_m = 0.0, double y0_m = 0.0) {
  Mesh m;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) m.vertices.push_back({x0_m + i * h, y0_m + j * h});
  }
  auto v = [nx](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      m.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  }
  m.x_min = x0_m;
  m.x_max = x0_m + nx * h;
  return m;
}

inline data::MeshSettings mesh_settings(double size_m) {
  data::MeshSettings m;
  m.max_element_size_m = size_m;
  return m;
}

inline data::Bar steel_bar(double gauge_distance_m) {
  data::Bar b;
  b.length_m = 2.0;
  b.diameter_m = 0.075;
  b.youngs_modulus_Pa = 210e9;
  b.poisson_ratio = 0.3;
  b.density_kg_m3 = 7800.0;
  b.gauge_distance_m = gauge_distance_m;
  return b;
}

inline data::BarSetup steel_bars(double gauge_distance_m) {
  return {steel_bar(gauge_distance_m), steel_bar(gauge_distance_m)};
}

// SimulationResult::spring_open_time_s against the rest of the result: finite exactly where the
// final weight is 0, never before the semi-spring's crack event nor after the end of the run.
inline void expect_open_times_match_the_weights(const SimulationResult& r) {
  ASSERT_EQ(r.spring_open_time_s.size(), r.spring_weight.size());
  std::vector<double> onset(r.spring_weight.size(), std::numeric_limits<double>::infinity());
  for (const CrackEvent& ev : r.cracks) onset[ev.spring] = std::min(onset[ev.spring], ev.time_s);
  int open = 0;
  for (std::size_t sp = 0; sp < r.spring_weight.size(); ++sp) {
    const double t = r.spring_open_time_s[sp];
    ASSERT_EQ(std::isfinite(t), r.spring_weight[sp] == 0.0f) << "semi-spring " << sp;
    if (!std::isfinite(t)) continue;
    ++open;
    EXPECT_GE(t, onset[sp]) << "semi-spring " << sp;
    EXPECT_LE(t, r.end_time_s) << "semi-spring " << sp;
  }
  EXPECT_GT(open, 0) << "no semi-spring opened fully: the check checks nothing";
}

}  // namespace kolsky::solver::testing
