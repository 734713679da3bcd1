// `kolsky tradeoff`: the quick plan runs, writes a self-contained page and CSV files with the
// documented columns, and behaves as physics says: against the finest mesh, the finer of the
// coarser meshes is closer; DIC errors are small against the exact field of the generated pair.
#include "kolsky/pipelines/tradeoff.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "kolsky/data/error.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {
using ::testing::HasSubstr;

// A sanity bound, not a tuned figure: sub-pixel DIC of a 1 %-noise, 10-bit pair with a
// 0.6 px sinusoid; an error above a tenth of a pixel means the correlation went wrong.
constexpr double kDicRmsErrorBoundPx = 0.1;
// At least this fraction of the grid correlates (the rest lies within a radius of the edge).
constexpr double kMinValidFraction = 0.4;

std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

TEST(Tradeoff, OptionsAreValidated) {
  std::string error;
  EXPECT_TRUE(TradeoffOptions{}.validate(&error)) << error;
  EXPECT_TRUE(TradeoffOptions::quick().validate(&error)) << error;
  TradeoffOptions o = TradeoffOptions::quick();
  o.element_sizes_m = {3e-3};
  EXPECT_FALSE(o.validate(&error));
  EXPECT_THAT(error, HasSubstr("two element sizes"));
  o.element_sizes_m = {3e-3, 3e-3};
  EXPECT_FALSE(o.validate(&error));
  o = TradeoffOptions::quick();
  o.subset_radii_px = {200};
  EXPECT_FALSE(o.validate(&error));
  EXPECT_THAT(error, HasSubstr("200 px"));
  const data::Scenario s =
      data::load_scenario(testing::scenario_dir() / "study" / "specimen-III.toml");
  o.num_threads = 0;
  EXPECT_THROW(run_tradeoff(s, o), data::InputError);
}

TEST(Tradeoff, QuickPlanWritesThePageAndCsvAndFinerMeshesAreCloser) {
  testing::ScratchDir dir("tradeoff");
  const data::Scenario s =
      data::load_scenario(testing::scenario_dir() / "study" / "specimen-III.toml");
  TradeoffOptions o = TradeoffOptions::quick();
  const TradeoffResult r = run_tradeoff(s, o);
  ASSERT_EQ(r.termination, TradeoffTermination::success) << r.message;
  const TradeoffFiles f = write_tradeoff(r, dir / "out");

  // The page: self-contained, every chart inline.
  const std::string html = testing::read_text_file(f.html);
  for (const char* fig : {"solver_gauge_error", "solver_crack_initiation", "solver_wall_time",
                          "solver_reflected", "solver_transmitted", "dic_error_speed"}) {
    EXPECT_THAT(html, HasSubstr(std::string("data-figure=\"") + fig + "\"")) << fig;
  }
  EXPECT_THAT(html, ::testing::Not(::testing::ContainsRegex("(src|href)=\"(https?:)?//")));
  EXPECT_THAT(html, ::testing::Not(HasSubstr("<link")));
  EXPECT_THAT(html, ::testing::Not(HasSubstr("<img")));  // plots are SVG, not pictures
  for (const auto& fig : f.figures) EXPECT_TRUE(std::filesystem::exists(fig)) << fig;

  // CSV: the documented columns, one row per case.
  const auto solver = read_csv(f.solver_csv);
  ASSERT_EQ(solver.size(), o.element_sizes_m.size() + 1);
  EXPECT_EQ(solver[0], solver_csv_columns());
  for (std::size_t k = 1; k < solver.size(); ++k) EXPECT_EQ(solver[k].size(), solver[0].size());
  const auto dic = read_csv(f.dic_csv);
  ASSERT_EQ(dic.size(), o.subset_radii_px.size() * o.interpolations.size() + 1);
  EXPECT_EQ(dic[0], dic_csv_columns());
  const auto gauges = read_csv(f.gauges_csv);
  EXPECT_EQ(gauges[0].size(), 1 + 2 * o.element_sizes_m.size());
  EXPECT_EQ(gauges[0][0], "face_time_us");

  // Physics sanity: coarse to fine, the error to the finest shrinks; the reference has none.
  auto runs = r.solver;
  std::sort(runs.begin(), runs.end(),
            [](const auto& a, const auto& b) { return a.element_size_m > b.element_size_m; });
  ASSERT_TRUE(runs.back().reference);
  EXPECT_EQ(runs.back().gauge_error, 0.0);
  for (std::size_t k = 0; k + 1 < runs.size(); ++k) {
    EXPECT_TRUE(runs[k].ok) << runs[k].message;
    EXPECT_GT(runs[k].gauge_error, 0.0);
    EXPECT_GT(runs[k].blocks, 0);
    EXPECT_LT(runs[k].blocks, runs[k + 1].blocks);
    if (k + 2 < runs.size()) {
      EXPECT_GT(runs[k].gauge_error, runs[k + 1].gauge_error)
          << runs[k].element_size_m << " m against " << runs[k + 1].element_size_m << " m";
    }
  }
  // The records are real pulses in the bar convention (compression positive): the reflected
  // one tensile (negative), the transmitted one compressive (positive).
  const auto& ref = runs.back();
  EXPECT_GT(ref.peak_reflected_strain, 0.0);
  EXPECT_GT(ref.peak_transmitted_strain, 0.0);
  EXPECT_LT(*std::min_element(ref.reflected_record.begin(), ref.reflected_record.end()),
            -0.5 * ref.peak_reflected_strain);
  EXPECT_GT(*std::max_element(ref.transmitted_record.begin(), ref.transmitted_record.end()),
            0.5 * ref.peak_transmitted_strain);
  // 100 MPa breaks the specimen within the quick end time, at every size.
  for (const auto& run : runs) {
    ASSERT_TRUE(std::isfinite(run.crack_initiation_s)) << run.element_size_m;
    EXPECT_GT(run.crack_initiation_s, 0.0);
    EXPECT_LT(run.crack_initiation_s, o.end_time_s);
    EXPECT_GT(run.broken_springs, 0);
    EXPECT_EQ(run.tension_breaks + run.shear_breaks, run.broken_springs);
  }
  EXPECT_EQ(ref.crack_initiation_difference_s, 0.0);

  // DIC: each case correlates most of the grid, close to the exact field.
  for (const auto& d : r.dic) {
    EXPECT_GT(d.valid_points, kMinValidFraction * d.points) << d.subset_radius_px;
    EXPECT_GT(d.compared_points, 0);
    EXPECT_LT(d.rms_error_px, kDicRmsErrorBoundPx) << d.subset_radius_px;
    EXPECT_GT(d.points_per_s, 0.0);
    EXPECT_LE(d.rms_error_px, d.max_error_px);
  }
}

}  // namespace
}  // namespace kolsky::pipelines
