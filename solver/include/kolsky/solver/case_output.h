#pragma once
// The solver's part of the case file (docs/solver.md, "Case file"): /simulation, with an XDMF
// sidecar for ParaView, and helpers that set a run up from a scenario.
//
// /simulation/mesh        nodes (block nodes, 3 per block, m), triangles (node indices),
//                         vertices and vertex_triangles (the shared gmsh mesh), node_vertex,
//                         boundary_edges (vertex pairs) with boundary_tags (0 flaw, 1 outline,
//                         2 incident end, 3 transmitted end)
// /simulation/springs     edge_blocks, edge_length (m), normal (unit), kn, ks (N/m), intact
// /simulation/frames      time (s, requested), sample_time (s, of the step),
//                         NNNN/displacement and NNNN/velocity (per node, x y), NNNN/stress
//                         (per block, xx yy xy, Pa, tension positive), NNNN/broken (per
//                         block, fraction of the semi-springs on its edges broken)
// /simulation/energy      time, kinetic, block_strain, spring, contact, work_bars, damping,
//                         fracture (J)
// /simulation/cracks      one row per broken semi-spring in time order: spring (index),
//                         time (s), position (x y, m, reference), mode (1 tension, 2 shear),
//                         normal_stress, shear_stress, pressure (Pa, at the break), energy (J)
// /simulation/gauges      time, incident, transmitted: strain in the gauge's own sense
//                         (tension positive, as a real gauge reads: compression is negative)
// /simulation/faces       time, incident, reflected, transmitted: bar strains at the faces
//                         (compression positive, bar_coupling.h)
// /simulation/platens     time, incident_position, transmitted_position (m),
//                         incident_force, transmitted_force (N, compression positive)
#include <filesystem>

#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/scenario.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"

namespace kolsky::solver {

// Options of a run of `scenario`: end time, frame times (data::output_times_s), gauge sampling,
// platens on both bars.
SimulationOptions scenario_simulation_options(const data::Scenario& scenario);

// Writes /simulation/mesh (and /simulation/springs) only; used by `kolsky mesh`.
void write_mesh_case(const std::filesystem::path& case_path, const Mesh& mesh, const Model& model);
void write_mesh_case(data::CaseTransaction& transaction, const Mesh& mesh, const Model& model);

// Writes the whole /simulation group of a run (the path form is a transaction of its own; the
// transaction form lets /setup and /simulation land together).
void write_simulation_case(const std::filesystem::path& case_path, const Mesh& mesh,
                           const Model& model, const SimulationResult& result);
void write_simulation_case(data::CaseTransaction& transaction, const Mesh& mesh, const Model& model,
                           const SimulationResult& result);

// The XDMF sidecar of /simulation/frames beside the case file: CASE.simulation.xdmf.
std::filesystem::path simulation_xdmf_path(const std::filesystem::path& case_path);
void write_simulation_xdmf(const std::filesystem::path& case_path, const Model& model,
                           const SimulationResult& result);

}  // namespace kolsky::solver
