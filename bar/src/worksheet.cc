#include "kolsky/bar/worksheet.h"

#include <algorithm>
#include <cctype>

#include "kolsky/data/error.h"

namespace kolsky::bar {

WorkbookKind workbook_kind(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".xls") return WorkbookKind::xls;
  if (ext == ".xlsx" || ext == ".xlsm") return WorkbookKind::xlsx;
  return WorkbookKind::none;
}

std::string column_letters(std::size_t c) {
  std::string s;
  ++c;
  while (c > 0) {
    const std::size_t r = (c - 1) % 26;
    s.insert(s.begin(), static_cast<char>('A' + r));
    c = (c - 1) / 26;
  }
  return s;
}

std::vector<std::string> workbook_sheet_names(const std::filesystem::path& path) {
  switch (workbook_kind(path)) {
    case WorkbookKind::xls:
      return detail::xls_sheet_names(path);
    case WorkbookKind::xlsx:
      return detail::xlsx_sheet_names(path);
    case WorkbookKind::none:
      break;
  }
  throw data::InputError(path.string(), 0, "",
                         "not a workbook (.xls or .xlsx expected): " + path.string());
}

Worksheet read_worksheet(const std::filesystem::path& path, const std::string& sheet) {
  switch (workbook_kind(path)) {
    case WorkbookKind::xls:
      return detail::read_xls(path, sheet);
    case WorkbookKind::xlsx:
      return detail::read_xlsx(path, sheet);
    case WorkbookKind::none:
      break;
  }
  throw data::InputError(path.string(), 0, "",
                         "not a workbook (.xls or .xlsx expected): " + path.string());
}

namespace detail {
std::size_t choose_sheet(const std::vector<std::string>& names, const std::string& sheet,
                         const std::string& source, std::vector<Warning>* warnings) {
  if (names.empty()) throw data::InputError(source, 0, "", "the workbook has no worksheet");
  auto list = [&] {
    std::string s;
    for (std::size_t i = 0; i < names.size(); ++i)
      s += (i ? ", " : "") + std::to_string(i + 1) + " '" + names[i] + "'";
    return s;
  };
  if (sheet.empty()) {
    if (names.size() > 1)
      warnings->push_back({"first_sheet", source + ": the workbook has " +
                                              std::to_string(names.size()) + " sheets (" + list() +
                                              "); read the first, '" + names[0] +
                                              "' (choose with --sheet)"});
    return 0;
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == sheet) return i;
  const bool digits = std::all_of(sheet.begin(), sheet.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
  if (digits && sheet.size() < 6) {
    const std::size_t n = std::stoul(sheet);
    if (n >= 1 && n <= names.size()) return n - 1;
  }
  throw data::InputError(source, 0, "--sheet",
                         "no sheet '" + sheet + "'; the workbook has " + list());
}
}  // namespace detail

}  // namespace kolsky::bar
