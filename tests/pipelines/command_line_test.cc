// Command-line errors caught by CLI11 itself (unknown flag, a value outside a choice list, a
// missing required option) are bad input: exit status 2 (docs/conventions.md "Errors"), with
// CLI11's message naming the option.
#include <gtest/gtest.h>

#include "test_support.h"

namespace kolsky {
namespace {

TEST(CommandLine, UnknownFlagExitsWithStatus2AndNamesIt) {
  const auto result = testing::run_kolsky("scenario check x.toml --no-such-flag");
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("--no-such-flag"), std::string::npos) << result.output;
}

TEST(CommandLine, ValueOutsideItsChoicesExitsWithStatus2AndNamesTheOption) {
  const auto result = testing::run_kolsky("pulses --case x.h5 --gauges-from bogus");
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("gauges-from"), std::string::npos) << result.output;
}

TEST(CommandLine, HelpExitsWithStatus0) {
  const auto result = testing::run_kolsky("--help");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("pulses"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace kolsky
