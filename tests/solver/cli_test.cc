// `kolsky mesh` and `kolsky simulate` end to end: case file groups and units, XDMF sidecar,
// gauge CSV, a refused time step, and the frames' crack fields of a fracture run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "test_support.h"

namespace kolsky::solver {
namespace {

const char* kScenario = R"(name = "small elastic rectangle"
[bars.incident]
length_mm = 2000
diameter_mm = 75
youngs_modulus_GPa = 210
poisson_ratio = 0.3
density_kg_m3 = 7800
gauge_distance_mm = 500
[bars.transmitted]
length_mm = 2000
diameter_mm = 75
youngs_modulus_GPa = 210
poisson_ratio = 0.3
density_kg_m3 = 7800
gauge_distance_mm = 500
[specimen]
outline = "rectangle"
length_mm = 10
height_mm = 10
thickness_mm = 10
[material]
name = "granite"
density_kg_m3 = 3310
youngs_modulus_GPa = 44.9
poisson_ratio = 0.22
tensile_strength_MPa = 12.8
friction_coefficient = 0.6
[material.strength]
model = "linear_pressure"
tau0_MPa = 20
alpha = 0.5
[loading]
shape = "half_sine"
peak_MPa = 50
duration_us = 40
[mesh]
max_element_size_mm = 2.5
[camera]
frame_rate_fps = 500000
frame_count = 6
first_frame_us = 0
pixel_size_mm = 0.1
width_px = 200
height_px = 200
specimen_centre_px = [100, 100]
bit_depth = 10
noise_percent = 1.0
[output]
end_time_us = 11
)";

TEST(Cli, MeshAndSimulateWriteTheCaseFileSidecarAndCsv) {
  kolsky::testing::ScratchDir dir("solver-cli");
  const auto scenario = dir / "s.toml";
  std::ofstream(scenario) << kScenario;
  const auto case_path = dir / "case.h5";
  const auto msh = dir / "m.msh";
  auto r = kolsky::testing::run_kolsky("mesh " + scenario.string() + " --out " +
                                       case_path.string() + " --msh " + msh.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(msh));
  {
    data::CaseReader reader(case_path);
    EXPECT_TRUE(reader.exists("/setup"));
    EXPECT_EQ(reader.unit("/simulation/mesh/nodes"), "m");
    EXPECT_GT(reader.read_matrix("/simulation/mesh/nodes").rows(), 30);
  }
  const auto csv = dir / "g.csv";
  r = kolsky::testing::run_kolsky("simulate " + scenario.string() + " --out " + case_path.string() +
                                  " --gauges-csv " + csv.string() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  data::CaseReader reader(case_path);
  EXPECT_TRUE(reader.exists("/setup"));
  EXPECT_EQ(reader.read_vector("/simulation/frames/time").size(), 6u);
  const auto nodes = reader.read_matrix("/simulation/mesh/nodes");
  const auto u = reader.read_matrix("/simulation/frames/0005/displacement");
  EXPECT_EQ(u.rows(), nodes.rows());
  EXPECT_EQ(reader.unit("/simulation/frames/0005/displacement"), "m");
  EXPECT_EQ(reader.unit("/simulation/frames/0005/stress"), "Pa");
  EXPECT_EQ(reader.unit("/simulation/energy/kinetic"), "J");
  EXPECT_GT(u.col(0).maxCoeff(), 0.0);  // pushed toward +x
  const auto gi = reader.read_vector("/simulation/gauges/incident");
  EXPECT_LT(*std::min_element(gi.begin(), gi.end()), -1e-5);  // compression reads negative
  EXPECT_TRUE(std::filesystem::exists(dir / "case.simulation.xdmf"));
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "time_s,incident,transmitted");
}

// The shipped Specimen III at 100 MPa, 3 mm, 150 us, with fracture (shared nodes, softening):
// per block and frame, `open` (no cohesion left) never exceeds `broken` (met the rule), never
// falls, starts at 0, and is non-zero exactly when some semi-spring's open time (read from
// /simulation/springs/open_time) lies at or before the frame.
TEST(Cli, FractureFramesCarryBrokenAndOpenFractions) {
  kolsky::testing::ScratchDir dir("solver-cli-open");
  const auto case_path = dir / "case.h5";
  const auto r = kolsky::testing::run_kolsky(
      "simulate " +
      (kolsky::testing::scenario_dir() / "study" / "specimen-III-100MPa.toml").string() +
      " --fracture --element-size-mm 3 --end-time-us 150 --out " + case_path.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  data::CaseReader reader(case_path);
  const auto times = reader.read_vector("/simulation/frames/time");
  const auto open_time = reader.read_vector("/simulation/springs/open_time");
  ASSERT_GT(times.size(), 10u);
  std::vector<double> last_open;
  bool some_open = false, some_cohesive = false;
  for (std::size_t k = 0; k < times.size(); ++k) {
    char name[24];
    std::snprintf(name, sizeof name, "%04zu", k);
    const std::string frame = std::string("/simulation/frames/") + name;
    const auto broken = reader.read_vector(frame + "/broken");
    const auto open = reader.read_vector(frame + "/open");
    EXPECT_EQ(reader.unit(frame + "/open"), "1");
    ASSERT_EQ(open.size(), broken.size());
    const double t = reader.attribute_double(frame, "sample_time_s");
    const bool any_spring_open =
        std::any_of(open_time.begin(), open_time.end(), [&](double o) { return o <= t; });
    bool any_block_open = false;
    for (std::size_t b = 0; b < open.size(); ++b) {
      EXPECT_LE(open[b], broken[b]) << frame << ", block " << b;
      if (!last_open.empty()) {
        EXPECT_GE(open[b], last_open[b]) << frame << ", block " << b;
      }
      any_block_open = any_block_open || open[b] > 0.0;
      some_cohesive = some_cohesive || broken[b] > open[b];
    }
    EXPECT_EQ(any_block_open, any_spring_open) << frame;
    if (k == 0) {
      EXPECT_FALSE(any_block_open);
    }
    some_open = some_open || any_block_open;
    last_open = open;
  }
  EXPECT_TRUE(some_open) << "no crack opened: the test shows nothing";
  EXPECT_TRUE(some_cohesive) << "no cohesive interface: open and broken were not told apart";
  std::ifstream xdmf(dir / "case.simulation.xdmf");
  const std::string text((std::istreambuf_iterator<char>(xdmf)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Name=\"open\""), std::string::npos);
}

TEST(Cli, ATimeStepAboveTheLimitIsRefused) {
  kolsky::testing::ScratchDir dir("solver-cli-dt");
  const auto scenario = dir / "s.toml";
  std::ofstream(scenario) << kScenario;
  const auto r = kolsky::testing::run_kolsky("simulate " + scenario.string() + " --out " +
                                             (dir / "c.h5").string() + " --time-step-ns 1000");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("stable limit"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace kolsky::solver
