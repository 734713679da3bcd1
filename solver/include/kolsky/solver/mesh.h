#pragma once
// Triangle mesh of a specimen (outline minus flaws) made through the gmsh C++ API.
// Specimen frame (data/specimen.h): x along the loading axis, incident bar at x_min.
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "kolsky/data/settings.h"
#include "kolsky/data/specimen.h"

namespace kolsky::solver {

enum class BoundaryTag : std::uint8_t {
  flaw,             // edge of a flaw (slot or hole)
  outline,          // outer boundary away from the bar ends
  incident_end,     // outer boundary facing the incident bar (may touch its platen)
  transmitted_end,  // outer boundary facing the transmitted bar
};

struct BoundaryEdge {
  int a = 0;  // vertex indices, ordered so that the material lies on the left of a -> b
  int b = 0;
  BoundaryTag tag = BoundaryTag::outline;
};

struct Mesh {
  std::vector<data::Point2> vertices;         // metres
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise vertex indices
  std::vector<BoundaryEdge> boundary_edges;
  // Outline vertices that may touch the incident / transmitted platen: those within
  // end_zone_fraction of the loaded length from x_min / x_max (all of a rectangle's end side).
  std::vector<int> incident_end_vertices;
  std::vector<int> transmitted_end_vertices;
  double x_min = 0.0;
  double x_max = 0.0;

  double min_edge_length() const;
  double max_edge_length() const;
  double area() const;
};

struct MeshOptions {
  bool verbose = false;             // gmsh terminal output
  std::filesystem::path msh_file;   // also write the gmsh mesh there when not empty
  double end_zone_fraction = 0.25;  // see Mesh::incident_end_vertices
};

// Meshes `specimen` with linear triangles of size at most settings.max_element_size_m, finer
// near flaws when settings.flaw_refinement_size_m > 0. Deterministic: one meshing thread and
// fixed gmsh options, so the same input gives the same mesh. Throws std::runtime_error when
// gmsh fails and data::InputError for unusable settings.
Mesh mesh_specimen(const data::Specimen& specimen, const data::MeshSettings& settings,
                   const MeshOptions& options = {});

}  // namespace kolsky::solver
