// read_measurements (calibrate/measurements.h) on a case file whose experiment holds a NaN:
// refused naming the dataset and the sample, blamed on the experiment, not the simulation.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "kolsky/calibrate/measurements.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "test_support.h"

namespace kolsky::calibrate {
namespace {
using ::testing::HasSubstr;

TEST(Measurements, ANanInTheExperimentIsNamedAsTheExperiments) {
  testing::ScratchDir dir("measurements-nan");
  const auto path = dir / "c.h5";
  data::update_case_file(path, "/experiment/pulses", [](data::GroupWriter& g) {
    g.write("time_s", std::vector<double>{0.0, 1e-6, 2e-6, 3e-6}, "s");
    g.write("eps_r", std::vector<double>{0.0, -1e-4, -2e-4, -1e-4}, "1");
    g.write("eps_t", std::vector<double>{0.0, 1e-4, std::nan(""), 1e-4}, "1");
  });
  const data::CaseReader reader(path);
  try {
    read_measurements(reader, data::Camera{}, CaseDataOptions{});
    FAIL() << "a NaN in the measured record was accepted";
  } catch (const data::CaseFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/experiment/pulses/eps_t[2]"));
    EXPECT_THAT(e.what(), HasSubstr("the measured record, not the simulation"));
  }
}

}  // namespace
}  // namespace kolsky::calibrate
