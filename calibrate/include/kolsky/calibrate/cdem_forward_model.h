#pragma once
// The CDEM solver (kolsky::solver) as a calibration ForwardModel: the one file that knows the
// solver's API. The specimen is meshed once; every run applies the parameters to the scenario
// (parameters.h), builds the block model on that mesh, and simulates the bar test through the one
// run chain (kolsky/run/scenario_run.h): with the scenario's [mesh] interface choices, as `kolsky
// simulate` runs it.
#include <memory>

#include "kolsky/calibrate/forward_model.h"
#include "kolsky/data/scenario.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"

namespace kolsky::calibrate {

struct CdemOptions {
  double end_time_s = 0.0;        // 0: the scenario's output.end_time_s
  double frame_interval_s = 0.0;  // stored displacement frames; 0: half the camera interval
  // Same step for every run, so that finite differences see no change of discretisation; a run
  // whose stable limit lies below it fails with the solver's message. 0: each run takes
  // time_step_safety times its own limit.
  double time_step_s = 0.0;
  double time_step_safety = 0.9;
  int threads_per_run = 1;  // the calibrator already runs forward models in parallel
  // Brittle spring breaking (solver SimulationOptions::fracture) by the run's material, so that
  // strength parameters act; the crack record then gives SimulatedShot::first_fracture_time_s.
  bool fracture = false;
  solver::ModelOptions model;

  bool validate(std::string* error) const;
};

class CdemForwardModel : public ForwardModel {
 public:
  // Meshes scenario.specimen with scenario.mesh (gmsh, here and not in run(): gmsh is not
  // thread-safe). Throws data::InputError for unusable options.
  explicit CdemForwardModel(data::Scenario scenario, CdemOptions options = {});
  CdemForwardModel(data::Scenario scenario, solver::Mesh mesh, CdemOptions options);

  ForwardResult run(const ParameterValues& parameters) const override;

  const solver::Mesh& mesh() const { return *mesh_; }
  const data::Scenario& scenario() const { return scenario_; }
  // Stable limit of the block model at `parameters` (for choosing CdemOptions::time_step_s).
  double stable_time_step_s(const ParameterValues& parameters) const;

 private:
  data::Scenario scenario_;
  std::shared_ptr<const solver::Mesh> mesh_;
  CdemOptions options_;
};

}  // namespace kolsky::calibrate
