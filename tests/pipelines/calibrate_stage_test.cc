// The calibrate stage called from C++ (kolsky/pipelines/calibrate_stage.h) on a cheap CDEM twin:
// a 10 x 20 mm rectangle in 3 mm blocks whose measured pulses are the truth run's with gauge
// noise (gauges only); the modulus fitted from 30 % off, /calibration written, the callbacks,
// an interrupt before the first run and bad options.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <string>
#include <vector>

#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/calibrate_stage.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

constexpr double kTrueModulusPa = 44.9e9;
constexpr double kRecoveryTolerance = 0.02;  // as tests/calibrate/cmd_calibrate_test.cc
constexpr int kBudget = 12;

constexpr const char* kTwin = R"(
name = "calibrate-stage-twin"
[bars.incident]
length_mm = 1500
diameter_mm = 50
gauge_distance_mm = 400
youngs_modulus_GPa = 200
poisson_ratio = 0.29
density_kg_m3 = 7850
[bars.transmitted]
length_mm = 1500
diameter_mm = 50
gauge_distance_mm = 400
youngs_modulus_GPa = 200
poisson_ratio = 0.29
density_kg_m3 = 7850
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
peak_MPa = 15
duration_us = 60
rise_us = 20
[mesh]
max_element_size_mm = 3
[camera]
frame_rate_fps = 500000
frame_count = 30
pixel_size_mm = 0.1
width_px = 924
height_px = 768
specimen_centre_px = [462, 384]
[output]
end_time_us = 60
)";

// /setup and /experiment/pulses of the twin: the truth run's face pulses with 1 microstrain of
// gauge noise.
void make_twin_case(const fs::path& path) {
  const data::Scenario scene = data::parse_scenario(kTwin, "twin.toml");
  data::write_setup(path, scene);
  const calibrate::CdemForwardModel model(scene);
  const calibrate::ForwardResult truth = model.run({{"youngs_modulus", kTrueModulusPa}});
  ASSERT_TRUE(truth.ok()) << truth.message;
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 1e-6);
  std::vector<double> t, ei, er, et, st;
  for (double s = -10e-6; s <= 60e-6; s += 0.2e-6) {
    t.push_back(s);
    ei.push_back(truth.shot->gauge(calibrate::GaugeChannel::incident, s) + noise(rng));
    er.push_back(truth.shot->gauge(calibrate::GaugeChannel::reflected, s) + noise(rng));
    et.push_back(truth.shot->gauge(calibrate::GaugeChannel::transmitted, s) + noise(rng));
    st.push_back(truth.shot->gauge(calibrate::GaugeChannel::stress, s));
  }
  data::update_case_file(path, "/experiment/pulses", [&](data::GroupWriter& g) {
    g.write("time_s", t, "s");
    g.write("eps_i", ei, "1");
    g.write("eps_r", er, "1");
    g.write("eps_t", et, "1");
    g.write("stress_Pa", st, "Pa");
  });
}

CalibrateOptions modulus_fit(const fs::path& in, const fs::path& out) {
  CalibrateOptions o;
  o.case_file = in.string();
  o.out = out.string();
  o.fit = "youngs_modulus";
  o.start = "youngs_modulus_GPa=58.37";  // 1.3 x the truth
  o.budget = kBudget;
  o.threads = 2;
  o.no_dic = true;
  return o;
}

double fitted_modulus(const calibrate::Summary& s) {
  for (const auto& p : s.parameters)
    if (p.name == "youngs_modulus") return p.value;
  return 0.0;
}

