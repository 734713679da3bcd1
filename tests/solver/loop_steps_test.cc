// The steps of simulate()'s loop one at a time (docs/architecture.md "The solver loop"): the
// frame schedule, the penalty platens' forces at u_n and their share of the update, and the
// update of each interface model on a rigid translation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "kolsky/solver/mesh.h"
#include "kolsky/solver/simulate.h"
#include "solver_detail.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

// A 20 mm x 10 mm granite plate, 10 mm thick, 5 mm elements (gmsh, tagged ends).
Model small_plate() {
  const data::MeshSettings ms = testing::mesh_settings(0.005);
  return build_model(mesh_specimen(testing::rectangle(0.02, 0.01, 0.01), ms), testing::granite(),
                     ms, 0.01);
}

detail::State at_rest(const Model& model, bool in_place) {
  detail::State s(model.num_nodes(), in_place);
  s.dt = 1e-8;
  s.vx.assign(model.num_nodes(), 0.0);
  s.vy.assign(model.num_nodes(), 0.0);
  return s;
}

TEST(LoopSteps, EachRequestedTimeIsTakenAtItsNearestStepAndTimesOnOneStepAreRepeated) {
  const double dt = 1e-7;
  // 0.96 dt and 1.04 dt both fall on step 1; -dt and past the end are dropped.
  const detail::FrameSchedule schedule({1.04 * dt, 0.0, 0.96 * dt, -dt, 3.0 * dt, 9.0 * dt},
                                       4.0 * dt, dt, 4);
  detail::FrameSchedule s = schedule;
  EXPECT_TRUE(s.due(0));
  EXPECT_DOUBLE_EQ(s.requested_time_s(), 0.0);
  EXPECT_TRUE(s.advance(0).empty());
  EXPECT_FALSE(s.due(0));
  EXPECT_TRUE(s.due(1));
  EXPECT_DOUBLE_EQ(s.requested_time_s(), 0.96 * dt);
  const std::vector<double> more = s.advance(1);
  ASSERT_EQ(more.size(), 1u);
  EXPECT_DOUBLE_EQ(more[0], 1.04 * dt);
  EXPECT_FALSE(s.due(2));
  EXPECT_TRUE(s.due(3));
  EXPECT_TRUE(s.advance(3).empty());
  EXPECT_FALSE(s.due(4));
}

