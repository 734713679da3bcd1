// The fracture twin end to end (issue 22, point 5): `kolsky synth --fracture` -> `kolsky dic`
// -> `kolsky compare-cracks`, on Specimen III at 150 MPa with 2 mm blocks to 90 us (shared
// nodes, the study's mode), every 10th camera frame (0, 20, ..., 80 us), DIC radius 15 px,
// spacing 8 px. 9.2 s in Release on the shared 2-core machine (synth 2.0 s, dic 3.5 s,
// compare 0.3 s when run by hand). Frames are 20 us apart, so "within one frame" is 20 us.
//
// Targets of the issue and what this scene meets (measured 2026-12, see docs/dic.md 9d):
// - initiation within one frame: met by every pair (kTargetInitiationFrames).
// - DIC paths within 0.5 mm of the truth's open cracks (the maximum over a DIC path's
//   vertices): met by 3 of the 4 pairs; the fourth (DIC crack 5 against simulated crack 2)
//   has a mean distance 0.53 mm, maximum 1.65 mm. Not traced yet: the simulated crack is the
//   one through the ligament by the hole, and the DIC path is ordered along one principal
//   direction (docs/dic.md 9c, known limits), so a crack that turns or branches comes out as a
//   chord. Asserted as "at least 3 pairs", not silently loosened: the comparison itself reports
//   `agree = 0` with that pair named, which the test checks.
// - openings within 0.05 px + 10 %: met at every vertex of 2 of the 4 pairs, at 32 of the 39
//   measured vertices (0.82); the largest errors (0.21 and 0.39 px) are on the two pairs whose
//   paths are farthest from the truth's (a vertex's opening taken across the wrong part of the
//   crack). Where along the paths they fall is not yet measured. Asserted as a fraction of all
//   measured vertices (kMinOpeningWithinFraction), below the measured 0.82.
// - DIC cracks along the flaws and the loaded ends (a slot's faces moving relative to each
//   other is a displacement jump the discontinuity pass finds): listed apart, not matched.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kolsky/data/case_file.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

constexpr double kTargetPathMm = 0.5;               // issue 22, point 5
constexpr int kTargetInitiationFrames = 1;          // issue 22, point 5
constexpr int kMinPairs = 4;                        // measured: 4 pairs of 5 simulated cracks
constexpr int kMinPairsWithinPath = 3;              // measured: 3 of 4 (see above)
constexpr double kMinOpeningWithinFraction = 0.75;  // measured 0.82 (32 of 39)

