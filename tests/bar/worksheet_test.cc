// Gauge records in spreadsheets: .xlsx files written here through libxlsxwriter (an
// independent writer), the real lab .xls of shared/data for BIFF; header rows, units, empty
// and text cells, formulas' cached values, dates refused, sheets by name and number.
#include "kolsky/bar/worksheet.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <xlsxwriter.h>

#include <cmath>
#include <fstream>

#include "kolsky/bar/gauge_record.h"
#include "kolsky/data/error.h"
#include "test_support.h"

namespace kolsky::bar {
namespace {
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kBatch = fs::path(KOLSKY_SHARED_DATA_DIR) / "real" / "yao-steel945-batch";

// Relative error of a number printed with 16 significant digits.
constexpr double kPrintedDigits = 1e-15;

double signal(int k) { return 100.0 * std::sin(0.05 * k); }  // microstrain

// A two-sheet workbook: "notes" (text only), then "shot A" with a title row, a names row with
// units, a units row, 200 samples at 0.5 us; column C is a formula (=2*B) with its cached value.
void write_workbook(const fs::path& path,
                    const std::function<void(lxw_worksheet*, lxw_workbook*)>& edit = {}) {
  lxw_workbook* wb = workbook_new(path.string().c_str());
  lxw_worksheet* notes = workbook_add_worksheet(wb, "notes");
  worksheet_write_string(notes, 0, 0, "Shot log, written by the test", nullptr);
  lxw_worksheet* ws = workbook_add_worksheet(wb, "shot A");
  worksheet_write_string(ws, 0, 0, "SHPB shot A, 2024", nullptr);
  worksheet_write_string(ws, 1, 0, "Time", nullptr);
  worksheet_write_string(ws, 1, 1, "incident", nullptr);
  worksheet_write_string(ws, 1, 2, "transmitted", nullptr);
  worksheet_write_string(ws, 1, 3, "comment", nullptr);
  worksheet_write_string(ws, 2, 0, "(us)", nullptr);
  worksheet_write_string(ws, 2, 1, "[\xce\xbc\xce\xb5]", nullptr);
  worksheet_write_string(ws, 2, 2, "[\xce\xbc\xce\xb5]", nullptr);
  for (int k = 0; k < 200; ++k) {
    const auto row = static_cast<lxw_row_t>(3 + k);
    worksheet_write_number(ws, row, 0, 0.5 * k, nullptr);
    worksheet_write_number(ws, row, 1, signal(k), nullptr);
    const std::string f = "=2*B" + std::to_string(row + 1);
    worksheet_write_formula_num(ws, row, 2, f.c_str(), nullptr, 2.0 * signal(k));
  }
  worksheet_write_string(ws, 10, 3, "a note beside the data", nullptr);
  if (edit) edit(ws, wb);
  ASSERT_EQ(workbook_close(wb), LXW_NO_ERROR);
}

TableRequest request(std::string time, std::vector<std::string> cols) {
  TableRequest r;
  r.time_column = std::move(time);
  r.columns = std::move(cols);
  return r;
}

TEST(Worksheet, XlsxHeaderRowsUnitsFormulasAndSheets) {
  kolsky::testing::ScratchDir dir("xlsx");
  const fs::path file = dir / "shot.xlsx";
  write_workbook(file);
  EXPECT_EQ(workbook_sheet_names(file), (std::vector<std::string>{"notes", "shot A"}));
  TableOptions o;
  o.sheet = "shot A";
  const GaugeTable t = read_gauge_table(file, request("Time", {"incident", "3"}), o);
  ASSERT_EQ(t.columns[0].size(), 200u);
  EXPECT_EQ(t.sheet, "shot A");
  EXPECT_DOUBLE_EQ(t.dt_s, 0.5e-6);  // "(us)" in the units row
  EXPECT_EQ(t.time_unit.quantity, Quantity::time);
  ASSERT_EQ(t.column_units.size(), 2u);
  EXPECT_EQ(t.column_units[0].quantity, Quantity::strain);
  EXPECT_DOUBLE_EQ(t.column_units[0].to_si, 1e-6);
  for (int k : {0, 17, 199}) {
    EXPECT_EQ(t.columns[0][static_cast<std::size_t>(k)], signal(k));  // exact: stored as double
    // The formula's cached value, as libxlsxwriter prints it (%.16g).
    EXPECT_NEAR(t.columns[1][static_cast<std::size_t>(k)], 2.0 * signal(k), kPrintedDigits * 200.0);
  }
  // The same sheet by number; the first sheet (text only) is refused by name.
  o.sheet = "2";
  EXPECT_EQ(read_gauge_table(file, request("1", {"2"}), o).columns[0], t.columns[0]);
  o.sheet = "shot B";
  try {
    read_gauge_table(file, request("1", {"2"}), o);
    FAIL();
  } catch (const data::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no sheet 'shot B'"));
    EXPECT_THAT(e.what(), HasSubstr("2 'shot A'"));
  }
  o.sheet.clear();
  EXPECT_THROW(read_gauge_table(file, request("1", {"2"}), o), data::InputError);
}

TEST(Worksheet, DateEmptyTextAndErrorCellsAreRefusedByCell) {
  kolsky::testing::ScratchDir dir("xlsx-bad");
  TableOptions o;
  o.sheet = "shot A";
  auto refused = [&](const std::string& name,
                     const std::function<void(lxw_worksheet*, lxw_workbook*)>& edit) {
    const fs::path file = dir / (name + ".xlsx");
    write_workbook(file, edit);
    try {
      read_gauge_table(file, request("Time", {"incident"}), o);
    } catch (const data::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string date = refused("date", [](lxw_worksheet* ws, lxw_workbook* wb) {
    lxw_format* f = workbook_add_format(wb);
    format_set_num_format(f, "yyyy-mm-dd hh:mm");
    lxw_datetime d = {2024, 3, 1, 12, 0, 0.0};
    worksheet_write_datetime(ws, 100, 1, &d, f);
  });
  EXPECT_THAT(date, HasSubstr("cell B101"));
  EXPECT_THAT(date, HasSubstr("date"));
  const std::string text = refused("text", [](lxw_worksheet* ws, lxw_workbook*) {
    worksheet_write_string(ws, 80, 1, "overload", nullptr);
  });
  EXPECT_THAT(text, HasSubstr("cell B81"));
  EXPECT_THAT(text, HasSubstr("overload"));
  const std::string empty = refused("empty", [](lxw_worksheet* ws, lxw_workbook* wb) {
    worksheet_write_blank(ws, 90, 1, workbook_add_format(wb));  // replaces the number
  });
  EXPECT_THAT(empty, HasSubstr("cell B91"));
  const std::string unit = refused("unit", [](lxw_worksheet* ws, lxw_workbook*) {
    worksheet_write_string(ws, 2, 1, "[MPa]", nullptr);
  });
  EXPECT_THAT(unit, HasSubstr("unknown unit 'MPa'"));
  // A number stored as text is a number; a custom number format that is not a date is too.
  const fs::path ok = dir / "ok.xlsx";
  write_workbook(ok, [](lxw_worksheet* ws, lxw_workbook* wb) {
    worksheet_write_string(ws, 50, 1, "1.25", nullptr);
    lxw_format* f = workbook_add_format(wb);
    format_set_num_format(f, "0.000E+00");
    worksheet_write_number(ws, 60, 1, 3.5, f);
  });
  const GaugeTable t = read_gauge_table(ok, request("Time", {"incident"}), o);
  EXPECT_EQ(t.columns[0][47], 1.25);
  EXPECT_EQ(t.columns[0][57], 3.5);
}

TEST(Worksheet, NotAWorkbookIsNamed) {
  kolsky::testing::ScratchDir dir("xlsx-not");
  for (const char* name : {"x.xlsx", "x.xls"}) {
    std::ofstream(dir / name) << "time,a\n1,2\n";
    try {
      read_worksheet(dir / name, "");
      FAIL() << name;
    } catch (const data::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(name));
      EXPECT_THAT(e.what(), HasSubstr("not"));
    }
  }
}

TEST(Worksheet, RealLabXlsAndXlsxHoldTheSameLayout) {
  const fs::path xls = kBatch / "945steel_compression_01.xls";
  const fs::path xlsx = kBatch / "945steel_compression_02.xlsx";
  if (!fs::exists(xls)) GTEST_SKIP() << "no " << xls;
  const auto req =
      request("Time/s", {"incident_bar_signal", "transmission_bar_signal/\xce\xbc\xce\xb5"});
  for (const fs::path& f : {xls, xlsx}) {
    const GaugeTable t = read_gauge_table(f, req, {});
    EXPECT_EQ(t.columns[0].size(), 20000u) << f;
    EXPECT_NEAR(t.dt_s, 32e-9, 1e-12) << f;
    EXPECT_EQ(t.column_units[0].quantity, Quantity::strain);
    EXPECT_DOUBLE_EQ(t.column_units[1].to_si, 1e-6);
    EXPECT_EQ(t.time_unit.symbol, "s");
  }
  // The .xls has three sheets; the first is read, with a warning naming the others.
  EXPECT_TRUE(has_warning(read_gauge_table(xls, req, {}).warnings, "first_sheet"));
  // First data row of shot 02, as the sheet's XML stores it (hand-checked with unzip).
  const GaugeTable t = read_gauge_table(xlsx, req, {});
  EXPECT_EQ(t.time_s[0], -8.1600002885999997E-5);
  EXPECT_EQ(t.columns[0][0], -10.622666826006645);
  EXPECT_EQ(t.columns[1][0], 2.9660800444912891);
}

}  // namespace
}  // namespace kolsky::bar
