// `kolsky calibrate` end to end: a case file with /setup, measured pulses and DIC made by a
// CDEM twin run (truth known), fitted by the command; /calibration read back.
#include <gtest/gtest.h>

#include <fstream>

#include <cmath>
#include <random>

#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/data/case_file.h"
#include "test_support.h"

namespace kolsky::calibrate {
namespace {

constexpr double kRecoveryTolerance = 0.02;
constexpr double kTrueModulus = 44.9e9;

constexpr const char* kScenario = R"(
name = "calibrate-cmd-twin"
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
tensile_strength_MPa = 12.8
friction_coefficient = 0.5
[material.strength]
model = "linear_pressure"
tau0_MPa = 20
alpha = 0.5
[loading]
shape = "trapezoid"
peak_MPa = 20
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

// Writes /setup, /experiment/pulses and /dic of a twin shot with noise into `path`.
void make_case(const std::filesystem::path& path) {
  const data::Scenario scene = data::parse_scenario(kScenario, "twin.toml");
  data::write_setup(path, scene);
  const CdemForwardModel model(scene);
  const ForwardResult truth = model.run({{"youngs_modulus", kTrueModulus}});
  ASSERT_TRUE(truth.ok()) << truth.message;
  std::mt19937 rng(9);
  std::normal_distribution<double> gauge_noise(0.0, 1e-6), dic_noise(0.0, 0.02);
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
      truth.shot->displacement((x[q] - 462) * 1e-4, -(y[q] - 384) * 1e-4, ft[f], &ux, &uy);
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

TEST(CalibrateCommand, FitsTheModulusOfATwinCaseAndWritesCalibration) {
  kolsky::testing::ScratchDir dir("calibrate-cmd");
  const auto in = dir / "case.h5";
  const auto out = dir / "out.h5";
  make_case(in);
  const auto r = kolsky::testing::run_kolsky("calibrate " + in.string() +
                                             " --fit youngs_modulus --start youngs_modulus_GPa=58"
                                             " --budget 30 --threads 2 --out " +
                                             out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("converged"), std::string::npos) << r.output;
  const data::CaseReader reader(out);
  const auto names = reader.read_strings("/calibration/parameters/name");
  const auto result = reader.read_vector("/calibration/parameters/result");
  const auto sd = reader.read_vector("/calibration/parameters/sd");
  bool found = false;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] != "youngs_modulus") continue;
    found = true;
    EXPECT_NEAR(result[i] / kTrueModulus, 1.0, kRecoveryTolerance);
    EXPECT_GT(sd[i], 0.0);
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(reader.attribute_string("/calibration", "termination"), "converged");
  EXPECT_LE(reader.attribute_int("/calibration", "simulations"), 30);
  EXPECT_FALSE(reader.read_vector("/calibration/iterations/cost").empty());
  EXPECT_EQ(reader.read_matrix("/calibration/uncertainty/correlation").rows(), 1);
  const data::CaseReader original(in);
  EXPECT_FALSE(original.exists("/calibration/parameters"));
}

TEST(CalibrateCommand, BadNamesAndStartsFailWithAClearMessage) {
  kolsky::testing::ScratchDir dir("calibrate-cmd-bad");
  const auto in = dir / "case.h5";
  make_case(in);
  auto r = kolsky::testing::run_kolsky("calibrate " + in.string() + " --fit stiffness");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("stiffness"), std::string::npos) << r.output;
  r = kolsky::testing::run_kolsky("calibrate " + in.string() +
                                  " --fit kn_factor --start kn_factor=500");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("outside its bounds"), std::string::npos) << r.output;
  r = kolsky::testing::run_kolsky("calibrate " + in.string() + " --fit a");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("not defined by this scenario"), std::string::npos) << r.output;
  r = kolsky::testing::run_kolsky("calibrate " + in.string() +
                                  " --fit kn_factor --threshold-scan -2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--threshold-scan"), std::string::npos) << r.output;
  const auto toml = dir / "bad-scan.toml";
  {
    std::ofstream f(toml);
    f << "[calibration]\nfit = [\"kn_factor\"]\nthreshold_scan_points = -1\n";
  }
  r = kolsky::testing::run_kolsky("calibrate " + in.string() + " --from " + toml.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("threshold_scan_points"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad-scan.toml"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace kolsky::calibrate
