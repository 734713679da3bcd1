// The pulses stage called from C++ (kolsky/pipelines/pulses_stage.h) on a synthetic shot from 1D
// theory (tests/bar/synthetic_shot.h: a quasi-static linear specimen between steel bars): the
// stress against the generator's, the case file against bar::analyze_pulses called on the same
// strains, its callbacks, a failed batch shot and bad options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "../bar/synthetic_shot.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/pulses_stage.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

constexpr double kSpecimenModulusPa = 5e9;
// The record is written with 12 significant digits; the stage's results and a direct
// bar::analyze_pulses of the unrounded strains agree to this, relative to each series' largest
// magnitude (as tests/bar/pulses_cli_test.cc's kSameResult).
constexpr double kSameResult = 1e-8;

struct SyntheticShot {
  data::BarSetup bars = bar::testing::steel_bars();
  bar::SpecimenSection specimen = bar::cylinder_section(0.010, 0.005);
  bar::testing::Shot shot;
  bar::GaugeStrains strains;
};

SyntheticShot make_shot() {
  SyntheticShot s;
  s.shot = bar::testing::quasi_static_shot(
      s.bars, s.specimen, [](double e) { return kSpecimenModulusPa * e; },
      [](double t) { return bar::testing::trapezoid(t, 5e-4, 20e-6, 150e-6); }, 900e-6, 0.02e-6);
  s.strains = bar::testing::record(s.bars, s.shot, -300e-6, 900e-6, 0.2e-6, 0.0, 0.0, 0.0, 1);
  return s;
}

void write_record(const fs::path& path, const bar::GaugeStrains& g) {
  std::ofstream out(path);
  out.precision(12);
  out << "time_s,incident,transmitted\n";
  for (std::size_t k = 0; k < g.incident.size(); ++k)
    out << g.start_s + static_cast<double>(k) * g.dt_s << "," << g.incident[k] << ","
        << g.transmitted[k] << "\n";
}

// The flags of tests/bar/pulses_cli_test.cc: the bars and specimen of the generator.
PulsesOptions options_for(const fs::path& record, const fs::path& case_path) {
  PulsesOptions o;
  o.gauges = {record.string()};
  o.out = case_path.string();
  o.time_col = "time_s";
  o.incident_cols = {"incident"};
  o.transmitted_cols = {"transmitted"};
  o.bar_diameter_mm = 20;
  o.bar_modulus_GPa = 200;
  o.bar_density = 7850;
  o.bar_poisson = 0.29;
  o.gauge_incident_mm = 600;
  o.gauge_transmitted_mm = 400;
  o.specimen_diameter_mm = 10;
  o.specimen_length_mm = 5;
  return o;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

void expect_same_series(const std::vector<double>& stage, const std::vector<double>& direct,
                        const std::string& name) {
  ASSERT_EQ(stage.size(), direct.size()) << name;
  const double scale = max_abs(direct);
  ASSERT_GT(scale, 0.0) << name;
  double diff = 0.0;
  for (std::size_t k = 0; k < stage.size(); ++k)
    diff = std::max(diff, std::abs(stage[k] - direct[k]));
  EXPECT_LE(diff, kSameResult * scale) << name;
}

TEST(PulsesStage, SyntheticShotGivesTheGeneratorsStressAndTheBarAnalysisOfTheSameStrains) {
  testing::ScratchDir dir("pulses-stage");
  const SyntheticShot s = make_shot();
  write_record(dir / "shot.csv", s.strains);
  PulsesOptions o = options_for(dir / "shot.csv", dir / "case.h5");
  o.csv = (dir / "histories.csv").string();
  std::vector<std::string> log, notices;
  o.callbacks.log = [&](const std::string& line) { log.push_back(line); };
  o.callbacks.notice = [&](const std::string& line) { notices.push_back(line); };
  std::string error;
  ASSERT_TRUE(o.validate(&error)) << error;

  const PulsesSummary r = pulses_stage(o);
  ASSERT_EQ(r.termination, StageTermination::finished) << r.message;
  ASSERT_EQ(r.shots.size(), 1u);
  const PulsesShot& shot = r.shots.front();
  EXPECT_TRUE(shot.ok);
  EXPECT_EQ(shot.samples, s.strains.incident.size());
  EXPECT_EQ(shot.case_path, dir / "case.h5");
  EXPECT_TRUE(fs::exists(dir / "histories.csv"));
  // The account goes to the log callback, line by line; the sign convention is stated.
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log.front().find("shot.csv"), std::string::npos) << log.front();
  EXPECT_TRUE(std::any_of(log.begin(), log.end(), [](const std::string& l) {
    return l.find("compression positive") != std::string::npos;
  }));
  EXPECT_NE(log.back().find("wrote " + (dir / "case.h5").string()), std::string::npos)
      << log.back();
  EXPECT_EQ(notices.size(), shot.warnings);

  // Against the generator: the specimen's peak stress, to 1 % (as tests/bar/pulses_cli_test.cc).
  const double truth_peak =
      *std::max_element(s.shot.truth.stress.begin(), s.shot.truth.stress.end());
  EXPECT_NEAR(shot.summary.peak_stress_Pa, truth_peak, 0.01 * truth_peak);

  // Against bar::analyze_pulses of the unrounded strains: the case file holds the same result.
  bar::PulseResult direct = bar::analyze_pulses(s.bars, s.specimen, s.strains, bar::PulseOptions{});
  ASSERT_EQ(direct.termination, bar::PulseTermination::success) << direct.message;
  const data::CaseReader reader(dir / "case.h5");
  const std::string g = "/experiment/pulses/";
  expect_same_series(reader.read_vector(g + "stress_Pa"), direct.histories.stress_Pa, "stress_Pa");
  expect_same_series(reader.read_vector(g + "strain"), direct.histories.strain, "strain");
  expect_same_series(reader.read_vector(g + "strain_rate_per_s"),
                     direct.histories.strain_rate_per_s, "strain_rate_per_s");
  EXPECT_NEAR(reader.attribute_double("/experiment/pulses", "peak_stress_Pa"),
              direct.summary.peak_stress_Pa, kSameResult * direct.summary.peak_stress_Pa);
  EXPECT_TRUE(reader.exists("/experiment/gauges/time_s"));
}

