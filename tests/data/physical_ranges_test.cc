// Physical ranges and the mesh budget (data/physical_ranges.h): each unbounded input of issue
// 27 refused with its file, line and key, the bar-yield warning, files that are no scenario.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "kolsky/data/error.h"
#include "kolsky/data/physical_ranges.h"
#include "kolsky/data/scenario.h"
#include "test_support.h"

namespace kolsky::data {
namespace {
using ::testing::HasSubstr;

// A scenario on the study's granite disc with `extra` TOML after it.
class PhysicalRanges : public ::testing::Test {
 protected:
  std::filesystem::path scenario(const std::string& extra) {
    const auto path = dir_ / ("s" + std::to_string(count_++) + ".toml");
    testing::write_text_file(
        path, "base = \"" + (testing::scenario_dir() / "study" / "granite-disc.toml").string() +
                  "\"\nname = \"bad\"\n" + extra);
    return path;
  }
  // The InputError of loading it; fails the test if it loads.
  std::string refusal(const std::string& extra) {
    const auto path = scenario(extra);
    try {
      load_scenario(path);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path.string());
      return e.what();
    }
    ADD_FAILURE() << "accepted:\n" << extra;
    return "";
  }
  testing::ScratchDir dir_{"ranges"};
  int count_ = 0;
};

TEST_F(PhysicalRanges, ModuliAndDensitiesOutsideTheirRangesAreRefused) {
  EXPECT_THAT(refusal("[material]\nyoungs_modulus_GPa = 1e308\n"),
              HasSubstr(":4: key 'material.youngs_modulus_GPa': 1e+308 GPa is outside"));
  EXPECT_THAT(refusal("[material]\nyoungs_modulus_GPa = 1e-12\n"),
              HasSubstr("key 'material.youngs_modulus_GPa': 1e-12 GPa is outside the physical "
                        "range 0.001 to 2000 GPa"));
  EXPECT_THAT(refusal("[material]\ndensity_kg_m3 = 1e300\n"),
              HasSubstr("key 'material.density_kg_m3'"));
  EXPECT_THAT(refusal("[bars.incident]\nyoungs_modulus_GPa = 1e5\n"),
              HasSubstr("key 'bars.incident.youngs_modulus_GPa'"));
  EXPECT_THAT(refusal("[bars.transmitted]\ndensity_kg_m3 = 1\n"),
              HasSubstr("key 'bars.transmitted.density_kg_m3'"));
}

TEST_F(PhysicalRanges, APulseThatWouldYieldTheBarIsWarnedAndAnAbsurdOneRefused) {
  EXPECT_THAT(refusal("[loading]\nshape = \"half_sine\"\npeak_MPa = 1e6\nduration_us = 400\n"),
              HasSubstr("key 'loading.peak_MPa': a peak incident stress of 1e+06 MPa is a bar "
                        "strain of 476.19 %"));
  const Scenario yielding = load_scenario(
      scenario("[loading]\nshape = \"half_sine\"\npeak_MPa = 2000\nduration_us = 400\n"));
  const auto warnings = physical_warnings(yielding);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("bar strain of 0.952381 %"));
  EXPECT_THAT(warnings[0], HasSubstr("yield strain"));
  EXPECT_TRUE(physical_warnings(
                  load_scenario(testing::scenario_dir() / "study" / "specimen-III-150MPa.toml"))
                  .empty());
}

TEST_F(PhysicalRanges, MeshSizesAreBoundedBeforeMeshing) {
  EXPECT_THAT(refusal("[mesh]\nmax_element_size_mm = 1e-9\n"),
              HasSubstr("key 'mesh.max_element_size_mm': element size 1e-09 mm would make about"));
  EXPECT_THAT(refusal("[mesh]\nmax_element_size_mm = 0.05\n"),
              HasSubstr("about 4.08e+06 blocks, above the budget of 1000000"));
  EXPECT_THAT(refusal("[mesh]\nmax_element_size_mm = 100\n"),
              HasSubstr("100 mm is larger than the specimen (75 mm across)"));
  // The estimate for the disc at 1 mm: area / (sqrt(3)/4 h^2), within 2 % of pi 37.5^2 / 0.433.
  const Scenario disc = load_scenario(testing::scenario_dir() / "study" / "granite-disc.toml");
  EXPECT_NEAR(estimated_block_count(disc.specimen, disc.mesh), 10203.0, 0.02 * 10203.0);
}

TEST_F(PhysicalRanges, AFlawBelowGmshsToleranceIsRefusedAtCheck) {
  EXPECT_THAT(refusal("[[specimen.slot]]\nname = \"s\"\ncentre_mm = [0, 0]\nlength_mm = 10\n"
                      "width_mm = 0.0001\nangle_deg = 0\n"),
              HasSubstr(":7: key 'specimen.slot[0].width_mm': flaw 's': 0.0001 mm is below the "
                        "smallest feature"));
  // 1 um meshes in the 75 mm disc (checked by hand with kolsky mesh): accepted.
  EXPECT_NO_THROW(
      load_scenario(scenario("[[specimen.slot]]\nname = \"s\"\ncentre_mm = [0, 0]\n"
                             "length_mm = 10\nwidth_mm = 0.001\nangle_deg = 0\n")));
}

TEST_F(PhysicalRanges, AFolderOrADeviceIsNoScenario) {
  std::filesystem::create_directories(dir_ / "folder.toml");
  try {
    load_scenario(dir_ / "folder.toml");
    FAIL() << "a folder loaded as a scenario";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("folder.toml: is a folder, not a scenario file"));
  }
  const auto path = dir_ / "zero.toml";
  testing::write_text_file(path, "base = \"/dev/zero\"\nname = \"x\"\n");
  try {
    load_scenario(path);
    FAIL() << "/dev/zero read as a base scenario";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("zero.toml:1: key 'base': base scenario '/dev/zero' is not a "
                                    "regular file"));
  }
}

}  // namespace
}  // namespace kolsky::data
