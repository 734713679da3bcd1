// The springs mode's fracture note (pipelines/src/fracture_caveat.h): given exactly when a
// fracture run of the springs mode breaks some mode brittle, naming the missing keys.
#include <gtest/gtest.h>

#include <string>

#include "../../pipelines/src/fracture_caveat.h"

namespace kolsky::pipelines {
namespace {

data::Scenario springs_scene(bool has_I, bool has_II) {
  data::Scenario s;
  s.intact_interfaces = data::IntactInterfaces::springs;
  if (has_I) s.material.fracture_energy_I_J_m2 = 50.0;
  if (has_II) s.material.fracture_energy_II_J_m2 = 500.0;
  return s;
}

bool names(const std::string& note, const std::string& key) {
  return note.find(key) != std::string::npos;
}

TEST(FractureCaveat, SpringsWithBothFractureEnergiesGetNoNote) {
  EXPECT_FALSE(springs_fracture_caveat(springs_scene(true, true)));
}

TEST(FractureCaveat, SharedNodesGetNoNoteEvenBrittle) {
  data::Scenario s = springs_scene(false, false);
  s.intact_interfaces = data::IntactInterfaces::shared_nodes;
  EXPECT_FALSE(springs_fracture_caveat(s));
}

TEST(FractureCaveat, SpringsWithABrittleModeNameTheMissingKeys) {
  const auto none = springs_fracture_caveat(springs_scene(false, false));
  ASSERT_TRUE(none);
  EXPECT_TRUE(names(*none, "fracture_energy_I_J_m2")) << *none;
  EXPECT_TRUE(names(*none, "fracture_energy_II_J_m2")) << *none;
  EXPECT_TRUE(names(*none, "Rayleigh")) << *none;

  const auto no_I = springs_fracture_caveat(springs_scene(false, true));
  ASSERT_TRUE(no_I);
  EXPECT_TRUE(names(*no_I, "fracture_energy_I_J_m2 is")) << *no_I;
  EXPECT_FALSE(names(*no_I, "fracture_energy_II_J_m2")) << *no_I;

  const auto no_II = springs_fracture_caveat(springs_scene(true, false));
  ASSERT_TRUE(no_II);
  EXPECT_TRUE(names(*no_II, "fracture_energy_II_J_m2 is")) << *no_II;
  EXPECT_FALSE(names(*no_II, "fracture_energy_I_J_m2")) << *no_II;
}

}  // namespace
}  // namespace kolsky::pipelines
