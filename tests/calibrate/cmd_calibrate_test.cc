// `kolsky calibrate` end to end: a case file with /setup, measured pulses and DIC made by a
// CDEM twin run (truth known), fitted by the command; /calibration read back.
#include <gtest/gtest.h>

#include <fstream>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "kolsky/calibrate/calibration_io.h"
#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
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

// With the Eq. (4) constants free, the command writes /calibration/derived and prints the
// envelope table. For Eq. (4) the cohesion is tau0 and the initial slope alpha, with the same sd
// as the parameters (the delta method with a unit gradient) before the secant check widens it,
// and tau_s at P* is tau0 + alpha P* at the P* the file gives.
TEST(CalibrateCommand, ShearEnvelopeQuantitiesAreWrittenAndPrinted) {
  constexpr double kSameValue = 1e-9;  // relative
  kolsky::testing::ScratchDir dir("calibrate-cmd-derived");
  const auto in = dir / "case.h5";
  const auto out = dir / "out.h5";
  make_case(in);
  const auto r = kolsky::testing::run_kolsky(
      "calibrate " + in.string() +
      " --fit tau0,alpha --fracture --budget 20 --threshold-scan 0 --threads 2 --out " +
      out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("envelope quantity"), std::string::npos) << r.output;
  const data::CaseReader reader(out);
  const auto names = reader.read_strings("/calibration/parameters/name");
  const auto result = reader.read_vector("/calibration/parameters/result");
  const auto sd = reader.read_vector("/calibration/parameters/sd");
  auto param = [&](const std::string& n, const std::vector<double>& v) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == n) return v[i];
    }
    ADD_FAILURE() << n;
    return static_cast<double>(NAN);
  };
  const auto dn = reader.read_strings("/calibration/derived/name");
  const auto dv = reader.read_vector("/calibration/derived/value");
  const auto dsd = reader.read_vector("/calibration/derived/sd");
  const auto det = reader.read_int_vector("/calibration/derived/determined");
  const auto widened = reader.read_vector("/calibration/derived/secant_scale");
  const double p_star =
      reader.attribute_double("/calibration/derived", "representative_shear_pressure_Pa");
  const auto breaks = reader.attribute_int("/calibration/derived", "shear_breaks");
  std::printf("derived: %zu quantities, %lld shear breaks, P* = %g Pa\n", dn.size(),
              static_cast<long long>(breaks), p_star);
  ASSERT_EQ(dn.size(), breaks > 0 ? 3u : 2u);
  const double tau0 = param("tau0", result), alpha = param("alpha", result);
  for (std::size_t i = 0; i < dn.size(); ++i) {
    std::printf("  %s = %g, sd %g, determined %lld, secant scale %g\n", dn[i].c_str(), dv[i],
                dsd[i], static_cast<long long>(det[i]), widened[i]);
    if (dn[i] == "cohesion") {
      EXPECT_NEAR(dv[i], tau0, kSameValue * tau0);
      if (det[i]) EXPECT_NEAR(dsd[i] / widened[i], param("tau0", sd), kSameValue * tau0);
    } else if (dn[i] == "initial_pressure_slope") {
      EXPECT_NEAR(dv[i], alpha, kSameValue);
      if (det[i]) EXPECT_NEAR(dsd[i] / widened[i], param("alpha", sd), kSameValue);
    } else {
      EXPECT_EQ(dn[i], "shear_strength_at_p_star");
      EXPECT_NEAR(dv[i], tau0 + alpha * p_star, kSameValue * tau0);
    }
  }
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

// --typical / --fd-step ([calibration.typical] / [calibration.fd_step]): the internal unit of a
// linear-scale parameter and the finite-difference step in internal units, read with their
// units, applied, and refused with a clear message where they make no sense.
TEST(CalibrateCommand, TypicalAndStepAreReadAppliedAndCheckedByName) {
  kolsky::testing::ScratchDir dir("calibrate-cmd-typical");
  const auto toml = dir / "typical.toml";
  {
    std::ofstream f(toml);
    f << "[calibration]\nfit = [\"a\", \"b\"]\n[calibration.typical]\na = 0.01\n"
         "time_offset_us = 0.5\n[calibration.fd_step]\na = 0.2\n";
  }
  const CalibrationConfig c = read_calibration_config(toml);
  ASSERT_EQ(c.typical.size(), 2u);
  EXPECT_DOUBLE_EQ(c.typical.at("a"), 0.01);
  EXPECT_DOUBLE_EQ(c.typical.at("time_offset"), 0.5e-6);  // the unit suffix applies
  ASSERT_EQ(c.fd_step.size(), 1u);
  EXPECT_DOUBLE_EQ(c.fd_step.at("a"), 0.2);
  EXPECT_DOUBLE_EQ(parse_internal_steps("k=0.05, a=0.2", "--fd-step").at("k"), 0.05);
  EXPECT_THROW(parse_internal_steps("time_offset_us=0.1", "--fd-step"), data::InputError);

  const auto in = dir / "case.h5";
  const auto out = dir / "out.h5";
  make_case(in);
  // A fit that takes both: the modulus is still recovered, the time offset's unit and the
  // modulus's step set by name.
  auto r = kolsky::testing::run_kolsky(
      "calibrate " + in.string() +
      " --fit youngs_modulus,time_offset --start youngs_modulus_GPa=58 --typical "
      "time_offset_us=0.5 --fd-step youngs_modulus=0.01,time_offset=0.2 --budget 40 --threads 2 "
      "--out " +
      out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  {
    const data::CaseReader reader(out);
    const auto names = reader.read_strings("/calibration/parameters/name");
    const auto result = reader.read_vector("/calibration/parameters/result");
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == "youngs_modulus") {
        EXPECT_NEAR(result[i] / kTrueModulus, 1.0, kRecoveryTolerance);
      }
    }
  }
  struct Bad {
    std::string args, says;
  };
  for (const Bad& bad :
       std::vector<Bad>{{"--fit youngs_modulus --typical youngs_modulus_GPa=10", "log scale"},
                        {"--fit time_offset --typical time_offset_us=0", "must be positive"},
                        {"--fit time_offset --typical a=0.01", "not in the fit"},
                        {"--fit time_offset --fd-step time_offset_us=0.1", "no unit"},
                        {"--fit time_offset --fd-step time_offset=-1", "must be positive"}}) {
    r = kolsky::testing::run_kolsky("calibrate " + in.string() + " " + bad.args);
    EXPECT_EQ(r.exit_code, 2) << bad.args << "\n" << r.output;
    EXPECT_NE(r.output.find(bad.says), std::string::npos) << bad.args << "\n" << r.output;
  }
}

}  // namespace
}  // namespace kolsky::calibrate
