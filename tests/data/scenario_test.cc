// Scenario loading: the shipped study scenarios load with the study's values, and every kind
// of bad input is refused with a message naming file, line and key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/data/units.h"
#include "test_support.h"

namespace kolsky::data {
namespace {
using ::testing::HasSubstr;
using testing::scenario_dir;

constexpr double kRelativeTolerance = 1e-12;

std::filesystem::path study(const std::string& name) { return scenario_dir() / "study" / name; }

TEST(Scenario, StudySpecimenIIIAt100MPaHasThePaperValues) {
  const Scenario s = load_scenario(study("specimen-III-100MPa.toml"));
  EXPECT_NEAR(s.bars.incident.diameter_m, 0.075, 0.075 * kRelativeTolerance);
  EXPECT_NEAR(s.bars.incident.length_m, 2.0, 2.0 * kRelativeTolerance);
  EXPECT_NEAR(s.bars.transmitted.youngs_modulus_Pa, 210e9, 210e9 * kRelativeTolerance);
  EXPECT_NEAR(s.material.youngs_modulus_Pa, 44.9e9, 44.9e9 * kRelativeTolerance);
  EXPECT_NEAR(s.material.tensile_strength_Pa, 12.8e6, 12.8e6 * kRelativeTolerance);
  EXPECT_NEAR(s.material.density_kg_m3, 3310.0, 3310.0 * kRelativeTolerance);
  EXPECT_NEAR(s.specimen.outline.diameter_m, 0.075, 0.075 * kRelativeTolerance);
  EXPECT_NEAR(s.specimen.thickness_m, 0.025, 0.025 * kRelativeTolerance);
  ASSERT_EQ(s.specimen.flaws.size(), 3u);
  const auto& inclined = std::get<SlotFlaw>(s.specimen.flaws[1]);
  EXPECT_EQ(inclined.name, "inclined_flaw");
  EXPECT_NEAR(inclined.angle_rad, 60.0 * units::deg, 1e-12);
  EXPECT_NEAR(inclined.width_m, 1e-3, 1e-15);
  const auto& emc = std::get<ExtendedMohrCoulombStrength>(s.material.strength);
  EXPECT_DOUBLE_EQ(emc.a, 1.15);
  EXPECT_DOUBLE_EQ(emc.b, -1.06);
  EXPECT_DOUBLE_EQ(emc.k, 1.78);
  EXPECT_EQ(s.loading.shape, PulseShape::half_sine);
  EXPECT_NEAR(s.loading.peak_Pa, 100e6, 1e-6);
  EXPECT_NEAR(s.loading.duration_s, 400e-6, 1e-18);
  EXPECT_EQ(s.camera.width_px, 924);
  EXPECT_EQ(s.camera.height_px, 768);
  EXPECT_EQ(s.camera.frame_count, 180);
  EXPECT_NEAR(1.0 / s.camera.frame_rate_Hz, 2e-6, 1e-18);
  EXPECT_NEAR(s.camera.pixel_size_m, 1e-4, 1e-18);
}

TEST(Scenario, AllNineStudyScenesLoadWithTheirAngleAndLoad) {
  const std::vector<std::pair<std::string, double>> specimens = {
      {"I", 30}, {"II", 45}, {"III", 60}};
  for (const auto& [name, beta] : specimens) {
    for (int load : {50, 100, 150}) {
      char file[64];
      std::snprintf(file, sizeof file, "specimen-%s-%03dMPa.toml", name.c_str(), load);
      const Scenario s = load_scenario(study(file));
      EXPECT_NEAR(s.loading.peak_Pa, load * 1e6, 1e-6) << file;
      EXPECT_NEAR(std::get<SlotFlaw>(s.specimen.flaws[1]).angle_rad, beta * units::deg, 1e-12)
          << file;
    }
  }
}

TEST(Scenario, AssumedValuesAreMarkedAndSourcesPointAtTheirFile) {
  const Scenario s = load_scenario(study("specimen-II-050MPa.toml"));
  bool saw_assumed_length = false, saw_load_source = false;
  for (const auto& r : s.resolved) {
    if (r.key == "specimen.slot[0].length_mm") saw_assumed_length = r.assumed;
    if (r.key == "loading.peak_MPa") {
      saw_load_source = r.source.find("specimen-II-050MPa.toml:") != std::string::npos;
    }
    if (r.key == "material.youngs_modulus_GPa") {
      EXPECT_FALSE(r.assumed);
    }
  }
  EXPECT_TRUE(saw_assumed_length);
  EXPECT_TRUE(saw_load_source);
}

TEST(Scenario, OutputTimesAreTheCameraFramesWithinTheRun) {
  const Scenario s = load_scenario(study("specimen-I-100MPa.toml"));
  const auto times = output_times_s(s);
  ASSERT_EQ(times.size(), 180u);
  EXPECT_NEAR(times[1] - times[0], 2e-6, 1e-15);
}

// --- Bad input: each case names the file, the line and the key. ---------------------------

const char* kMinimal = R"(name = "minimal"
[bars.incident]
length_mm = 2000
diameter_mm = 75
youngs_modulus_GPa = 210
poisson_ratio = 0.3
density_kg_m3 = 7800
gauge_distance_mm = 1000
[bars.transmitted]
length_mm = 2000
diameter_mm = 75
youngs_modulus_GPa = 210
poisson_ratio = 0.3
density_kg_m3 = 7800
gauge_distance_mm = 1000
[specimen]
outline = "disc"
diameter_mm = 75
thickness_mm = 25
[[specimen.slot]]
name = "a"
centre_mm = [-18, 0]
length_mm = 15
width_mm = 1
angle_deg = 90
[[specimen.ellipse]]
name = "hole"
centre_mm = [0, 0]
axis_1_mm = 10
axis_2_mm = 6
[material]
name = "granite"
density_kg_m3 = 3310
youngs_modulus_GPa = 44.9
poisson_ratio = 0.22
tensile_strength_MPa = 12.8
friction_coefficient = 0.6
[material.strength]
model = "linear_pressure"
tau0_MPa = 30
alpha = 0.5
[loading]
shape = "half_sine"
peak_MPa = 100
duration_us = 400
[mesh]
max_element_size_mm = 1
[camera]
frame_rate_fps = 500000
frame_count = 180
pixel_size_mm = 0.1
width_px = 924
height_px = 768
specimen_centre_px = [462, 384]
[output]
end_time_us = 400
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

struct BadCase {
  std::string label;
  std::string text;
  int line;
  std::string key;
  std::string words;
};

std::vector<BadCase> bad_cases() {
  return {
      {"missing key", replace(kMinimal, "thickness_mm = 25\n", ""), 16, "specimen.thickness_mm",
       "missing"},
      {"wrong type", replace(kMinimal, "peak_MPa = 100", "peak_MPa = \"100\""), 44,
       "loading.peak_MPa", "expected a number"},
      {"negative length", replace(kMinimal, "length_mm = 15", "length_mm = -15"), 23,
       "specimen.slot[0].length_mm", "positive"},
      {"flaw outside", replace(kMinimal, "centre_mm = [-18, 0]", "centre_mm = [-37.2, 0]"), 21,
       "specimen.slot[0]", "outside"},
      {"overlapping flaws", replace(kMinimal, "centre_mm = [-18, 0]", "centre_mm = [-3, 0]"), 27,
       "specimen.ellipse[0]", "overlaps"},
      {"unknown key",
       replace(kMinimal, "friction_coefficient = 0.6",
               "friction_coefficient = 0.6\nfriction_coeficient = 0.5"),
       38, "material.friction_coeficient", "unknown key"},
      {"typo of a required key", replace(kMinimal, "tau0_MPa = 30", "tau_MPa = 30"), 40,
       "material.strength.tau_MPa", "did you mean 'tau0_MPa'"},
      {"unknown choice", replace(kMinimal, "outline = \"disc\"", "outline = \"square\""), 17,
       "specimen.outline", "not one of"},
      {"poisson out of range", replace(kMinimal, "poisson_ratio = 0.22", "poisson_ratio = 0.5"), 35,
       "material.poisson_ratio", "[0, 0.5)"},
      {"integer expected", replace(kMinimal, "frame_count = 180", "frame_count = 180.5"), 50,
       "camera.frame_count", "integer"},
      {"syntax error", replace(kMinimal, "alpha = 0.5", "alpha = = 0.5"), 41, "", "syntax"},
      {"specimen outside the camera view",
       replace(kMinimal, "specimen_centre_px = [462, 384]", "specimen_centre_px = [100, 384]"), 0,
       "camera.specimen_centre_px", "field of view"},
  };
}

TEST(ScenarioBadInput, EachCaseNamesFileLineAndKey) {
  for (const auto& c : bad_cases()) {
    SCOPED_TRACE(c.label);
    try {
      parse_scenario(c.text, "bad.toml");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.toml");
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.key(), c.key) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(c.words));
      EXPECT_THAT(e.what(), HasSubstr("bad.toml"));
    }
  }
}

