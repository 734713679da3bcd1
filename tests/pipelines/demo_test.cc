// `kolsky demo --quick`: the calibration stage recovers the truth of the embedded twin (issue 8:
// "the calibrated parameters come back within the twin experiment's tolerance of the truth").
// The chain and the case-file layout are checked by case_file_doc_test.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kolsky/data/case_file.h"
#include "test_support.h"

namespace kolsky {
namespace {

// The twin's tolerance (issue 7, elastic twin): within 2 % of the truth, and the truth within two
// reported standard deviations.
constexpr double kTwinRelativeTolerance = 0.02;
constexpr double kTwinSigmaCoverage = 2.0;
// Before the gauge-superposition fix the reflected block misfit by 12 noise levels at the
// truth; a fit within the noise ends near 1.
constexpr double kMaxFinalRmsNoiseLevels = 1.5;

// The demo fits the specimen's Young's modulus from a start 30 % off; the truth is the modulus
// of the scenario the synthetic experiment was made from (/setup, written by `kolsky synth`).
TEST(Demo, QuickCalibrationRecoversTheTrueModulusWithinTheTwinTolerance) {
  testing::ScratchDir dir("demo-calibration");
  const auto result = testing::run_kolsky("demo --quick --out " + dir.path().string());
  ASSERT_EQ(result.exit_code, 0) << result.output << testing::read_text_file(dir / "demo.log");
  const data::CaseReader reader(dir / "case.h5");
  const double truth =
      data::read_setup(data::CaseReader(dir / "truth.h5")).material.youngs_modulus_Pa;
  const auto names = reader.read_strings("/calibration/parameters/name");
  const auto result_values = reader.read_vector("/calibration/parameters/result");
  const auto sd = reader.read_vector("/calibration/parameters/sd");
  double value = NAN, value_sd = NAN;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "youngs_modulus") {
      value = result_values[i];
      value_sd = sd[i];
    }
  }
  ASSERT_TRUE(std::isfinite(value)) << "no youngs_modulus in /calibration";
  const double error = std::abs(value - truth);
  EXPECT_LE(error, kTwinRelativeTolerance * truth)
      << "youngs_modulus = " << value << " +- " << value_sd << " Pa, truth " << truth;
  ASSERT_TRUE(std::isfinite(value_sd) && value_sd > 0.0) << "sd = " << value_sd;
  EXPECT_LE(error, kTwinSigmaCoverage * value_sd)
      << "youngs_modulus = " << value << " +- " << value_sd << " Pa, truth " << truth;
  const auto block_names = reader.read_strings("/calibration/blocks/name");
  const auto rms_final = reader.read_vector("/calibration/blocks/rms_final");
  for (std::size_t b = 0; b < block_names.size(); ++b) {
    EXPECT_LT(rms_final[b], kMaxFinalRmsNoiseLevels) << block_names[b];
  }
}

}  // namespace
}  // namespace kolsky
