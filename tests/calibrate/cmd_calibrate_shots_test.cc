// `kolsky calibrate CASE1.h5 CASE2.h5 ...` (issue 26): case files of three elastic twin shots
// at three loads, each with its own DIC time offset, fitted for one shared modulus and a time
// offset per shot; a shot with DIC only and one with pulses only are used for what they have;
// shots of different materials or case-file versions are refused with the key named.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/data/case_file.h"
#include "test_support.h"

namespace kolsky::calibrate {
namespace {

constexpr double kRecoveryTolerance = 0.02;      // relative, the modulus
constexpr double kTimeOffsetTolerance = 0.2e-6;  // a tenth of the 2 us frame interval
constexpr double kTrueModulus = 44.9e9;
constexpr int kUsageError = 2;

// The twin of cmd_calibrate_test.cc (a 10 mm x 20 mm granite block at 2 mm, elastic) with the
// load and the material's tensile strength as given.
std::string scenario_text(double peak_MPa, double tensile_MPa) {
  return R"(
name = "calibrate-shots-twin"
[bars.incident]
length_mm = 2000
diameter_mm = 75
gauge_distance_mm = 500
youngs_modulus_GPa = 210
poisson_ratio = 0.3
density_kg_m3 = 7800
[bars.transmitted]
length_mm = 2000
diameter_mm = 75
gauge_distance_mm = 500
youngs_modulus_GPa = 210
poisson_ratio = 0.3
density_kg_m3 = 7800
[specimen]
outline = "rectangle"
length_mm = 10
height_mm = 20
thickness_mm = 20
[material]
name = "granite"
density_kg_m3 = 3310
youngs_modulus_GPa = 44.9
poisson_ratio = 0.22
tensile_strength_MPa = )" +
         std::to_string(tensile_MPa) + R"(
friction_coefficient = 0.5
[material.strength]
model = "linear_pressure"
tau0_MPa = 20
alpha = 0.5
[loading]
shape = "trapezoid"
peak_MPa = )" +
         std::to_string(peak_MPa) +
         R"(
duration_us = 80
rise_us = 30
[mesh]
max_element_size_mm = 2
[camera]
frame_rate_fps = 500000
frame_count = 40
pixel_size_mm = 0.1
width_px = 924
height_px = 768
specimen_centre_px = [462, 384]
[output]
end_time_us = 90
)";
}

// Writes /setup and, as asked, /experiment/pulses and /dic of a twin shot with noise; the DIC
// frames on a camera clock `time_offset_s` behind the simulation.
void make_shot(const std::filesystem::path& path, double peak_MPa, double time_offset_s,
               unsigned seed, bool pulses, bool dic, double tensile_MPa = 12.8) {
  const data::Scenario scene =
      data::parse_scenario(scenario_text(peak_MPa, tensile_MPa), path.stem().string() + ".toml");
  data::write_setup(path, scene);
  const CdemForwardModel model(scene);
  const ForwardResult truth = model.run({{"youngs_modulus", kTrueModulus}});
  ASSERT_TRUE(truth.ok()) << truth.message;
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauge_noise(0.0, 1e-6), dic_noise(0.0, 0.02);
  if (pulses) {
    std::vector<double> t, ei, er, et, st;
    for (double s = -10e-6; s <= 90e-6; s += 0.2e-6) {
      t.push_back(s);
      ei.push_back(truth.shot->gauge(GaugeChannel::incident, s) + gauge_noise(rng));
      er.push_back(truth.shot->gauge(GaugeChannel::reflected, s) + gauge_noise(rng));
      et.push_back(truth.shot->gauge(GaugeChannel::transmitted, s) + gauge_noise(rng));
      st.push_back(truth.shot->gauge(GaugeChannel::stress, s));
    }
    data::update_case_file(path, "/experiment/pulses", [&](data::GroupWriter& g) {
      g.write("time_s", t, "s");
      g.write("eps_i", ei, "1");
      g.write("eps_r", er, "1");
      g.write("eps_t", et, "1");
      g.write("stress_Pa", st, "Pa");
    });
  }
  if (!dic) return;
  std::vector<double> x, y, ft;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 7; ++j) {
      x.push_back(462 + (-3.5e-3 + 2.3e-3 * i) / 1e-4);
      y.push_back(384 - (-8e-3 + 2.6e-3 * j) / 1e-4);
    }
  }
  const int frames = 40, n = static_cast<int>(x.size());
  data::RowMatrixXd u(frames, n), v(frames, n);
  data::RowMatrixXi valid = data::RowMatrixXi::Ones(frames, n);
  for (int f = 0; f < frames; ++f) {
    ft.push_back(scene.camera.frame_time_s(f));
    for (int q = 0; q < n; ++q) {
      double ux = 0, uy = 0;
      truth.shot->displacement((x[q] - 462) * 1e-4, -(y[q] - 384) * 1e-4, ft[f] + time_offset_s,
                               &ux, &uy);
      u(f, q) = ux / 1e-4 + dic_noise(rng);
      v(f, q) = -uy / 1e-4 + dic_noise(rng);
    }
  }
  data::update_case_file(path, "/dic", [&](data::GroupWriter& g) {
    g.write("frame_time_s", ft, "s");
    g.write("x_px", x, "px");
    g.write("y_px", y, "px");
    g.write("u_px", u, "px");
    g.write("v_px", v, "px");
    g.write("valid", valid, "1");
  });
}

