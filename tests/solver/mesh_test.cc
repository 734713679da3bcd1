// Meshing through gmsh: geometry, orientation, boundary tags, refinement, reproducibility.
#include "kolsky/solver/mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "kolsky/data/error.h"
#include "kolsky/data/geometry.h"
#include "kolsky/data/units.h"
#include "solver_test_util.h"
#include "test_support.h"

namespace kolsky::solver {
namespace {

using data::units::pi;

data::Specimen flawed_disc() {
  data::Specimen s = testing::disc(0.075, 0.025);
  data::SlotFlaw perpendicular;
  perpendicular.name = "perpendicular";
  perpendicular.centre_m = {-0.018, 0.0};
  perpendicular.length_m = 0.015;
  perpendicular.width_m = 0.001;
  perpendicular.angle_rad = 0.5 * pi;
  data::EllipseFlaw hole;
  hole.name = "hole";
  hole.axis_1_m = 0.010;
  hole.axis_2_m = 0.006;
  hole.angle_rad = 0.5 * pi;
  data::SlotFlaw inclined = perpendicular;
  inclined.name = "inclined";
  inclined.centre_m = {0.018, 0.0};
  inclined.angle_rad = 60.0 * data::units::deg;
  inclined.ends = data::SlotEnds::square;
  s.flaws = {perpendicular, hole, inclined};
  return s;
}

// Exact area: disc minus stadium (rounded slot), ellipse and rectangle (square slot).
double flawed_disc_area() {
  const double r = 0.0375, w = 0.001, len = 0.015;
  const double stadium = (len - w) * w + pi * 0.25 * w * w;
  return pi * r * r - stadium - pi * 0.005 * 0.003 - len * w;
}

TEST(Mesh, FlawedDiscHasTheExactAreaAndNoTriangleInAFlaw) {
  constexpr double kAreaTolerance = 2e-3;  // chord error of 1 mm segments on the curves
  const data::Specimen s = flawed_disc();
  const Mesh mesh = mesh_specimen(s, testing::mesh_settings(1e-3));
  ASSERT_GT(mesh.triangles.size(), 5000u);
  EXPECT_NEAR(mesh.area() / flawed_disc_area(), 1.0, kAreaTolerance);
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.vertices[t[0]];
    const auto& b = mesh.vertices[t[1]];
    const auto& c = mesh.vertices[t[2]];
    EXPECT_GT((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y), 0.0);
    const data::Point2 centroid{(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3};
    for (const auto& flaw : s.flaws) EXPECT_FALSE(data::inside_flaw(flaw, centroid));
  }
  // gmsh's size is a target edge length: the mean stays below it, single edges exceed it.
  double sum = 0.0;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      sum += std::hypot(mesh.vertices[t[(k + 1) % 3]].x - mesh.vertices[t[k]].x,
                        mesh.vertices[t[(k + 1) % 3]].y - mesh.vertices[t[k]].y);
    }
  }
  EXPECT_LE(sum / (3.0 * mesh.triangles.size()), 1e-3);
  EXPECT_LE(mesh.max_edge_length(), 1.5e-3);
}

TEST(Mesh, BoundaryTagsMarkTheBarEnds) {
  const Mesh mesh =
      mesh_specimen(testing::rectangle(0.02, 0.01, 0.01), testing::mesh_settings(1e-3));
  int incident = 0, transmitted = 0, outline = 0, flaw = 0;
  double incident_length = 0.0;
  for (const auto& e : mesh.boundary_edges) {
    const auto& a = mesh.vertices[e.a];
    const auto& b = mesh.vertices[e.b];
    switch (e.tag) {
      case BoundaryTag::incident_end:
        ++incident;
        EXPECT_NEAR(a.x, -0.01, 1e-12);
        EXPECT_NEAR(b.x, -0.01, 1e-12);
        incident_length += std::abs(b.y - a.y);
        break;
      case BoundaryTag::transmitted_end:
        ++transmitted;
        EXPECT_NEAR(a.x, 0.01, 1e-12);
        break;
      case BoundaryTag::outline:
        ++outline;
        break;
      case BoundaryTag::flaw:
        ++flaw;
        break;
    }
  }
  EXPECT_GT(incident, 0);
  EXPECT_GT(transmitted, 0);
  EXPECT_GT(outline, 0);
  EXPECT_EQ(flaw, 0);
  EXPECT_NEAR(incident_length, 0.01, 1e-12);
  EXPECT_EQ(mesh.incident_end_vertices.size(), static_cast<std::size_t>(incident + 1));
  EXPECT_DOUBLE_EQ(mesh.x_min, -0.01);
  EXPECT_DOUBLE_EQ(mesh.x_max, 0.01);
}

TEST(Mesh, SameInputGivesTheSameMesh) {
  const data::Specimen s = flawed_disc();
  const Mesh a = mesh_specimen(s, testing::mesh_settings(2e-3));
  const Mesh b = mesh_specimen(s, testing::mesh_settings(2e-3));
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t k = 0; k < a.vertices.size(); ++k) {
    EXPECT_EQ(a.vertices[k].x, b.vertices[k].x);
    EXPECT_EQ(a.vertices[k].y, b.vertices[k].y);
  }
  for (std::size_t k = 0; k < a.triangles.size(); ++k) EXPECT_EQ(a.triangles[k], b.triangles[k]);
}

TEST(Mesh, RefinementMakesElementsSmallerNearFlaws) {
  const data::Specimen s = flawed_disc();
  data::MeshSettings settings = testing::mesh_settings(2e-3);
  const Mesh coarse = mesh_specimen(s, settings);
  settings.flaw_refinement_size_m = 0.5e-3;
  settings.flaw_refinement_distance_m = 4e-3;
  const Mesh fine = mesh_specimen(s, settings);
  auto mean_flaw_edge = [](const Mesh& mesh, int* count) {
    double sum = 0.0;
    for (const auto& e : mesh.boundary_edges) {
      if (e.tag != BoundaryTag::flaw) continue;
      sum += std::hypot(mesh.vertices[e.b].x - mesh.vertices[e.a].x,
                        mesh.vertices[e.b].y - mesh.vertices[e.a].y);
      ++*count;
    }
    return *count > 0 ? sum / *count : 0.0;
  };
  int nc = 0, nf = 0;
  const double coarse_edge = mean_flaw_edge(coarse, &nc);
  const double fine_edge = mean_flaw_edge(fine, &nf);
  ASSERT_GT(nc, 0);
  ASSERT_GT(nf, 0);
  EXPECT_LT(fine_edge, 0.35 * coarse_edge);
  EXPECT_LT(fine_edge, 0.7e-3);
  EXPECT_GT(fine.triangles.size(), coarse.triangles.size());
}

TEST(Mesh, WritesTheGmshFileWhenAsked) {
  kolsky::testing::ScratchDir dir("solver-mesh");
  MeshOptions options;
  options.msh_file = dir.path() / "disc.msh";
  mesh_specimen(testing::disc(0.02, 0.01), testing::mesh_settings(2e-3), options);
  EXPECT_TRUE(std::filesystem::exists(options.msh_file));
  EXPECT_GT(std::filesystem::file_size(options.msh_file), 1000u);
}

TEST(Mesh, RefusesANonPositiveElementSize) {
  EXPECT_THROW(mesh_specimen(testing::disc(0.02, 0.01), testing::mesh_settings(0.0)),
               data::InputError);
}

}  // namespace
}  // namespace kolsky::solver
