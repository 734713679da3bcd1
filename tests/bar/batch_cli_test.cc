// `kolsky pulses` on spreadsheets as a lab exports them: the six real 945-steel shots of
// shared/data processed in one batch call straight from the .xls and .xlsx files, against the
// same shots converted to CSV by hand; units in headers and their override.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "test_support.h"

namespace kolsky {
namespace {
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kBatch = fs::path(KOLSKY_SHARED_DATA_DIR) / "real" / "yao-steel945-batch";
const std::string kSetup =
    " --time-col Time/s --incident-col incident_bar_signal --transmitted-col "
    "transmission_bar_signal --bar-diameter-mm 20 --bar-modulus-GPa 210 --bar-density-kg_m3 7800 "
    "--gauge-incident-mm 1020 --gauge-transmitted-mm 770 --specimen-diameter-mm 8 "
    "--specimen-length-mm 4 --polarity compression";

// The same six shots converted to CSV by hand (xlsx: the sheet XML's numbers copied as written,
// with Python's zipfile and ElementTree; xls: catdoc's xls2csv -g 15) and run through
// `kolsky pulses --batch-out` on those CSVs (docs/validation.md): peak stress (MPa), strain at
// the peak, mean strain rate (1/s).
struct ByHand {
  const char* shot;
  double peak_MPa, strain_at_peak, rate_per_s;
};
const ByHand kByHand[] = {
    {"945steel_compression_01", 1189.38863, 0.167719825, 2314.17327},
    {"945steel_compression_02", 1210.48363, 0.172549358, 2426.15622},
    {"945steel_compression_03", 1128.7629, 0.154560171, 2193.19995},
    {"945steel_compression_04", 1125.53654, 0.149447144, 2122.63094},
    {"945steel_compression_05", 1050.04983, 0.116053174, 1493.23495},
    {"945steel_compression_06", 1061.72224, 0.126456087, 1735.12186},
};
// The hand CSVs print 9 significant digits in the summary and the .xls by hand 15 digits.
constexpr double kSameNumbers = 1e-8;

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream h(line);
  for (std::string f; std::getline(h, f, ',');) names.push_back(f);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::stringstream s(line);
    std::string f;
    for (std::size_t i = 0; i < names.size() && std::getline(s, f, ','); ++i) row[names[i]] = f;
    rows.push_back(row);
  }
  return rows;
}

TEST(PulsesBatch, RealLabWorkbooksSameAsByHandCsv) {
  if (!fs::exists(kBatch)) GTEST_SKIP() << "no " << kBatch;
  testing::ScratchDir dir("pulses-batch");
  std::string gauges;
  for (const ByHand& s : kByHand)
    gauges += " --gauges " +
              (kBatch / (std::string(s.shot) + (s.shot[22] == '1' ? ".xls" : ".xlsx"))).string();
  const auto r =
      testing::run_kolsky("pulses" + kSetup + gauges + " --batch-out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("6 processed, 0 failed"));
  EXPECT_THAT(r.output, HasSubstr("incident: \xce\xbc\xce\xb5 = 1e-06 strain, from the header "
                                  "'incident_bar_signal/\xce\xbc\xce\xb5'"));
  const auto rows = read_csv(dir / "out" / "summary.csv");
  ASSERT_EQ(rows.size(), 6u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ByHand& h = kByHand[i];
    EXPECT_EQ(rows[i].at("shot"), h.shot);
    EXPECT_EQ(rows[i].at("status"), "ok");
    EXPECT_EQ(rows[i].at("samples"), "20000");
    EXPECT_NEAR(std::stod(rows[i].at("peak_stress_MPa")), h.peak_MPa, kSameNumbers * h.peak_MPa);
    EXPECT_NEAR(std::stod(rows[i].at("strain_at_peak")), h.strain_at_peak,
                kSameNumbers * h.strain_at_peak);
    EXPECT_NEAR(std::stod(rows[i].at("mean_strain_rate_per_s")), h.rate_per_s,
                kSameNumbers * h.rate_per_s);
    EXPECT_TRUE(fs::exists(dir / "out" / (std::string(h.shot) + ".h5")));
    EXPECT_TRUE(fs::exists(dir / "out" / (std::string(h.shot) + ".csv")));
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.md"));
}

TEST(PulsesBatch, FailedShotIsARowAndExit2) {
  if (!fs::exists(kBatch)) GTEST_SKIP() << "no " << kBatch;
  testing::ScratchDir dir("pulses-batch-bad");
  std::ofstream(dir / "broken.csv") << "Time/s,incident_bar_signal/ue,transmission_bar_signal/ue\n"
                                    << "0,1\n";
  const auto r = testing::run_kolsky(
      "pulses" + kSetup + " --gauges " + (kBatch / "945steel_compression_02.xlsx").string() +
      " --gauges " + (dir / "broken.csv").string() + " --batch-out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const auto rows = read_csv(dir / "out" / "summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("status"), "ok");
  EXPECT_EQ(rows[1].at("status"), "failed");
  // Two shots of one name, and an output onto an input, are refused before any work.
  const auto twice = testing::run_kolsky(
      "pulses" + kSetup + " --gauges " + (dir / "broken.csv").string() + " --gauges " +
      (dir / "broken.csv").string() + " --batch-out " + (dir / "o2").string());
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_THAT(twice.output, HasSubstr("both be written as 'broken'"));
  std::ofstream(dir / "shot.h5") << "x";
  const auto onto =
      testing::run_kolsky("pulses" + kSetup + " --gauges " + (dir / "shot.h5").string() +
                          " --batch-out " + dir.path().string());
  EXPECT_EQ(onto.exit_code, 2);
  EXPECT_THAT(onto.output, HasSubstr("would overwrite an input"));
}

TEST(PulsesBatch, StrainUnitOverridesTheHeaderAndContradictionIsRefused) {
  if (!fs::exists(kBatch)) GTEST_SKIP() << "no " << kBatch;
  testing::ScratchDir dir("pulses-units");
  const std::string shot = " --gauges " + (kBatch / "945steel_compression_02.xlsx").string();
  // Read as strain (not microstrain): the stresses scale by 1e6.
  const auto r = testing::run_kolsky("pulses" + kSetup + shot + " --strain-unit strain --out " +
                                     (dir / "a.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("from --strain-unit strain"));
  EXPECT_THAT(r.output, HasSubstr("peak stress (3-wave): 1.2105e+09 MPa"));
  const auto volts = testing::run_kolsky("pulses" + kSetup + shot + " --signal volts --out " +
                                         (dir / "b.h5").string());
  EXPECT_EQ(volts.exit_code, 2);
  EXPECT_THAT(volts.output, HasSubstr("contradicts the units read"));
}

}  // namespace
}  // namespace kolsky
