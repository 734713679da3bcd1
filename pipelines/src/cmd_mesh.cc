// `kolsky mesh S.toml --out CASE.h5 [--msh FILE.msh]`: mesh the scenario's specimen with gmsh
// and write /setup and /simulation/mesh.
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"
#include "kolsky/data/physical_ranges.h"
#include "kolsky/data/scenario.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "output_checks.h"

namespace kolsky::pipelines {
namespace {

struct MeshArgs {
  std::string scenario;
  std::string out;
  std::string msh;
  double element_size_mm = 0.0;
  bool verbose = false;
};

void run_mesh(const MeshArgs& a) {
  data::Scenario s = data::load_scenario(a.scenario);
  check_finite_flag(a.element_size_mm, "--element-size-mm");
  data::check_output_path(a.out, "--out");
  data::check_not_an_input(a.out, "--out", {{a.scenario, "the scenario"}});
  if (!a.msh.empty()) {
    data::check_output_path(a.msh, "--msh");
    data::check_not_an_input(a.msh, "--msh", {{a.scenario, "the scenario"}, {a.out, "--out"}});
  }
  if (a.element_size_mm < 0.0) {
    throw data::InputError("", 0, "--element-size-mm", "must be positive");
  }
  if (a.element_size_mm > 0.0) s.mesh.max_element_size_m = a.element_size_mm * 1e-3;
  data::check_mesh_budget(s.specimen, s.mesh,
                          a.element_size_mm > 0.0 ? "--element-size-mm" : a.scenario);
  solver::MeshOptions mo;
  mo.verbose = a.verbose;
  mo.msh_file = a.msh;
  const solver::Mesh mesh = solver::mesh_specimen(s.specimen, s.mesh, mo);
  const solver::Model model = solver::build_model(mesh, s.material, s.mesh, s.specimen.thickness_m);
  data::CaseTransaction transaction(a.out);  // /setup with /simulation
  data::write_setup(transaction, s);
  solver::write_mesh_case(transaction, mesh, model);
  transaction.commit();
  std::cout << "mesh: " << mesh.triangles.size() << " triangles (blocks), " << mesh.vertices.size()
            << " vertices, " << model.num_edges << " shared edges (" << model.num_springs()
            << " semi-springs), edge length " << mesh.min_edge_length() * 1e3 << " to "
            << mesh.max_edge_length() * 1e3 << " mm -> " << a.out << "\n";
  if (!a.msh.empty()) std::cout << "gmsh mesh -> " << a.msh << "\n";
}

}  // namespace

void add_mesh_command(CLI::App& app) {
  auto args = std::make_shared<MeshArgs>();
  auto* cmd = app.add_subcommand("mesh", "Mesh a scenario's specimen (gmsh) into a case file");
  cmd->add_option("SCENARIO", args->scenario, "Scenario file (TOML)")->required();
  cmd->add_option("--out", args->out, "Case file (HDF5) to write /setup and /simulation/mesh")
      ->required();
  cmd->add_option("--msh", args->msh, "Also write the gmsh mesh to this .msh file");
  cmd->add_option("--element-size-mm", args->element_size_mm,
                  "Maximum element size (mm), replacing mesh.max_element_size_mm");
  cmd->add_flag("--verbose", args->verbose, "Show gmsh's own output");
  cmd->callback([args] { run_mesh(*args); });
}

}  // namespace kolsky::pipelines
