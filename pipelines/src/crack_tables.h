#pragma once
// Internal: the two sides of the crack comparison (crack_comparison.h) as read from case files.
// Simulated: the mesh's edges as vertex pairs with each block's own node copies, the springs'
// open times and the frames' node displacements (/simulation, docs/case-file.md). Measured: the
// DIC's cracks (/dic/cracks, written by dic_crack_record.cc), each at the last frame it was seen.
#include <array>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/data/settings.h"

namespace kolsky::pipelines::detail {

struct SimulatedMesh {
  std::vector<double> node_x_m, node_y_m;         // reference positions of the block nodes
  std::vector<std::array<int, 3>> triangles;      // block node indices
  std::vector<std::array<int, 2>> edge_vertices;  // mesh vertices of each shared edge
  std::vector<std::array<int, 2>> edge_blocks;    // its two blocks
  std::vector<std::array<int, 4>> edge_nodes;     // block a's nodes at vertex 0, 1; block b's
  std::vector<double> edge_length_m;
  std::vector<double> open_time_s;   // per semi-spring
  std::vector<double> frame_time_s;  // requested times of the frames
};

// Throws data::CaseFileError naming the file and dataset when something is missing or the
// tables disagree.
SimulatedMesh read_simulated_mesh(const data::CaseReader& reader);
// Node displacements (m) of frame `frame` (0-based, /simulation/frames/NNNN/displacement).
void read_simulated_displacement(const data::CaseReader& reader, int frame,
                                 std::vector<double>* ux_m, std::vector<double>* uy_m);

struct DicVertex {
  double x_px = 0.0, y_px = 0.0, tangent_x = 1.0, tangent_y = 0.0;
  bool measured = false;
  double opening_px = 0.0, opening_sd_px = 0.0, sliding_px = 0.0;
};
struct DicCrack {
  int id = 0;
  int initiation_frame = 0;     // 0: never
  double initiation_s = 0.0;    // NaN: never or unknown
  int frame = 0;                // the last frame it was seen (1-based)
  std::vector<DicVertex> path;  // at that frame, in order
};

// Throws data::CaseFileError naming the file and dataset when /dic/cracks is absent or its
// tables disagree.
std::vector<DicCrack> read_dic_cracks(const data::CaseReader& reader);

}  // namespace kolsky::pipelines::detail