TEST(CalibrateStage, FitsTheTwinsModulusFrom30PercentOffAndWritesCalibrationToOut) {
  testing::ScratchDir dir("calibrate-stage");
  make_twin_case(dir / "case.h5");
  CalibrateOptions o = modulus_fit(dir / "case.h5", dir / "out.h5");
  std::vector<std::string> log;
  double last_done = -1.0, last_total = 0.0;
  o.callbacks.log = [&](const std::string& line) { log.push_back(line); };
  o.callbacks.progress = [&](const std::string& phase, double done, double total) {
    EXPECT_EQ(phase, "calibrate");
    EXPECT_GE(done, last_done);
    last_done = done;
    last_total = total;
  };
  std::string error;
  ASSERT_TRUE(o.validate(&error)) << error;
  const CalibrateSummary r = calibrate_stage(o);
  ASSERT_EQ(r.termination, StageTermination::finished) << r.message;
  EXPECT_EQ(r.written, dir / "out.h5");
  EXPECT_NEAR(fitted_modulus(r.result) / kTrueModulusPa, 1.0, kRecoveryTolerance);
  EXPECT_EQ(last_total, kBudget);
  EXPECT_GT(last_done, 0.0);
  EXPECT_LE(last_done, r.result.simulations);  // the sd runs come after the last iteration
  EXPECT_LE(r.result.simulations, kBudget);
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.front(), "kolsky calibrate: meshing calibrate-stage-twin");
  EXPECT_TRUE(std::find(log.begin(), log.end(), "  stage  iter         cost   sims   wall_s") !=
              log.end());
  EXPECT_EQ(log.back(), "wrote " + (dir / "out.h5").string() + " /calibration");

  const data::CaseReader out(dir / "out.h5");
  EXPECT_EQ(out.attribute_string("/calibration", "termination"),
            calibrate::termination_name(r.result.termination));
  EXPECT_EQ(out.attribute_int("/calibration", "simulations"), r.result.simulations);
  const data::CaseReader in(dir / "case.h5");
  EXPECT_FALSE(in.exists("/calibration/parameters"));
}

TEST(CalibrateStage, AnInterruptBeforeTheFirstRunKeepsTheStartMarkedInterrupted) {
  testing::ScratchDir dir("calibrate-stage-interrupt");
  make_twin_case(dir / "case.h5");
  CalibrateOptions o = modulus_fit(dir / "case.h5", dir / "case.h5");
  const std::atomic<bool> stop{true};
  o.callbacks.interrupt = &stop;
  const CalibrateSummary r = calibrate_stage(o);
  EXPECT_EQ(r.termination, StageTermination::interrupted) << r.message;
  EXPECT_EQ(r.result.termination, calibrate::Termination::interrupted);
  const data::CaseReader c(dir / "case.h5");
  EXPECT_EQ(c.attribute_string("/calibration", "termination"), "interrupted");
}

TEST(CalibrateStage, BadOptionsAreRefusedNamingTheFlagBeforeCalibrationIsWritten) {
  testing::ScratchDir dir("calibrate-stage-bad");
  std::string error;
  CalibrateOptions none;
  EXPECT_FALSE(none.validate(&error));
  EXPECT_NE(error.find("CASE"), std::string::npos) << error;
  CalibrateOptions scan = modulus_fit(dir / "case.h5", dir / "out.h5");
  scan.threshold_scan = -3;
  EXPECT_FALSE(scan.validate(&error));
  EXPECT_NE(error.find("--threshold-scan"), std::string::npos) << error;

  CalibrateOptions missing = modulus_fit(dir / "absent.h5", dir / "out.h5");
  try {
    calibrate_stage(missing);
    ADD_FAILURE() << "no InputError";
  } catch (const data::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.h5: no such case file"), std::string::npos)
        << e.what();
  }
  make_twin_case(dir / "case.h5");
  CalibrateOptions unknown = modulus_fit(dir / "case.h5", dir / "out.h5");
  unknown.fit = "stiffness";
  try {
    calibrate_stage(unknown);
    ADD_FAILURE() << "no InputError";
  } catch (const data::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--fit: unknown parameter 'stiffness'"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out.h5"));
}

}  // namespace
}  // namespace kolsky::pipelines