double result_of(const data::CaseReader& r, const std::string& name, double* sd = nullptr) {
  const auto names = r.read_strings("/calibration/parameters/name");
  const auto result = r.read_vector("/calibration/parameters/result");
  const auto sds = r.read_vector("/calibration/parameters/sd");
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] != name) continue;
    if (sd) *sd = sds[i];
    return result[i];
  }
  ADD_FAILURE() << name << " not in /calibration/parameters";
  return NAN;
}

// Three shots: s15 with pulses and DIC, s20 with DIC only, s25 with pulses only. The modulus is
// shared, the time offset per shot: s15's and s20's come back within a tenth of a frame; s25's
// has no DIC and is marked not identifiable.
TEST(CalibrateShotsCommand, SharedModulusAndPerShotTimeOffsetsFromThreeShots) {
  kolsky::testing::ScratchDir dir("calibrate-shots");
  const auto a = dir / "s15.h5", b = dir / "s20.h5", c = dir / "s25.h5", out = dir / "joint.h5";
  make_shot(a, 15, 0.6e-6, 11, true, true);
  make_shot(b, 20, -0.4e-6, 12, false, true);
  make_shot(c, 25, 0.0, 13, true, false);
  const auto r = kolsky::testing::run_kolsky(
      "calibrate " + a.string() + " " + b.string() + " " + c.string() +
      " --fit youngs_modulus,time_offset --per-shot time_offset --start youngs_modulus_GPa=56"
      " --budget 60 --threads 2 --design-target youngs_modulus --design-loads-MPa 10,30 --out " +
      out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("DIC only"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pulses only"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("time_offset@s20"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("without s15"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("peak-30MPa"), std::string::npos) << r.output;
  const data::CaseReader reader(out);
  EXPECT_NEAR(result_of(reader, "youngs_modulus") / kTrueModulus, 1.0, kRecoveryTolerance);
  EXPECT_NEAR(result_of(reader, "time_offset@s15"), 0.6e-6, kTimeOffsetTolerance);
  EXPECT_NEAR(result_of(reader, "time_offset@s20"), -0.4e-6, kTimeOffsetTolerance);
  double sd25 = 0.0;
  result_of(reader, "time_offset@s25", &sd25);
  EXPECT_TRUE(std::isnan(sd25)) << "s25 has no DIC: its time offset is not measured";
  EXPECT_EQ(reader.read_strings("/calibration/shots/name"),
            (std::vector<std::string>{"s15", "s20", "s25"}));
  EXPECT_EQ(reader.read_strings("/calibration/shots/design_candidate").size(), 2u);
}

TEST(CalibrateShotsCommand, ShotsOfDifferentMaterialsAreRefusedNamingTheKey) {
  kolsky::testing::ScratchDir dir("calibrate-shots-material");
  const auto a = dir / "s15.h5", b = dir / "s20.h5", out = dir / "joint.h5";
  make_shot(a, 15, 0.0, 11, true, false);
  make_shot(b, 20, 0.0, 12, true, false, 13.5);
  const auto r = kolsky::testing::run_kolsky("calibrate " + a.string() + " " + b.string() +
                                             " --fit youngs_modulus --out " + out.string());
  EXPECT_EQ(r.exit_code, kUsageError) << r.output;
  EXPECT_NE(r.output.find("material.tensile_strength_MPa"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("s20.h5"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CalibrateShotsCommand, ShotsOfDifferentCaseFileVersionsAreRefusedNamingTheKey) {
  kolsky::testing::ScratchDir dir("calibrate-shots-version");
  const auto a = dir / "s15.h5", b = dir / "s20.h5", out = dir / "joint.h5";
  make_shot(a, 15, 0.0, 11, true, false);
  make_shot(b, 20, 0.0, 12, true, false);
  {  // an older schema on the second file
    const int older = data::CaseReader(a).schema_version() - 1;
    H5::H5File f(b.string(), H5F_ACC_RDWR);
    H5::Attribute attr = f.openAttribute("kolsky_schema_version");
    attr.write(H5::PredType::NATIVE_INT, &older);
  }
  const auto r = kolsky::testing::run_kolsky("calibrate " + a.string() + " " + b.string() +
                                             " --fit youngs_modulus --out " + out.string());
  EXPECT_EQ(r.exit_code, kUsageError) << r.output;
  EXPECT_NE(r.output.find("kolsky_schema_version"), std::string::npos) << r.output;
}

TEST(CalibrateShotsCommand, AShotWithNeitherPulsesNorDicIsRefusedNamingTheFile) {
  kolsky::testing::ScratchDir dir("calibrate-shots-empty");
  const auto a = dir / "s15.h5", b = dir / "s20.h5", out = dir / "joint.h5";
  make_shot(a, 15, 0.0, 11, true, false);
  make_shot(b, 20, 0.0, 12, false, false);
  const auto r = kolsky::testing::run_kolsky("calibrate " + a.string() + " " + b.string() +
                                             " --fit youngs_modulus --out " + out.string());
  EXPECT_EQ(r.exit_code, kUsageError) << r.output;
  EXPECT_NE(r.output.find("s20.h5: neither measured pulses"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace kolsky::calibrate
