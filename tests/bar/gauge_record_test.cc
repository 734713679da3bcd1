// Reading untidy gauge exports: every bad-input case of issue 3, point 1.
#include "kolsky/bar/gauge_record.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "kolsky/data/error.h"

namespace kolsky::bar {
namespace {
using ::testing::HasSubstr;

// A clean shot of n samples at dt: time, incident, transmitted.
std::string csv(int n, double dt, const std::string& header = "time_s,inc_V,tra_V\n",
                char delim = ',') {
  std::ostringstream s;
  s.precision(12);
  s << header;
  for (int k = 0; k < n; ++k)
    s << k * dt << delim << std::sin(0.01 * k) << delim << 0.5 * std::cos(0.01 * k) << "\n";
  return s.str();
}

TableRequest request(std::string time, std::vector<std::string> cols) {
  TableRequest r;
  r.time_column = std::move(time);
  r.columns = std::move(cols);
  return r;
}

TEST(GaugeRecord, ColumnsByNameAndPosition) {
  const std::string text = csv(100, 1e-7);
  const GaugeTable a = parse_gauge_table(text, "a.csv", request("time_s", {"inc_V", "TRA_V"}), {});
  const GaugeTable b = parse_gauge_table(text, "a.csv", request("1", {"2", "3"}), {});
  ASSERT_EQ(a.columns.size(), 2u);
  EXPECT_EQ(a.columns[0], b.columns[0]);
  EXPECT_EQ(a.columns[1], b.columns[1]);
  EXPECT_EQ(a.column_names[0], "inc_V");
  EXPECT_NEAR(a.dt_s, 1e-7, 1e-15);
  EXPECT_NEAR(a.columns[1][10], 0.5 * std::cos(0.1), 1e-9);
  EXPECT_TRUE(a.warnings.empty());
}

TEST(GaugeRecord, ScopeHeaderNonUtf8AndUnitFromHeader) {
  // Scope settings above the data, Latin-1 bytes (0xB5 micro, 0xB0 degree), CRLF ends.
  std::string header =
      "Model,DPO\xb5 3034\r\nSample Interval,1.00E-01\r\nTemp (\xb0"
      "C),21\r\n\r\n"
      "Time (us),Incident (V),Transmitted (V)\r\n";
  std::string text = csv(200, 0.1, header);
  const GaugeTable t = parse_gauge_table(text, "scope.csv", request("Time (us)", {"2", "3"}), {});
  EXPECT_NEAR(t.dt_s, 1e-7, 1e-15);
  EXPECT_TRUE(has_warning(t.warnings, "time_unit_from_header"));
  EXPECT_EQ(t.metadata.at("Sample Interval"), "1.00E-01");
  EXPECT_EQ(t.columns[0].size(), 200u);
  // A name with a non-UTF-8 byte is still matched byte for byte.
  std::string text2 = csv(50, 1e-6, "t\xb5,a,b\n");
  EXPECT_NO_THROW(parse_gauge_table(text2, "x.csv", request("t\xb5", {"a"}), {}));
}

TEST(GaugeRecord, TektronixSettingsBesideTheData) {
  std::ostringstream s;
  s << "\"Record Length\",50,\"Points\",-8.0e-005,-2.0e-002\r\n";
  s << "\"Sample Interval\",8.0e-009,s,-7.9992e-005,-2.1e-002\r\n";
  for (int k = 2; k < 50; ++k) s << ",,," << -8.0e-5 + k * 8e-9 << "," << 0.001 * k << "\r\n";
  const GaugeTable t = parse_gauge_table(s.str(), "tek.csv", request("4", {"5"}), {});
  EXPECT_EQ(t.columns[0].size(), 50u);
  EXPECT_NEAR(t.dt_s, 8e-9, 1e-15);
  EXPECT_EQ(t.metadata.at("Sample Interval"), "8.0e-009");
}

TEST(GaugeRecord, DecimalCommaAndSemicolons) {
  std::string text = "zeit;kanal1;kanal2\n";
  for (int k = 0; k < 40; ++k)
    text += std::to_string(k) + ",5e-7;0," + std::to_string(k) + ";-1,25\n";
  const GaugeTable t = parse_gauge_table(text, "de.csv", request("zeit", {"kanal1", "kanal2"}), {});
  EXPECT_TRUE(has_warning(t.warnings, "decimal_comma"));
  EXPECT_NEAR(t.columns[1][3], -1.25, 1e-12);
  EXPECT_NEAR(t.columns[0][7], 0.7, 1e-12);
  EXPECT_NEAR(t.time_s[2], 2.5e-7, 1e-15);  // "2,5e-7"
}

TEST(GaugeRecord, WhitespaceSeparated) {
  std::string text = "# t   a   b\n";
  for (int k = 0; k < 30; ++k) text += "  " + std::to_string(k * 1e-6) + "   1.5\t  2.5\n";
  const GaugeTable t = parse_gauge_table(text, "w.txt", request("1", {"3"}), {});
  EXPECT_EQ(t.columns[0].size(), 30u);
  EXPECT_DOUBLE_EQ(t.columns[0][4], 2.5);
}

TEST(GaugeRecord, CoarseTimeColumnRebuilt) {
  // 1e-7 s sampling printed in microseconds with one decimal: pairs of equal times.
  std::string text = "t_us,a\n";
  for (int k = 0; k < 100; ++k) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f,%d\n", k * 0.05, k);
    text += buf;
  }
  const GaugeTable t = parse_gauge_table(text, "c.csv", request("t_us", {"a"}), {});
  EXPECT_TRUE(has_warning(t.warnings, "coarse_time_column"));
  // From the first and last time and the count: (4.9 us rounded to 5.0 us) / 99.
  EXPECT_NEAR(t.dt_s, 5.0e-6 / 99.0, 1e-15);
  TableOptions given;
  given.sample_interval_s = 5e-8;
  const GaugeTable g = parse_gauge_table(text, "c.csv", request("t_us", {"a"}), given);
  EXPECT_DOUBLE_EQ(g.dt_s, 5e-8);
  EXPECT_NEAR(g.time_s[99], 99 * 5e-8, 1e-15);
}

TEST(GaugeRecord, MissingColumnNamesTheColumnAndTheChoices) {
  try {
    parse_gauge_table(csv(50, 1e-6), "m.csv", request("time_s", {"strain_1"}), {});
    FAIL() << "no error";
  } catch (const data::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("strain_1"));
    EXPECT_THAT(e.what(), HasSubstr("inc_V"));
    EXPECT_EQ(e.file(), "m.csv");
  }
  EXPECT_THROW(parse_gauge_table(csv(50, 1e-6), "m.csv", request("time_s", {"7"}), {}),
               data::InputError);
}

