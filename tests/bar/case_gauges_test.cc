// Gauge records read back from a case file (bar/case_gauges.h): each of the three layouts is
// written with the project's case-file writer (data::update_case_file) and read back exactly;
// every kind of bad input raises data::CaseFileError naming the case file and the dataset.
#include "kolsky/bar/case_gauges.h"

#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "kolsky/data/error.h"
#include "test_support.h"

namespace kolsky::bar {
namespace {
namespace fs = std::filesystem;

constexpr std::size_t kSamples = 200;
constexpr double kDt = 0.2e-6, kStart = -50e-6;

std::vector<double> times(std::size_t n = kSamples) {
  std::vector<double> t;
  for (std::size_t k = 0; k < n; ++k) t.push_back(kStart + static_cast<double>(k) * kDt);
  return t;
}
std::vector<double> wave(double amplitude, std::size_t n = kSamples) {
  std::vector<double> v;
  for (std::size_t k = 0; k < n; ++k) v.push_back(amplitude * std::sin(0.05 * k));
  return v;
}

// Writes `group` with the given layout's dataset names; `edit` may spoil one of them.
void write_layout(const fs::path& path, CaseGaugeSource source,
                  const std::function<void(data::GroupWriter&, const CaseGaugeLayout&)>& body) {
  const CaseGaugeLayout l = case_gauge_layout(source);
  data::update_case_file(path, l.group, [&](data::GroupWriter& w) { body(w, l); });
}

void write_good(const fs::path& path, CaseGaugeSource source) {
  write_layout(path, source, [](data::GroupWriter& w, const CaseGaugeLayout& l) {
    w.write(l.time, times(), "s");
    w.write(l.incident, wave(-1e-3), "1");
    w.write(l.transmitted, wave(-2e-4), "1");
  });
}

// Expects a CaseFileError whose message holds every one of `parts`.
void expect_case_error(const fs::path& path, CaseGaugeSource source,
                       const std::vector<std::string>& parts) {
  try {
    const data::CaseReader reader(path);
    read_case_gauges(reader, source);
    ADD_FAILURE() << "no error for " << path;
  } catch (const data::CaseFileError& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg << " / " << p;
  }
}

TEST(CaseGauges, EachLayoutReadsBackExactly) {
  testing::ScratchDir dir("case-gauges");
  for (auto source :
       {CaseGaugeSource::experiment, CaseGaugeSource::synthetic, CaseGaugeSource::simulation}) {
    const fs::path path = dir / (std::string(case_gauge_source_name(source)) + ".h5");
    write_good(path, source);
    const data::CaseReader reader(path);
    const CaseGaugeRecord r = read_case_gauges(reader, source);
    EXPECT_EQ(r.group, case_gauge_layout(source).group);
    EXPECT_EQ(r.strains.incident, wave(-1e-3));
    EXPECT_EQ(r.strains.transmitted, wave(-2e-4));
    EXPECT_DOUBLE_EQ(r.strains.start_s, kStart);
    EXPECT_NEAR(r.strains.dt_s, kDt, 1e-12 * kDt);
    EXPECT_EQ(r.info.signal_unit, "1");
    EXPECT_EQ(r.info.time_s, times());
  }
}

TEST(CaseGauges, SourceNamesParse) {
  EXPECT_EQ(parse_case_gauge_source("synthetic", "--gauges-from"), CaseGaugeSource::synthetic);
  EXPECT_THROW(parse_case_gauge_source("scope", "--gauges-from"), data::InputError);
}

TEST(CaseGauges, MissingGroupNamesFileAndGroup) {
  testing::ScratchDir dir("case-gauges-group");
  const fs::path path = dir / "case.h5";
  write_good(path, CaseGaugeSource::experiment);  // only /experiment/gauges
  expect_case_error(path, CaseGaugeSource::simulation, {path.string(), "/simulation/gauges"});
  expect_case_error(path, CaseGaugeSource::synthetic, {path.string(), "/experiment/synthetic"});
}

TEST(CaseGauges, MissingDatasetNamesIt) {
  testing::ScratchDir dir("case-gauges-dataset");
  const fs::path path = dir / "case.h5";
  write_layout(path, CaseGaugeSource::synthetic,
               [](data::GroupWriter& w, const CaseGaugeLayout& l) {
                 w.write(l.time, times(), "s");
                 w.write(l.incident, wave(1e-3), "1");
               });
  expect_case_error(path, CaseGaugeSource::synthetic,
                    {path.string(), "/experiment/synthetic/transmitted_gauge"});
}

TEST(CaseGauges, TwoDimensionalChannelIsRefused) {
  testing::ScratchDir dir("case-gauges-2d");
  const fs::path path = dir / "case.h5";
  write_layout(path, CaseGaugeSource::simulation,
               [](data::GroupWriter& w, const CaseGaugeLayout& l) {
                 w.write(l.time, times(), "s");
                 data::RowMatrixXd two(kSamples / 2, 2);
                 two.setConstant(1e-4);
                 w.write(l.incident, two, "1");
                 w.write(l.transmitted, wave(1e-3), "1");
               });
  expect_case_error(path, CaseGaugeSource::simulation,
                    {path.string(), "/simulation/gauges/incident", "1-D"});
}

TEST(CaseGauges, LengthMismatchIsRefused) {
  testing::ScratchDir dir("case-gauges-length");
  const fs::path path = dir / "case.h5";
  write_layout(path, CaseGaugeSource::experiment,
               [](data::GroupWriter& w, const CaseGaugeLayout& l) {
                 w.write(l.time, times(), "s");
                 w.write(l.incident, wave(1e-3), "1");
                 w.write(l.transmitted, wave(1e-3, kSamples - 3), "1");
               });
  expect_case_error(path, CaseGaugeSource::experiment,
                    {path.string(), "/experiment/gauges/transmitted_strain", "197", "200"});
}

TEST(CaseGauges, MissingOrWrongUnitIsRefused) {
  testing::ScratchDir dir("case-gauges-unit");
  const fs::path wrong = dir / "wrong.h5";
  write_layout(wrong, CaseGaugeSource::synthetic,
               [](data::GroupWriter& w, const CaseGaugeLayout& l) {
                 w.write(l.time, times(), "us");
                 w.write(l.incident, wave(1e-3), "1");
                 w.write(l.transmitted, wave(1e-3), "1");
               });
  expect_case_error(wrong, CaseGaugeSource::synthetic,
                    {wrong.string(), "/experiment/synthetic/gauge_time", "'us'", "'s'"});

  const fs::path missing = dir / "missing.h5";
  write_good(missing, CaseGaugeSource::simulation);
  {
    H5::H5File file(missing.string(), H5F_ACC_RDWR);
    file.openDataSet("/simulation/gauges/transmitted").removeAttr("unit");
  }
  expect_case_error(missing, CaseGaugeSource::simulation,
                    {missing.string(), "/simulation/gauges/transmitted", "no 'unit'"});
}

TEST(CaseGauges, NonUniformShortOrNonFiniteRecordsAreRefused) {
  testing::ScratchDir dir("case-gauges-time");
  const fs::path uneven = dir / "uneven.h5";
  write_layout(uneven, CaseGaugeSource::experiment,
               [](data::GroupWriter& w, const CaseGaugeLayout& l) {
                 std::vector<double> t = times();
                 t[100] += 0.3 * kDt;  // one sample off the uniform base
                 w.write(l.time, t, "s");
                 w.write(l.incident, wave(1e-3), "1");
                 w.write(l.transmitted, wave(1e-3), "1");
               });
  expect_case_error(uneven, CaseGaugeSource::experiment,
                    {uneven.string(), "/experiment/gauges/time_s", "uniform", "sample 100"});

  const fs::path shorter = dir / "short.h5";
  write_layout(shorter, CaseGaugeSource::experiment,
               [](data::GroupWriter& w, const CaseGaugeLayout& l) {
                 w.write(l.time, times(10), "s");
                 w.write(l.incident, wave(1e-3, 10), "1");
                 w.write(l.transmitted, wave(1e-3, 10), "1");
               });
  expect_case_error(shorter, CaseGaugeSource::experiment,
                    {shorter.string(), "/experiment/gauges/time_s", "10 samples"});

  const fs::path nan = dir / "nan.h5";
  write_layout(nan, CaseGaugeSource::experiment,
               [](data::GroupWriter& w, const CaseGaugeLayout& l) {
                 std::vector<double> v = wave(1e-3);
                 v[7] = std::nan("");
                 w.write(l.time, times(), "s");
                 w.write(l.incident, v, "1");
                 w.write(l.transmitted, wave(1e-3), "1");
               });
  expect_case_error(nan, CaseGaugeSource::experiment,
                    {nan.string(), "/experiment/gauges/incident_strain", "index 7"});
}

}  // namespace
}  // namespace kolsky::bar
