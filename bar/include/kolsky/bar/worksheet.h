#pragma once
// Gauge records as rows of cells, whatever file they came from (docs/pulses.md): a text export
// split into fields, or one sheet of a spreadsheet. Excel 97-2003 workbooks (.xls, BIFF) are
// read through libfreexl; Office Open XML workbooks (.xlsx) through libzip and expat, streaming
// the sheet so that a million-row record never lives in memory as XML.
//
// Cells keep what the file says: numbers (formulas by their cached value), text, empty cells,
// dates (kept apart so that a date in a data column is refused by name, never read as a day
// count) and error values (#DIV/0!). Bad files throw data::InputError naming the file and sheet.
#include <filesystem>
#include <string>
#include <vector>

#include "kolsky/bar/warning.h"

namespace kolsky::bar {

enum class CellKind { empty, number, text, date, error };

struct Cell {
  CellKind kind = CellKind::empty;
  double number = 0.0;  // number cells
  std::string text;     // text, date and error cells as written; number cells from text files
};

struct SheetRow {
  int number = 0;  // 1-based line of a text file, or row of a sheet
  std::vector<Cell> cells;
};

struct Worksheet {
  std::string source;  // the file
  std::string name;    // the sheet's name; empty for a text file
  bool from_workbook = false;
  std::vector<SheetRow> rows;  // non-empty rows, in order; workbook rows padded to one width
  std::vector<Warning> warnings;
};

enum class WorkbookKind { none, xls, xlsx };

// By extension (case-insensitive): .xls, .xlsx / .xlsm; none for anything else.
WorkbookKind workbook_kind(const std::filesystem::path& path);

// The sheets' names in workbook order.
std::vector<std::string> workbook_sheet_names(const std::filesystem::path& path);

// One sheet: `sheet` is its name, or its 1-based position, or empty for the first sheet (a
// warning names the sheet read when the workbook has several).
Worksheet read_worksheet(const std::filesystem::path& path, const std::string& sheet);

// "A", "B", ..., "Z", "AA" for 0-based column c.
std::string column_letters(std::size_t c);

namespace detail {
Worksheet read_xls(const std::filesystem::path& path, const std::string& sheet);
Worksheet read_xlsx(const std::filesystem::path& path, const std::string& sheet);
std::vector<std::string> xls_sheet_names(const std::filesystem::path& path);
std::vector<std::string> xlsx_sheet_names(const std::filesystem::path& path);
// The index (0-based) of `sheet` among `names`: by name, then by 1-based position.
std::size_t choose_sheet(const std::vector<std::string>& names, const std::string& sheet,
                         const std::string& source, std::vector<Warning>* warnings);
}  // namespace detail

}  // namespace kolsky::bar
