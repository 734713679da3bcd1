// Scenario keys [mesh] intact_interfaces, breaking_traction and block_kinematics
// (docs/scenario-format.md): springs, spring_force and linear by default, the other choice when
// asked, anything else (and corotational springs) refused naming file, line and key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "test_support.h"

namespace kolsky::data {
namespace {
using ::testing::HasSubstr;

std::string with_mesh_line(const std::string& line) {
  return "base = \"specimen-III.toml\"\n\n[mesh]\nmax_element_size_mm = 1.0\n" + line + "\n";
}

Scenario parse(const std::string& text) {
  return parse_scenario(text, "key.toml", testing::scenario_dir() / "study");
}

TEST(IntactInterfacesKey, DefaultsToSpringsAndReadsSharedNodes) {
  EXPECT_EQ(parse(with_mesh_line("")).intact_interfaces, IntactInterfaces::springs);
  EXPECT_EQ(parse(with_mesh_line("intact_interfaces = \"springs\"")).intact_interfaces,
            IntactInterfaces::springs);
  EXPECT_EQ(parse(with_mesh_line("intact_interfaces = \"shared_nodes\"")).intact_interfaces,
            IntactInterfaces::shared_nodes);
}

TEST(IntactInterfacesKey, AnUnknownChoiceNamesFileLineAndKey) {
  try {
    parse(with_mesh_line("intact_interfaces = \"shared\""));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "key.toml");
    EXPECT_EQ(e.line(), 5) << e.what();
    EXPECT_EQ(e.key(), "mesh.intact_interfaces") << e.what();
    EXPECT_THAT(e.what(), HasSubstr("not one of"));
    EXPECT_THAT(e.what(), HasSubstr("shared_nodes"));
  }
}

TEST(BreakingTractionKey, DefaultsToSpringForceAndReadsBlockStress) {
  EXPECT_EQ(parse(with_mesh_line("")).breaking_traction, BreakingTraction::spring_force);
  EXPECT_EQ(parse(with_mesh_line("breaking_traction = \"spring_force\"")).breaking_traction,
            BreakingTraction::spring_force);
  EXPECT_EQ(parse(with_mesh_line("breaking_traction = \"block_stress\"")).breaking_traction,
            BreakingTraction::block_stress);
  try {
    parse(with_mesh_line("breaking_traction = \"blocks\""));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "key.toml");
    EXPECT_EQ(e.line(), 5) << e.what();
    EXPECT_EQ(e.key(), "mesh.breaking_traction") << e.what();
    EXPECT_THAT(e.what(), HasSubstr("block_stress"));
  }
}

TEST(BlockKinematicsKey, DefaultsToLinearAndRefusesCorotationalSprings) {
  EXPECT_EQ(parse(with_mesh_line("")).block_kinematics, BlockKinematics::linear);
  EXPECT_EQ(parse(with_mesh_line("intact_interfaces = \"shared_nodes\"\n"
                                 "block_kinematics = \"corotational\""))
                .block_kinematics,
            BlockKinematics::corotational);
  try {
    parse(with_mesh_line("block_kinematics = \"corotational\""));  // springs by default
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "key.toml");
    EXPECT_EQ(e.key(), "mesh.block_kinematics") << e.what();
    EXPECT_THAT(e.what(), HasSubstr("shared_nodes"));
  }
}

// `kolsky simulate --intact-interfaces` goes through override_scenario with a string value, so
// that /setup stores what is run.
TEST(IntactInterfacesKey, AStringOverrideSetsTheChoiceAndIsValidatedAgain) {
  const Scenario s = parse(with_mesh_line(""));
  const Scenario shared = override_scenario(s, {{"mesh.intact_interfaces", "shared_nodes"}});
  EXPECT_EQ(shared.intact_interfaces, IntactInterfaces::shared_nodes);
  EXPECT_THAT(shared.resolved_toml, HasSubstr("shared_nodes"));
  const Scenario both = override_scenario(
      s, {{"mesh.max_element_size_mm", 2.0}, {"mesh.intact_interfaces", std::string("springs")}});
  EXPECT_EQ(both.intact_interfaces, IntactInterfaces::springs);
  EXPECT_DOUBLE_EQ(both.mesh.max_element_size_m, 2e-3);
  try {
    override_scenario(s, {{"mesh.intact_interfaces", "glued"}});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "mesh.intact_interfaces") << e.what();
    EXPECT_THAT(e.what(), HasSubstr("not one of"));
  }
}

}  // namespace
}  // namespace kolsky::data