TEST(LoopSteps, PenaltyPlatensPushEveryPenetratingCopyByKGAndTheUpdateAppliesIt) {
  const Model model = small_plate();
  ASSERT_FALSE(model.incident_contact_nodes.empty());
  SimulationOptions options;
  options.end_time_s = 1e-6;
  options.incident.mode = PlatenMode::prescribed_velocity;
  options.incident.velocity_m_s = [](double) { return 0.0; };
  options.transmitted.mode = PlatenMode::none;
  const data::BarSetup bars = testing::steel_bars(0.5);
  const data::IncidentPulse pulse;
  const detail::FaceDrives drives(bars, pulse, options);
  const auto platens = detail::make_platens(model, drives, options, nullptr);
  const auto springs = detail::make_interface_model(model, options);
  ASSERT_EQ(springs->groups(), nullptr);

  // Every incident contact copy 1 um behind the face (a rigid shift: no block or spring force).
  const double g = 1e-6;
  detail::State s = at_rest(model, false);
  for (int i = 0; i < model.num_nodes(); ++i) s.ux[i] = -g;
  platens->contact_forces(&s);
  double force = 0.0, energy = 0.0;
  for (std::size_t c = 0; c < model.incident_contact_nodes.size(); ++c) {
    const int i = model.incident_contact_nodes[c];
    const double k = model.incident_contact_k[c];
    // The penetration as positions give it: g up to the rounding of x0 - g.
    const double gi = model.min_x() - (model.x0[i] + s.ux[i]);
    EXPECT_NEAR(gi, g, 1e-15);
    EXPECT_EQ(s.platen_fx[i], k * gi);
    force += k * gi;
    energy += 0.5 * k * gi * gi;
  }
  EXPECT_NEAR(platens->incident_force_N(), force, 1e-12 * force);
  EXPECT_NEAR(platens->stored_J(), energy, 1e-12 * energy);
  EXPECT_EQ(platens->transmitted_force_N(), 0.0);
  EXPECT_EQ(platens->work_J(), 0.0);  // the face has not moved yet

  // The update of the same state without the platen forces: the difference is the platens'
  // share, c_force F / m on v_{n+1/2} and dt times that on u_{n+1}.
  const std::vector<double> fx = s.platen_fx;
  detail::State without = s;
  std::fill(without.platen_fx.begin(), without.platen_fx.end(), 0.0);
  const detail::StepConstants c = detail::StepConstants::of(s.dt, 0.0);
  springs->update(&s, c);
  springs->update(&without, c);
  for (int i = 0; i < model.num_nodes(); ++i) {
    const double dv = c.c_force * fx[i] / model.node_mass[i / 3];
    EXPECT_NEAR(s.vx[i] - without.vx[i], dv, 1e-9 * std::abs(dv) + 1e-15) << i;
    EXPECT_NEAR(s.ux_next[i] - without.ux_next[i], s.dt * dv, 1e-9 * s.dt * std::abs(dv) + 1e-22)
        << i;
    EXPECT_EQ(s.vy[i], without.vy[i]);
    EXPECT_EQ(s.platen_fx[i], 0.0);  // consumed
  }
}

// A rigid translation at v holds no force: one step of either mode keeps v and moves u by dt v,
// and the kinetic energy of either form is M v^2 / 2.
void expect_a_rigid_translation_moves_on(data::IntactInterfaces mode) {
  const Model model = small_plate();
  SimulationOptions options;
  options.end_time_s = 1e-6;
  options.intact_interfaces = mode;
  options.incident.mode = options.transmitted.mode = PlatenMode::none;
  const auto interfaces = detail::make_interface_model(model, options);
  const bool shared = mode == data::IntactInterfaces::shared_nodes;
  ASSERT_EQ(interfaces->groups() != nullptr, shared);
  detail::State s = at_rest(model, shared);
  s.vx.assign(model.num_nodes(), 3.0);
  s.vy.assign(model.num_nodes(), -2.0);
  interfaces->start(&s);
  const std::vector<double> vx_old = s.vx, vy_old = s.vy;
  interfaces->internal_forces(&s);
  interfaces->update(&s, detail::StepConstants::of(s.dt, 0.0));
  double mass = 0.0;
  for (int i = 0; i < model.num_nodes(); ++i) {
    EXPECT_DOUBLE_EQ(s.vx[i], 3.0);
    EXPECT_DOUBLE_EQ(s.vy[i], -2.0);
    EXPECT_DOUBLE_EQ(s.next_x()[i], s.dt * 3.0);
    EXPECT_DOUBLE_EQ(s.next_y()[i], -s.dt * 2.0);
    mass += model.node_mass[i / 3];
  }
  EXPECT_DOUBLE_EQ(s.vmax, 3.0);
  EXPECT_EQ(s.dissipation_J, 0.0);
  EXPECT_NEAR(interfaces->kinetic_energy_J(s, vx_old, vy_old), 0.5 * mass * 13.0, 1e-12 * mass);
}

TEST(LoopSteps, ARigidTranslationMovesOnUnchangedInTheSpringsMode) {
  expect_a_rigid_translation_moves_on(data::IntactInterfaces::springs);
}

TEST(LoopSteps, ARigidTranslationMovesOnUnchangedWithSharedNodes) {
  expect_a_rigid_translation_moves_on(data::IntactInterfaces::shared_nodes);
}

}  // namespace
}  // namespace kolsky::solver
