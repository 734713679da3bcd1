// `kolsky compare-cracks` on bad input: a missing or foreign case file, a case file without the
// groups the comparison reads, and bad flag values. Case-file problems are data::CaseFileError
// (exit 3, docs/conventions.md) naming the file and the dataset; flags are data::InputError
// (exit 2) naming the flag, refused before any case file is opened. Nothing is written.
#include <gtest/gtest.h>

#include <string>

#include "kolsky/data/case_file.h"
#include "kolsky/data/scenario.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

constexpr int kInputErrorExit = 2;
constexpr int kCaseFileErrorExit = 3;

TEST(CompareCracksCommand, BadCaseFilesAndFlagsAreRefusedNamingTheFileOrFlag) {
  testing::ScratchDir dir("compare-cracks-bad");
  const std::string setup_only = (dir / "setup.h5").string();
  data::write_setup(setup_only,
                    data::load_scenario(testing::scenario_dir() / "study" / "specimen-I.toml"));

  auto r = testing::run_kolsky("compare-cracks " + (dir / "absent.h5").string());
  EXPECT_EQ(r.exit_code, kCaseFileErrorExit) << r.output;
  EXPECT_NE(r.output.find("absent.h5: no such case file"), std::string::npos) << r.output;

  testing::write_text_file(dir / "text.h5", "not a case file\n");
  r = testing::run_kolsky("compare-cracks " + (dir / "text.h5").string());
  EXPECT_EQ(r.exit_code, kCaseFileErrorExit) << r.output;
  EXPECT_NE(r.output.find("text.h5: not an HDF5 file"), std::string::npos) << r.output;

  // A case file without /dic/cracks (only /setup): the file and the group are named.
  r = testing::run_kolsky("compare-cracks " + setup_only);
  EXPECT_EQ(r.exit_code, kCaseFileErrorExit) << r.output;
  EXPECT_NE(r.output.find("setup.h5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/dic"), std::string::npos) << r.output;

  // The simulation case file missing.
  r = testing::run_kolsky("compare-cracks " + setup_only + " --simulation " +
                          (dir / "no-sim.h5").string());
  EXPECT_EQ(r.exit_code, kCaseFileErrorExit) << r.output;
  EXPECT_NE(r.output.find("no-sim.h5: no such case file"), std::string::npos) << r.output;

  for (const auto& [flags, name] : {std::pair{"--match-distance-mm -1", "--match-distance-mm"},
                                    std::pair{"--match-distance-mm 0", "--match-distance-mm"},
                                    std::pair{"--match-distance-mm nan", "--match-distance-mm"},
                                    std::pair{"--min-length-mm -2", "--min-length-mm"},
                                    std::pair{"--min-length-mm inf", "--min-length-mm"},
                                    std::pair{"--match-distance-mm far", "--match-distance-mm"}}) {
    // The flag is refused before the (absent) case file is opened.
    r = testing::run_kolsky("compare-cracks " + (dir / "absent.h5").string() + " " + flags);
    EXPECT_EQ(r.exit_code, kInputErrorExit) << flags << ": " << r.output;
    EXPECT_NE(r.output.find(name), std::string::npos) << flags << ": " << r.output;
  }
  const data::CaseReader reader(setup_only);
  EXPECT_FALSE(reader.exists("/comparison/cracks"));
}

}  // namespace
}  // namespace kolsky::pipelines