TEST(GaugeRecord, NonNumericValueNamesLineAndColumn) {
  std::string text = csv(50, 1e-6);
  const auto pos = text.find("\n", text.find("\n", text.find("\n") + 1) + 1);  // after line 3
  text.insert(pos + 1, "0.000003,abc,0.1\n");
  try {
    parse_gauge_table(text, "n.csv", request("time_s", {"inc_V", "tra_V"}), {});
    FAIL() << "no error";
  } catch (const data::InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_THAT(e.what(), HasSubstr("abc"));
    EXPECT_THAT(e.what(), HasSubstr("inc_V"));
  }
}

TEST(GaugeRecord, NaNIsAnError) {
  std::string text = "t,a\n";
  for (int k = 0; k < 40; ++k)
    text += std::to_string(k * 1e-6) + "," + (k == 20 ? "NaN" : "1.0") + "\n";
  try {
    parse_gauge_table(text, "nan.csv", request("t", {"a"}), {});
    FAIL() << "no error";
  } catch (const data::InputError& e) {
    EXPECT_EQ(e.line(), 22);
    EXPECT_THAT(e.what(), HasSubstr("NaN"));
  }
}

TEST(GaugeRecord, TimeGoingBackwardsIsAnError) {
  std::string text = "t,a\n";
  for (int k = 0; k < 40; ++k) text += std::to_string(k == 30 ? 1e-6 : k * 1e-6) + ",1.0\n";
  try {
    parse_gauge_table(text, "b.csv", request("t", {"a"}), {});
    FAIL() << "no error";
  } catch (const data::InputError& e) {
    EXPECT_EQ(e.line(), 32);
    EXPECT_THAT(e.what(), HasSubstr("backwards"));
  }
}

