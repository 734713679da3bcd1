// The one run chain (run/scenario_run.h): its options are the scenario's with RunOptions on top,
// and its run is the solver's on the scenario's mesh and model, bit for bit.
#include <gtest/gtest.h>

#include <atomic>
#include <string>

#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/run/scenario_run.h"
#include "kolsky/solver/case_output.h"
#include "test_support.h"

namespace kolsky::run {
namespace {

// A coarse, short run of the study's Specimen I at 100 MPa (shared nodes), a few seconds.
data::Scenario coarse_scene() {
  return data::override_scenario(
      data::load_scenario(testing::scenario_dir() / "study" / "specimen-I-100MPa.toml"),
      {{"mesh.max_element_size_mm", 3.0}, {"output.end_time_us", 12.0}});
}

TEST(ScenarioRun, OptionsAreTheScenariosWithTheRunsChoicesOnTop) {
  const data::Scenario s = data::override_scenario(
      coarse_scene(), {{"mesh.intact_interfaces", std::string("springs")},
                       {"mesh.breaking_traction", std::string("block_stress")}});
  RunOptions o;
  const solver::SimulationOptions plain = simulation_options(s, o);
  const solver::SimulationOptions expected = solver::scenario_simulation_options(s);
  EXPECT_EQ(plain.end_time_s, expected.end_time_s);
  EXPECT_EQ(plain.output_times_s, expected.output_times_s);
  EXPECT_EQ(plain.intact_interfaces, data::IntactInterfaces::springs);
  EXPECT_EQ(plain.breaking_traction, data::BreakingTraction::block_stress);
  EXPECT_FALSE(plain.fracture.has_value());

  o.num_threads = 3;
  o.time_step_s = 5e-9;
  o.mass_damping_1_s = 2e4;
  o.end_time_s = 7e-6;
  o.output_times_s.emplace();
  o.fracture = true;
  o.face_contact = false;
  const solver::SimulationOptions chosen = simulation_options(s, o);
  EXPECT_EQ(chosen.num_threads, 3);
  EXPECT_EQ(chosen.time_step_s, 5e-9);
  EXPECT_EQ(chosen.mass_damping_1_s, 2e4);
  EXPECT_EQ(chosen.end_time_s, 7e-6);
  EXPECT_TRUE(chosen.output_times_s.empty());
  ASSERT_TRUE(chosen.fracture.has_value());
  EXPECT_EQ(chosen.fracture->tensile_strength_Pa, s.material.tensile_strength_Pa);
  EXPECT_FALSE(chosen.contact.faces);
}

TEST(ScenarioRun, BadOptionsAreRefusedNamingTheField) {
  const data::Scenario s = coarse_scene();
  RunOptions o;
  o.num_threads = 0;
  try {
    simulation_options(s, o);
    FAIL() << "num_threads = 0 was accepted";
  } catch (const data::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("num_threads"), std::string::npos) << e.what();
  }
  o = {};
  o.end_time_s = -1.0;
  std::string error;
  EXPECT_FALSE(o.validate(&error));
  EXPECT_NE(error.find("end_time_s"), std::string::npos) << error;
  o = {};
  o.time_step_safety = 1.5;
  EXPECT_FALSE(o.validate(&error));
}

// The chain against the same steps written out by hand: the same gauges, frames and steps.
TEST(ScenarioRun, TheChainIsTheSolversRunOfTheScenario) {
  const data::Scenario s = coarse_scene();
  RunOptions o;
  o.fracture = true;
  int progress_calls = 0;
  double last_end = 0.0;
  o.progress = [&](double, double end) {
    ++progress_calls;
    last_end = end;
  };
  o.progress_interval_steps = 50;
  const ScenarioRun chain = run_scenario(s, o);

  const solver::Mesh mesh = solver::mesh_specimen(s.specimen, s.mesh);
  const solver::Model model = solver::build_model(mesh, s.material, s.mesh, s.specimen.thickness_m);
  solver::SimulationOptions by_hand = solver::scenario_simulation_options(s);
  by_hand.fracture = s.material;
  by_hand.contact.faces = true;
  const solver::SimulationResult expected = solver::simulate(model, s.bars, s.loading, by_hand);

  ASSERT_TRUE(chain.result.ok()) << chain.result.message;
  EXPECT_EQ(chain.prepared.model.num_blocks, model.num_blocks);
  EXPECT_EQ(chain.result.steps, expected.steps);
  EXPECT_EQ(chain.result.frames.size(), by_hand.output_times_s.size());
  EXPECT_EQ(chain.result.gauges.transmitted_gauge, expected.gauges.transmitted_gauge);
  EXPECT_EQ(chain.result.gauges.incident_gauge, expected.gauges.incident_gauge);
  EXPECT_EQ(chain.result.cracks.size(), expected.cracks.size());
  EXPECT_GT(progress_calls, 1);
  EXPECT_DOUBLE_EQ(last_end, s.output.end_time_s);
  EXPECT_GE(chain.wall_s, 0.0);
  EXPECT_GE(chain.prepared.wall_s, 0.0);
}

TEST(ScenarioRun, ASetFlagStopsTheRunAsInterrupted) {
  const data::Scenario s = coarse_scene();
  const std::atomic<bool> stop{true};
  RunOptions o;
  o.interrupt = &stop;
  const ScenarioRun chain = run_scenario(s, o);
  EXPECT_EQ(chain.result.termination, solver::Termination::interrupted) << chain.result.message;
  EXPECT_LT(chain.result.end_time_s, s.output.end_time_s);
}

}  // namespace
}  // namespace kolsky::run
