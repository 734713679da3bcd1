// The springs mode's fracture note (pipelines/src/fracture_caveat.h): given exactly when a
// fracture run of the springs mode breaks some mode brittle by the springs' own traction, naming
// the missing keys, or softens by the blocks' traction.
#include <gtest/gtest.h>

#include <string>

#include "../../pipelines/src/fracture_caveat.h"
#include "test_support.h"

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

TEST(FractureCaveat, BlockTractionIsNotedWithAFractureEnergyOnly) {
  for (const bool has_I : {false, true}) {
    for (const bool has_II : {false, true}) {
      data::Scenario s = springs_scene(has_I, has_II);
      s.breaking_traction = data::BreakingTraction::block_stress;
      const auto note = springs_fracture_caveat(s);
      EXPECT_EQ(static_cast<bool>(note), has_I || has_II) << has_I << has_II;
      if (note) {
        EXPECT_TRUE(names(*note, "breaking_traction = \"block_stress\"")) << *note;
        EXPECT_TRUE(names(*note, "G A")) << *note;
      }
    }
  }
  const auto brittle = springs_fracture_caveat(springs_scene(false, false));
  ASSERT_TRUE(brittle);
  EXPECT_TRUE(names(*brittle, "block_stress")) << *brittle;  // the way out it offers
}

// `kolsky simulate --fracture` prints the note: the shipped disc without its fracture energies
// (3 mm, 1 us, springs mode). A scene with them gets none (Study.ShippedScenesRunSharedNodes...).
TEST(FractureCaveat, SimulatePrintsTheNoteForABrittleSpringsScene) {
  kolsky::testing::ScratchDir dir("fracture-caveat");
  std::string text = kolsky::testing::read_text_file(kolsky::testing::scenario_dir() / "study" /
                                                     "granite-disc.toml");
  for (const std::string key :
       {"fracture_energy_I_J_m2 = 50\n", "fracture_energy_II_J_m2 = 500\n"}) {
    const auto at = text.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    text.erase(at, key.size());
  }
  const std::string assumed =
      "assumed = [\"fracture_energy_I_J_m2\", \"fracture_energy_II_J_m2\", "
      "\"friction_coefficient\"]";
  const auto at = text.find(assumed);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, assumed.size(), "assumed = [\"friction_coefficient\"]");
  kolsky::testing::write_text_file(dir / "brittle-disc.toml", text);
  const auto r = kolsky::testing::run_kolsky(
      "simulate " + (dir / "brittle-disc.toml").string() +
      " --fracture --element-size-mm 3 --end-time-us 1 --out " + (dir / "case.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(names(r.output, "note: fracture with intact_interfaces = \"springs\"")) << r.output;
  EXPECT_TRUE(names(r.output, "so both modes break brittle")) << r.output;
}

}  // namespace
}  // namespace kolsky::pipelines