TEST(PulsesStage, ABatchWithABadShotWritesTheOthersAndTheSummaryAndReportsFailed) {
  testing::ScratchDir dir("pulses-stage-batch");
  const SyntheticShot s = make_shot();
  write_record(dir / "good.csv", s.strains);
  testing::write_text_file(dir / "bad.csv", "time_s,other\n0,1\n1e-7,2\n");
  PulsesOptions o = options_for(dir / "good.csv", "");
  o.out.clear();
  o.gauges = {(dir / "good.csv").string(), (dir / "bad.csv").string()};
  o.batch_out = (dir / "batch").string();
  std::vector<std::string> notices;
  o.callbacks.notice = [&](const std::string& line) { notices.push_back(line); };
  std::string error;
  ASSERT_TRUE(o.validate(&error)) << error;
  const PulsesSummary r = pulses_stage(o);
  EXPECT_EQ(r.termination, StageTermination::failed);
  EXPECT_EQ(r.message, "1 of 2 shots failed (see summary.csv)");
  ASSERT_EQ(r.shots.size(), 2u);
  EXPECT_TRUE(r.shots[0].ok) << r.shots[0].message;
  EXPECT_EQ(r.shots[0].name, "good");
  EXPECT_TRUE(fs::exists(dir / "batch" / "good.h5"));
  EXPECT_FALSE(r.shots[1].ok);
  EXPECT_NE(r.shots[1].message.find("incident"), std::string::npos) << r.shots[1].message;
  EXPECT_FALSE(fs::exists(dir / "batch" / "bad.h5"));
  EXPECT_EQ(r.batch_summary_csv, dir / "batch" / "summary.csv");
  EXPECT_TRUE(fs::exists(r.batch_summary_csv));
  EXPECT_TRUE(std::any_of(notices.begin(), notices.end(), [](const std::string& l) {
    return l.find("shot bad failed") != std::string::npos;
  }));
}

TEST(PulsesStage, BadOptionsAreRefusedNamingTheFlagBeforeAnythingIsWritten) {
  testing::ScratchDir dir("pulses-stage-bad");
  const SyntheticShot s = make_shot();
  write_record(dir / "shot.csv", s.strains);
  std::string error;

  PulsesOptions both = options_for(dir / "shot.csv", dir / "case.h5");
  both.case_in = (dir / "other.h5").string();
  EXPECT_FALSE(both.validate(&error));
  EXPECT_NE(error.find("--case"), std::string::npos) << error;
  EXPECT_THROW(pulses_stage(both), data::InputError);

  PulsesOptions no_out = options_for(dir / "shot.csv", "");
  EXPECT_FALSE(no_out.validate(&error));
  EXPECT_NE(error.find("--out"), std::string::npos) << error;

  PulsesOptions batch_with_out = options_for(dir / "shot.csv", dir / "case.h5");
  batch_with_out.batch_out = (dir / "batch").string();
  EXPECT_FALSE(batch_with_out.validate(&error));
  EXPECT_NE(error.find("--batch-out"), std::string::npos) << error;

  // A setup missing the specimen is refused after reading, still before writing.
  PulsesOptions no_specimen = options_for(dir / "shot.csv", dir / "case.h5");
  no_specimen.specimen_length_mm.reset();
  ASSERT_TRUE(no_specimen.validate(&error)) << error;
  try {
    pulses_stage(no_specimen);
    ADD_FAILURE() << "no InputError";
  } catch (const data::InputError& e) {
    EXPECT_EQ(e.key(), "--specimen-diameter-mm") << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "case.h5"));
  EXPECT_FALSE(fs::exists(dir / "batch"));
}

}  // namespace
}  // namespace kolsky::pipelines