TEST(ScenarioBadInput, TheMinimalScenarioItselfIsAccepted) {
  EXPECT_NO_THROW(parse_scenario(kMinimal, "good.toml"));
}

TEST(ScenarioBadInput, CommandExitsNonZeroWithTheMessage) {
  testing::ScratchDir dir("scenario-cli");
  for (const auto& c : bad_cases()) {
    const auto file = dir / "case.toml";
    testing::write_text_file(file, c.text);
    const auto result = testing::run_kolsky("scenario check " + file.string());
    EXPECT_NE(result.exit_code, 0) << c.label;
    EXPECT_THAT(result.output, HasSubstr(file.string())) << c.label;
    if (!c.key.empty()) {
      EXPECT_THAT(result.output, HasSubstr(c.key)) << c.label;
    }
  }
  const auto good =
      testing::run_kolsky("scenario check " + study("specimen-III-150MPa.toml").string());
  EXPECT_EQ(good.exit_code, 0) << good.output;
}

TEST(Scenario, ShowPrintsFileAndSiUnits) {
  const auto result =
      testing::run_kolsky("scenario show " + study("specimen-I-050MPa.toml").string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("loading.peak_MPa"));
  EXPECT_THAT(result.output, HasSubstr("50 MPa"));
  EXPECT_THAT(result.output, HasSubstr("5e+07 Pa"));
  EXPECT_THAT(result.output, HasSubstr("[assumed]"));
}