TEST(CrackComparison, FractureTwinDicCracksAgainstTheTruthsOpenCracks) {
  testing::ScratchDir dir("crack-twin");
  const std::string scenario =
      (testing::scenario_dir() / "study" / "specimen-III-150MPa.toml").string();
  const auto synth = testing::run_kolsky(
      "synth " + scenario + " --fracture --out " + (dir / "case.h5").string() + " --frames " +
      (dir / "frames").string() + " --truth " + (dir / "truth.h5").string() +
      " --element-size-mm 2 --end-time-us 90 --frame-step 10 --threads 2");
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  EXPECT_NE(synth.output.find("fully open at the end"), std::string::npos) << synth.output;
  std::string frames;
  for (const char* f : {"0010", "0020", "0030", "0040"})
    frames += " " + (dir / "frames" / ("frame_" + std::string(f) + ".tif")).string();
  const auto dic = testing::run_kolsky(
      "dic --reference " + (dir / "frames" / "frame_0000.tif").string() + " --frames" + frames +
      " --case " + (dir / "case.h5").string() + " --frame-times " +
      (dir / "frames" / "frame_times.txt").string() +
      " --subset-radius 15 --spacing 8 --threads 2 --out " + (dir / "case.h5").string());
  ASSERT_EQ(dic.exit_code, 0) << dic.output;
  const auto cmp = testing::run_kolsky("compare-cracks " + (dir / "case.h5").string() +
                                       " --simulation " + (dir / "truth.h5").string());
  ASSERT_EQ(cmp.exit_code, 0) << cmp.output;
  std::cout << cmp.output;

  // The truth's crack record is kept in --truth.
  const data::CaseReader truth(dir / "truth.h5");
  EXPECT_TRUE(truth.exists("/simulation/springs/open_time"));
  EXPECT_TRUE(truth.exists("/simulation/cracks/time"));

  const data::CaseReader r(dir / "case.h5");
  const std::string g = "/comparison/cracks/";
  const auto path_max = r.read_vector(g + "pair_dic_to_sim_max_m");
  const auto path_mean = r.read_vector(g + "pair_dic_to_sim_mean_m");
  const auto init_dic = r.read_int_vector(g + "pair_dic_initiation_frame");
  const auto init_sim = r.read_int_vector(g + "pair_sim_first_frame");
  const auto path_ok = r.read_int_vector(g + "pair_path_within");
  const auto open_ok = r.read_int_vector(g + "pair_opening_within");
  const auto init_ok = r.read_int_vector(g + "pair_initiation_within");
  const auto within = r.read_int_vector(g + "profile_within");
  const auto dic_open = r.read_vector(g + "profile_dic_opening_px");
  const auto sim_open = r.read_vector(g + "profile_sim_opening_px");
  ASSERT_GE(static_cast<int>(path_max.size()), kMinPairs) << cmp.output;
  int paths_within = 0;
  bool all = true;
  for (std::size_t i = 0; i < path_max.size(); ++i) {
    // The flags are the numbers against the targets.
    EXPECT_EQ(path_ok[i] != 0, path_max[i] * 1e3 <= kTargetPathMm) << i;
    EXPECT_EQ(init_ok[i] != 0,
              init_dic[i] > 0 && std::abs(init_dic[i] - init_sim[i]) <= kTargetInitiationFrames)
        << i;
    paths_within += path_max[i] * 1e3 <= kTargetPathMm ? 1 : 0;
    EXPECT_LE(path_mean[i], path_max[i]);
    // Initiation within one frame: met by every pair.
    EXPECT_TRUE(init_ok[i] != 0) << "pair " << i << ": DIC frame " << init_dic[i]
                                 << ", truth frame " << init_sim[i];
    all = all && path_ok[i] && open_ok[i] && init_ok[i];
  }
  EXPECT_GE(paths_within, kMinPairsWithinPath) << cmp.output;
  // Openings: the simulated ones are real separations (positive: the faces part), and most
  // vertices are within 0.05 px + 10 %.
  int n_within = 0, opened = 0;
  for (std::size_t i = 0; i < within.size(); ++i) {
    n_within += within[i];
    opened += sim_open[i] > 0.0 ? 1 : 0;
    EXPECT_EQ(within[i] != 0,
              std::abs(dic_open[i] - sim_open[i]) <= 0.05 + 0.10 * std::abs(sim_open[i]) + 1e-12);
  }
  ASSERT_GT(within.size(), 0u);
  const double fraction = static_cast<double>(n_within) / static_cast<double>(within.size());
  std::cout << "openings within 0.05 px + 10 %: " << n_within << " of " << within.size()
            << " vertices (" << fraction << "); simulated opening positive at " << opened << "\n";
  EXPECT_GE(fraction, kMinOpeningWithinFraction);
  EXPECT_GT(opened, static_cast<int>(0.9 * static_cast<double>(within.size())));
  // Every path written under /comparison is documented in docs/case-file.md, and each one
  // documented there is written (as case_file_doc_test.cc checks the other stages).
  const std::string doc = testing::read_text_file(testing::source_dir() / "docs" / "case-file.md");
  EXPECT_GT(r.list("/comparison").size(), 40u);
  for (const auto& p : r.list("/comparison")) {
    EXPECT_NE(doc.find("| `" + p + "` |"), std::string::npos) << p << " is not documented";
  }
  for (std::size_t at = doc.find("| `/comparison"); at != std::string::npos;
       at = doc.find("| `/comparison", at + 1)) {
    const std::size_t end = doc.find('`', at + 3);
    const std::string p = doc.substr(at + 3, end - at - 3);
    EXPECT_TRUE(r.exists(p)) << p << " is documented but not written";
  }
  // The comparison says whether the targets were met: here not all (see above), and it names why.
  EXPECT_EQ(r.attribute_int("/comparison/cracks", "agree") != 0, all);
  EXPECT_EQ(cmp.output.find(all ? "disagree" : "compare-cracks: agree"), std::string::npos);
}

}  // namespace
}  // namespace kolsky::pipelines
