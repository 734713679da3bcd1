// The bad gauge inputs of issue 27 that used to give wrong numbers with exit 0, and the
// encodings that used to be refused: one test per case.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "kolsky/bar/gauge_record.h"
#include "kolsky/data/error.h"
#include "test_support.h"

namespace kolsky::bar {
namespace {
using ::testing::HasSubstr;

// n samples at 0.1 us: time_s, a, b, with `line_hook` able to replace line k's text.
std::string record(int n, const std::function<std::string(int, std::string)>& line_hook = {}) {
  std::ostringstream s;
  s << "time_s,a,b\n";
  for (int k = 0; k < n; ++k) {
    std::ostringstream l;
    l.precision(12);
    l << k * 1e-7 << "," << std::sin(0.05 * k) << "," << -0.0004570114683 * std::cos(0.05 * k);
    s << (line_hook ? line_hook(k, l.str()) : l.str()) << "\n";
  }
  return s.str();
}

TableRequest ab() {
  TableRequest r;
  r.time_column = "time_s";
  r.columns = {"a", "b"};
  return r;
}

data::InputError refusal(const std::string& text) {
  try {
    parse_gauge_table(text, "g.csv", ab(), {});
  } catch (const data::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted";
  return data::InputError("");
}

TEST(GaugeInput, DecimalCommaInsideCommaSeparatedLineIsRefused) {
  // The value, written with a decimal comma on line 41 (data line 40).
  const auto e = refusal(record(
      80, [](int k, std::string l) { return k == 39 ? "3.9e-06,0.5,-0,0004570114683" : l; }));
  EXPECT_EQ(e.line(), 41);
  EXPECT_THAT(e.what(), HasSubstr("4 fields where the data has 3"));
  EXPECT_THAT(e.what(), HasSubstr("decimal comma"));
  // And --decimal comma cannot apply to comma-separated lines.
  TableOptions o;
  o.decimal = DecimalMark::comma;
  o.delimiter = ',';
  EXPECT_THROW(parse_gauge_table(record(80), "g.csv", ab(), o), data::InputError);
}

TEST(GaugeInput, ExtraFieldRefusedLikeMissingOne) {
  auto extra = refusal(record(80, [](int k, std::string l) { return k == 60 ? l + ",7" : l; }));
  EXPECT_EQ(extra.line(), 62);
  EXPECT_THAT(extra.what(), HasSubstr("4 fields where the data has 3"));
  auto missing = refusal(
      record(80, [](int k, std::string l) { return k == 60 ? l.substr(0, l.rfind(',')) : l; }));
  EXPECT_EQ(missing.line(), 62);
  EXPECT_THAT(missing.what(), HasSubstr("2 fields where the data has 3"));
  // The last line too: not dropped as a trailing section.
  auto last = refusal(record(80, [](int k, std::string l) { return k == 79 ? l + ",1" : l; }));
  EXPECT_EQ(last.line(), 81);
}

TEST(GaugeInput, NulByteInsideNumberIsRefused) {
  const auto e = refusal(record(80, [](int k, std::string l) {
    if (k != 30) return l;
    l.insert(l.find(',') + 2, 1, '\0');
    return l;
  }));
  EXPECT_EQ(e.line(), 32);
  EXPECT_THAT(e.what(), HasSubstr("NUL byte"));
  // At the end of the record as well (not ignored as a trailing line).
  const auto end = refusal(
      record(80, [](int k, std::string l) { return k == 79 ? l + std::string(1, '\0') : l; }));
  EXPECT_EQ(end.line(), 81);
}

TEST(GaugeInput, HexadecimalNumberIsRefused) {
  const auto e = refusal(record(80, [](int k, std::string l) {
    return k == 50 ? l.substr(0, l.find(',')) + ",0x10" + l.substr(l.rfind(',')) : l;
  }));
  EXPECT_EQ(e.line(), 52);
  EXPECT_THAT(e.what(), HasSubstr("0x10"));
  EXPECT_THAT(e.what(), HasSubstr("hexadecimal"));
}

TEST(GaugeInput, TimeGapAboveToleranceIsRefusedAndNamed) {
  // 50 us missing after sample 40 (0.1 us steps).
  auto shifted = [](int k, std::string l) {
    if (k <= 40) return l;
    std::ostringstream t;
    t.precision(12);
    t << k * 1e-7 + 50e-6;
    return t.str() + l.substr(l.find(','));
  };
  const auto e = refusal(record(80, shifted));
  EXPECT_EQ(e.line(), 43);
  EXPECT_THAT(e.what(), HasSubstr("gap in time of 50.1 us"));
  EXPECT_THAT(e.what(), HasSubstr("lines 42 and 43"));
  // Tolerance: a step of 1.4 median steps passes (warned as non-uniform), 1.6 does not.
  auto step = [](double ratio) {
    return [ratio](int k, std::string l) {
      if (k <= 40) return l;
      std::ostringstream t;
      t.precision(12);
      t << k * 1e-7 + (ratio - 1.0) * 1e-7;
      return t.str() + l.substr(l.find(','));
    };
  };
  const GaugeTable ok = parse_gauge_table(record(80, step(1.4)), "g.csv", ab(), {});
  EXPECT_TRUE(has_warning(ok.warnings, "nonuniform_time"));
  EXPECT_THROW(parse_gauge_table(record(80, step(1.6)), "g.csv", ab(), {}), data::InputError);
  TableOptions loose;
  loose.max_step_ratio = 2.0;
  EXPECT_NO_THROW(parse_gauge_table(record(80, step(1.6)), "g.csv", ab(), loose));
  loose.max_step_ratio = 1.0;
  EXPECT_THROW(parse_gauge_table(record(80), "g.csv", ab(), loose), data::InputError);
}

TEST(GaugeInput, ExcelUtf8BomHeaderIsRead) {
  const std::string clean = record(80);
  const GaugeTable a = parse_gauge_table("\xEF\xBB\xBF" + clean, "bom.csv", ab(), {});
  const GaugeTable b = parse_gauge_table(clean, "g.csv", ab(), {});
  EXPECT_EQ(a.columns, b.columns);
  EXPECT_EQ(a.column_names[0], "a");
}

std::string utf16(const std::string& ascii, bool little_endian, bool bom) {
  std::string out;
  if (bom) out = little_endian ? std::string("\xFF\xFE") : std::string("\xFE\xFF");
  for (char c : ascii) {
    out.push_back(little_endian ? c : '\0');
    out.push_back(little_endian ? '\0' : c);
  }
  return out;
}

TEST(GaugeInput, Utf16FilesAreRead) {
  const std::string clean = record(80);
  const GaugeTable ref = parse_gauge_table(clean, "g.csv", ab(), {});
  for (bool le : {true, false}) {
    for (bool bom : {true, false}) {
      if (!le && !bom) continue;
      const GaugeTable t = parse_gauge_table(utf16(clean, le, bom), "u16.csv", ab(), {});
      EXPECT_EQ(t.columns, ref.columns) << le << bom;
      EXPECT_TRUE(has_warning(t.warnings, "utf16"));
    }
  }
  // Non-ASCII text survives: the micro sign in a header.
  std::string micro = "t (\xC2\xB5s),a,b\n";
  std::string u16 = "\xFF\xFE";
  for (std::size_t i = 0; i < micro.size(); ++i) {
    if (micro[i] == '\xC2') {
      u16 += std::string("\xB5\0", 2);
      ++i;
    } else {
      u16 += std::string(1, micro[i]) + std::string(1, '\0');
    }
  }
  std::string body = clean.substr(clean.find('\n') + 1);
  for (char c : body) u16 += std::string(1, c) + std::string(1, '\0');
  TableRequest r;
  r.time_column = "t";
  r.columns = {"a"};
  const GaugeTable t = parse_gauge_table(u16, "u16.csv", r, {});
  EXPECT_EQ(t.time_unit.quantity, Quantity::time);
  EXPECT_DOUBLE_EQ(t.time_unit.to_si, 1e-6);
}

TEST(GaugeInput, DirectoryAsGaugeFileIsNamed) {
  kolsky::testing::ScratchDir dir("gauge-dir");
  try {
    read_gauge_table(dir.path(), ab(), {});
    FAIL() << "accepted";
  } catch (const data::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a directory"));
  }
}

}  // namespace
}  // namespace kolsky::bar