TEST(Scenario, BaseCycleIsRefused) {
  testing::ScratchDir dir("cycle");
  testing::write_text_file(dir / "a.toml", "base = \"b.toml\"\nname = \"a\"\n");
  testing::write_text_file(dir / "b.toml", "base = \"a.toml\"\nname = \"b\"\n");
  EXPECT_THROW(load_scenario(dir / "a.toml"), InputError);
}

}  // namespace
}  // namespace kolsky::data

namespace kolsky::data {
namespace {
TEST(Scenario, OverridesAreAppliedValidatedAndStored) {
  const Scenario s = load_scenario(testing::scenario_dir() / "study" / "specimen-III-100MPa.toml");
  const Scenario o =
      override_scenario(s, {{"mesh.max_element_size_mm", 2.5}, {"loading.peak_MPa", 80}});
  EXPECT_NEAR(o.mesh.max_element_size_m, 2.5e-3, 1e-15);
  EXPECT_NEAR(o.loading.peak_Pa, 80e6, 1e-6);
  EXPECT_EQ(o.specimen.flaws.size(), 3u);
  EXPECT_NE(o.resolved_toml.find("max_element_size_mm = 2.5"), std::string::npos);
  EXPECT_THROW(override_scenario(s, {{"mesh.max_element_size_mm", -1}}), InputError);
  EXPECT_THROW(override_scenario(s, {{"nosuch.key", 1}}), InputError);
  EXPECT_THROW(override_scenario(s, {{"mesh.max_element_sise_mm", 1}}), InputError);
}
}  // namespace
}  // namespace kolsky::data