TEST(GaugeRecord, ClippedChannelWarns) {
  std::string text = "t,a,b\n";
  for (int k = 0; k < 200; ++k) {
    const double v = std::min(2.0 * std::sin(0.05 * k), 1.5);  // flat at the ADC's top
    text += std::to_string(k * 1e-6) + "," + std::to_string(v) + "," +
            std::to_string(std::sin(0.05 * k)) + "\n";
  }
  const GaugeTable t = parse_gauge_table(text, "clip.csv", request("t", {"a", "b"}), {});
  ASSERT_TRUE(has_warning(t.warnings, "clipped_channel"));
  int count = 0;
  for (const auto& w : t.warnings)
    if (w.code == "clipped_channel") {
      ++count;
      EXPECT_THAT(w.message, HasSubstr("column a"));
    }
  EXPECT_EQ(count, 1);  // the unclipped sine is not flagged
}

TEST(GaugeRecord, TooShortAndNoTimeBase) {
  EXPECT_THROW(parse_gauge_table(csv(10, 1e-6), "s.csv", request("time_s", {"inc_V"}), {}),
               data::InputError);
  EXPECT_THROW(parse_gauge_table(csv(50, 1e-6), "s.csv", request("", {"inc_V"}), {}),
               data::InputError);
  TableOptions o;
  o.sample_interval_s = 2e-7;
  const GaugeTable t = parse_gauge_table(csv(50, 1e-6), "s.csv", request("", {"inc_V"}), o);
  EXPECT_DOUBLE_EQ(t.dt_s, 2e-7);
}

TEST(GaugeRecord, LanlRawLayout) {
  std::string text = "Test Date\t12/1/2006\tIncident/Reflected Waveform\tTransmitted Waveform\r\n";
  text += "Test Time\t11:48 AM\t-5.00E-05\t-5.00E-05\r\n";
  text += "System ID\tHE\t1.00E-07\t1.00E-07\r\n";
  text += "Incident Bar Density(kg/m^3)\t4.416\t0.5\t0.25\r\n";
  for (int k = 1; k < 40; ++k) text += "\t\t" + std::to_string(0.5 + k) + "\t0.25\r\n";
  TableOptions o;
  o.layout = TableLayout::lanl_raw;
  const GaugeTable t =
      parse_gauge_table(text, "x.raw", request("", {"Incident/Reflected Waveform", "4"}), o);
  EXPECT_EQ(t.columns[0].size(), 40u);
  EXPECT_DOUBLE_EQ(t.columns[0][0], 0.5);
  EXPECT_DOUBLE_EQ(t.dt_s, 1e-7);
  EXPECT_DOUBLE_EQ(t.time_s[0], -5e-5);
  EXPECT_EQ(t.metadata.at("Incident Bar Density(kg/m^3)"), "4.416");
}

TEST(GaugeRecord, StrainPerVolt) {
  data::GaugeCircuit c;
  c.gauge_factor = 2.0;
  c.excitation_V = 10.0;
  c.amplifier_gain = 100.0;
  c.bridge = data::BridgeType::quarter;
  EXPECT_DOUBLE_EQ(strain_per_volt(c, "incident"), 4.0 / 2000.0);
  c.bridge = data::BridgeType::half;
  EXPECT_DOUBLE_EQ(strain_per_volt(c, "incident"), 2.0 / 2000.0);
  c.bridge = data::BridgeType::full;
  EXPECT_DOUBLE_EQ(strain_per_volt(c, "incident"), 1.0 / 2000.0);
  c.strain_per_volt = 5e-4;
  EXPECT_DOUBLE_EQ(strain_per_volt(c, "incident"), 5e-4);
  data::GaugeCircuit bad;
  EXPECT_THROW(strain_per_volt(bad, "transmitted"), data::InputError);
}

}  // namespace
}  // namespace kolsky::bar
