// Excel 97-2003 workbooks (BIFF in a compound file) through libfreexl. FreeXL returns each cell
// typed: numbers (a formula by its stored result), text in UTF-8, and dates already told apart
// by their cell format, which this reader keeps as dates.
#include <freexl.h>

#include <memory>

#include "kolsky/bar/worksheet.h"
#include "kolsky/data/error.h"

namespace kolsky::bar::detail {
namespace {

struct XlsHandle {
  const void* handle = nullptr;
  ~XlsHandle() {
    if (handle) freexl_close(handle);
  }
};

std::string freexl_reason(int code) {
  switch (code) {
    case FREEXL_FILE_NOT_FOUND:
      return "file not found";
    case FREEXL_INSUFFICIENT_MEMORY:
      return "out of memory";
    case FREEXL_INVALID_CFBF_HEADER:
    case FREEXL_CFBF_INVALID_SIGNATURE:
      return "not an Excel 97-2003 workbook (no compound-file signature)";
    case FREEXL_BIFF_WORKBOOK_NOT_FOUND:
      return "no workbook stream in the compound file";
    case FREEXL_CRAFTED_FILE:
      return "a malformed workbook (libfreexl refuses it as crafted)";
    default:
      return "not a readable Excel 97-2003 workbook (libfreexl error " + std::to_string(code) + ")";
  }
}
}  // namespace

namespace {
void open_xls(const std::filesystem::path& path, XlsHandle* xls) {
  const std::string source = path.string();
  if (std::filesystem::is_directory(path))
    throw data::InputError(source, 0, "", source + " is a directory, not a workbook");
  const int rc = freexl_open(source.c_str(), &xls->handle);
  if (rc != FREEXL_OK) throw data::InputError(source, 0, "", source + ": " + freexl_reason(rc));
}

std::vector<std::string> sheet_names(const XlsHandle& xls, const std::string& source) {
  unsigned int count = 0;
  if (freexl_get_info(xls.handle, FREEXL_BIFF_SHEET_COUNT, &count) != FREEXL_OK)
    throw data::InputError(source, 0, "", source + ": cannot count the worksheets");
  std::vector<std::string> names;
  for (unsigned int i = 0; i < count; ++i) {
    const char* name = nullptr;
    freexl_get_worksheet_name(xls.handle, static_cast<unsigned short>(i), &name);
    names.push_back(name ? name : "sheet " + std::to_string(i + 1));
  }
  return names;
}
}  // namespace

std::vector<std::string> xls_sheet_names(const std::filesystem::path& path) {
  XlsHandle xls;
  open_xls(path, &xls);
  return sheet_names(xls, path.string());
}

Worksheet read_xls(const std::filesystem::path& path, const std::string& sheet) {
  const std::string source = path.string();
  XlsHandle xls;
  open_xls(path, &xls);
  Worksheet ws;
  ws.source = source;
  ws.from_workbook = true;
  const std::vector<std::string> names = sheet_names(xls, source);
  const std::size_t index = choose_sheet(names, sheet, source, &ws.warnings);
  ws.name = names[index];
  if (freexl_select_active_worksheet(xls.handle, static_cast<unsigned short>(index)) != FREEXL_OK)
    throw data::InputError(source, 0, "--sheet",
                           source + ": cannot select sheet '" + ws.name + "'");
  unsigned int rows = 0;
  unsigned short cols = 0;
  if (freexl_worksheet_dimensions(xls.handle, &rows, &cols) != FREEXL_OK)
    throw data::InputError(source, 0, "",
                           source + ": cannot read the size of sheet '" + ws.name + "'");
  for (unsigned int r = 0; r < rows; ++r) {
    SheetRow row;
    row.number = static_cast<int>(r) + 1;
    row.cells.resize(cols);
    bool any = false;
    for (unsigned short c = 0; c < cols; ++c) {
      FreeXL_CellValue v;
      if (freexl_get_cell_value(xls.handle, r, c, &v) != FREEXL_OK)
        throw data::InputError(source, row.number, "",
                               source + ": sheet '" + ws.name + "' cell " + column_letters(c) +
                                   std::to_string(row.number) + " cannot be read");
      Cell& cell = row.cells[c];
      switch (v.type) {
        case FREEXL_CELL_INT:
          cell.kind = CellKind::number;
          cell.number = v.value.int_value;
          break;
        case FREEXL_CELL_DOUBLE:
          cell.kind = CellKind::number;
          cell.number = v.value.double_value;
          break;
        case FREEXL_CELL_TEXT:
        case FREEXL_CELL_SST_TEXT:
          cell.kind = CellKind::text;
          cell.text = v.value.text_value ? v.value.text_value : "";
          break;
        case FREEXL_CELL_DATE:
        case FREEXL_CELL_DATETIME:
        case FREEXL_CELL_TIME:
          cell.kind = CellKind::date;
          cell.text = v.value.text_value ? v.value.text_value : "";
          break;
        default:
          break;
      }
      any |= cell.kind != CellKind::empty;
    }
    if (any) ws.rows.push_back(std::move(row));
  }
  return ws;
}

}  // namespace kolsky::bar::detail
