// Office Open XML workbooks (.xlsx): a zip (libzip) of XML parts (expat, a streaming parser).
// The sheet is parsed as it is inflated, in chunks, so memory stays at the cells kept.
// Parts read: xl/workbook.xml (sheet names and relation ids), xl/_rels/workbook.xml.rels (the
// sheet's part), xl/sharedStrings.xml (text cells by index), xl/styles.xml (which cell formats
// are dates), the sheet. Cells: t="s" shared text, "inlineStr", "str" (a formula's text), "b",
// "e" (an error value), "d" (an ISO date), else a number; a formula counts by its cached <v>.
#include <expat.h>
#include <zip.h>

#include <charconv>
#include <cstring>
#include <functional>
#include <map>
#include <set>

#include "kolsky/bar/worksheet.h"
#include "kolsky/data/error.h"

namespace kolsky::bar::detail {
namespace {

struct Archive {
  zip_t* zip = nullptr;
  ~Archive() {
    if (zip) zip_close(zip);
  }
};

struct Entry {
  zip_file_t* file = nullptr;
  ~Entry() {
    if (file) zip_fclose(file);
  }
};

// Local name of a possibly prefixed XML name ("x:row" -> "row").
const char* local(const char* name) {
  const char* colon = std::strrchr(name, ':');
  return colon ? colon + 1 : name;
}

const char* attribute(const char** attrs, const char* name) {
  for (int i = 0; attrs[i]; i += 2)
    if (std::strcmp(local(attrs[i]), name) == 0) return attrs[i + 1];
  return nullptr;
}

// Streams one part through an expat parser whose handlers are the given functions.
struct XmlHandlers {
  std::function<void(const char*, const char**)> start;
  std::function<void(const char*)> end;
  std::function<void(const char*, int)> text;
};

bool stream_part(zip_t* zip, const std::string& part, const XmlHandlers& h,
                 const std::string& source) {
  zip_int64_t index = zip_name_locate(zip, part.c_str(), 0);
  if (index < 0) return false;
  Entry entry;
  entry.file = zip_fopen_index(zip, static_cast<zip_uint64_t>(index), 0);
  if (!entry.file)
    throw data::InputError(source, 0, "",
                           source + ": cannot open part " + part + " (" + zip_strerror(zip) + ")");
  XML_Parser parser = XML_ParserCreate(nullptr);
  struct Ctx {
    const XmlHandlers* h;
  } ctx{&h};
  XML_SetUserData(parser, &ctx);
  XML_SetElementHandler(
      parser,
      [](void* d, const XML_Char* n, const XML_Char** a) {
        auto* c = static_cast<Ctx*>(d);
        if (c->h->start) c->h->start(local(n), a);
      },
      [](void* d, const XML_Char* n) {
        auto* c = static_cast<Ctx*>(d);
        if (c->h->end) c->h->end(local(n));
      });
  XML_SetCharacterDataHandler(parser, [](void* d, const XML_Char* s, int len) {
    auto* c = static_cast<Ctx*>(d);
    if (c->h->text) c->h->text(s, len);
  });
  std::vector<char> buffer(1 << 16);
  std::string error;
  while (true) {
    const zip_int64_t n = zip_fread(entry.file, buffer.data(), buffer.size());
    if (n < 0) {
      error = "cannot inflate part " + part + " (" + zip_file_strerror(entry.file) + ")";
      break;
    }
    if (XML_Parse(parser, buffer.data(), static_cast<int>(n), n == 0) == XML_STATUS_ERROR) {
      error = "part " + part + " is not well-formed XML at line " +
              std::to_string(XML_GetCurrentLineNumber(parser)) + ": " +
              XML_ErrorString(XML_GetErrorCode(parser));
      break;
    }
    if (n == 0) break;
  }
  XML_ParserFree(parser);
  if (!error.empty()) throw data::InputError(source, 0, "", source + ": " + error);
  return true;
}

// Built-in number formats that show dates or times (ECMA-376 part 1, 18.8.30).
bool builtin_date_format(int id) {
  return (id >= 14 && id <= 22) || (id >= 27 && id <= 36) || (id >= 45 && id <= 47) ||
         (id >= 50 && id <= 58);
}

// A custom format code shows a date or time when it has d, m, y, h or s outside quoted text,
// escapes and [colour] brackets ("0.00E+00" and "0.0\"ms\"" do not).
bool custom_date_format(const std::string& code) {
  bool quoted = false;
  int bracket = 0;
  for (std::size_t i = 0; i < code.size(); ++i) {
    const char c = code[i];
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    if (c == '\\' || c == '_' || c == '*') {
      ++i;
      continue;
    }
    if (c == '[') ++bracket;
    if (c == ']') --bracket;
    if (bracket > 0) continue;
    const char l = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (l == 'd' || l == 'm' || l == 'y' || l == 'h' || l == 's') return true;
  }
  return false;
}

// Column index (0-based) from a cell reference such as "AB12"; npos when there is none.
std::size_t reference_column(const char* ref) {
  if (!ref) return std::string::npos;
  std::size_t c = 0;
  int letters = 0;
  for (; *ref >= 'A' && *ref <= 'Z'; ++ref, ++letters)
    c = c * 26 + static_cast<std::size_t>(*ref - 'A' + 1);
  return letters ? c - 1 : std::string::npos;
}

std::string part_path(const std::string& target) {
  if (!target.empty() && target.front() == '/') return target.substr(1);
  return "xl/" + target;
}
}  // namespace

namespace {
void open_xlsx(const std::filesystem::path& path, Archive* archive) {
  const std::string source = path.string();
  if (std::filesystem::is_directory(path))
    throw data::InputError(source, 0, "", source + " is a directory, not a workbook");
  int zip_error = 0;
  archive->zip = zip_open(source.c_str(), ZIP_RDONLY, &zip_error);
  if (!archive->zip) {
    zip_error_t e;
    zip_error_init_with_code(&e, zip_error);
    const std::string why = zip_error_strerror(&e);
    zip_error_fini(&e);
    throw data::InputError(source, 0, "",
                           source + ": not a readable .xlsx workbook (a zip archive): " + why);
  }
}

// Sheets and their relation ids, from xl/workbook.xml.
void sheet_list(zip_t* zip, const std::string& source, std::vector<std::string>* names,
                std::vector<std::string>* rel_ids) {
  XmlHandlers wb;
  wb.start = [&](const char* n, const char** a) {
    if (std::strcmp(n, "sheet") != 0) return;
    const char* name = attribute(a, "name");
    const char* id = attribute(a, "id");
    names->push_back(name ? name : "sheet " + std::to_string(names->size() + 1));
    rel_ids->push_back(id ? id : "");
  };
  if (!stream_part(zip, "xl/workbook.xml", wb, source))
    throw data::InputError(source, 0, "", source + ": no xl/workbook.xml: not an .xlsx workbook");
}
}  // namespace

std::vector<std::string> xlsx_sheet_names(const std::filesystem::path& path) {
  Archive archive;
  open_xlsx(path, &archive);
  std::vector<std::string> names, rel_ids;
  sheet_list(archive.zip, path.string(), &names, &rel_ids);
  return names;
}

Worksheet read_xlsx(const std::filesystem::path& path, const std::string& sheet) {
  const std::string source = path.string();
  Archive archive;
  open_xlsx(path, &archive);
  Worksheet ws;
  ws.source = source;
  ws.from_workbook = true;
  std::vector<std::string> names, rel_ids;
  sheet_list(archive.zip, source, &names, &rel_ids);
  const std::size_t index = choose_sheet(names, sheet, source, &ws.warnings);
  ws.name = names[index];
  std::map<std::string, std::string> targets;
  XmlHandlers rels;
  rels.start = [&](const char* n, const char** a) {
    if (std::strcmp(n, "Relationship") != 0) return;
    const char* id = attribute(a, "Id");
    const char* target = attribute(a, "Target");
    if (id && target) targets[id] = target;
  };
  stream_part(archive.zip, "xl/_rels/workbook.xml.rels", rels, source);
  std::string sheet_part = "xl/worksheets/sheet" + std::to_string(index + 1) + ".xml";
  if (targets.count(rel_ids[index])) sheet_part = part_path(targets[rel_ids[index]]);

  // Shared strings: <si> holds <t>, or rich-text runs <r><t>; phonetic <rPh> is not text.
  std::vector<std::string> strings;
  {
    bool in_t = false, in_phonetic = false;
    XmlHandlers sst;
    sst.start = [&](const char* n, const char**) {
      if (std::strcmp(n, "si") == 0) strings.emplace_back();
      if (std::strcmp(n, "rPh") == 0) in_phonetic = true;
      if (std::strcmp(n, "t") == 0) in_t = !in_phonetic;
    };
    sst.end = [&](const char* n) {
      if (std::strcmp(n, "t") == 0) in_t = false;
      if (std::strcmp(n, "rPh") == 0) in_phonetic = false;
    };
    sst.text = [&](const char* s, int len) {
      if (in_t && !strings.empty()) strings.back().append(s, static_cast<std::size_t>(len));
    };
    stream_part(archive.zip, "xl/sharedStrings.xml", sst, source);
  }

  // Which cell formats (xf index, attribute s) show dates.
  std::vector<bool> xf_is_date;
  {
    std::set<int> custom_dates;
    bool in_cell_xfs = false;
    XmlHandlers styles;
    styles.start = [&](const char* n, const char** a) {
      if (std::strcmp(n, "numFmt") == 0) {
        const char* id = attribute(a, "numFmtId");
        const char* code = attribute(a, "formatCode");
        if (id && code && custom_date_format(code)) custom_dates.insert(std::atoi(id));
      } else if (std::strcmp(n, "cellXfs") == 0) {
        in_cell_xfs = true;
      } else if (in_cell_xfs && std::strcmp(n, "xf") == 0) {
        const char* id = attribute(a, "numFmtId");
        const int f = id ? std::atoi(id) : 0;
        xf_is_date.push_back(builtin_date_format(f) || custom_dates.count(f) > 0);
      }
    };
    styles.end = [&](const char* n) {
      if (std::strcmp(n, "cellXfs") == 0) in_cell_xfs = false;
    };
    stream_part(archive.zip, "xl/styles.xml", styles, source);
  }

  // The sheet.
  SheetRow row;
  bool in_row = false, in_value = false, in_inline_t = false;
  std::size_t next_col = 0, cell_col = 0, width = 0;
  std::string cell_type, value;
  bool cell_date_style = false;
  auto finish_cell = [&] {
    if (cell_col >= row.cells.size()) row.cells.resize(cell_col + 1);
    Cell& cell = row.cells[cell_col];
    const std::string where =
        "sheet '" + ws.name + "' cell " + column_letters(cell_col) + std::to_string(row.number);
    if (cell_type == "s") {
      std::size_t k = 0;
      const auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), k);
      if (ec != std::errc() || k >= strings.size())
        throw data::InputError(
            source, row.number, "",
            source + ": " + where + ": shared string index '" + value + "' out of range");
      cell.kind = CellKind::text;
      cell.text = strings[k];
    } else if (cell_type == "inlineStr" || cell_type == "str" || cell_type == "b") {
      cell.kind = value.empty() && cell_type != "b" ? CellKind::empty : CellKind::text;
      cell.text = cell_type == "b" ? (value == "1" ? "TRUE" : "FALSE") : value;
    } else if (cell_type == "e") {
      cell.kind = CellKind::error;
      cell.text = value;
    } else if (cell_type == "d") {
      cell.kind = CellKind::date;
      cell.text = value;
    } else if (!value.empty()) {
      double v = 0.0;
      const char* b = value.data();
      const char* e = b + value.size();
      const auto [p, ec] = std::from_chars(b, e, v);
      if (ec != std::errc() || p != e)
        throw data::InputError(source, row.number, "",
                               source + ": " + where + ": number '" + value + "' unreadable");
      cell.kind = cell_date_style ? CellKind::date : CellKind::number;
      cell.number = v;
      if (cell_date_style) cell.text = "day " + value + " (a date-formatted cell)";
    }
  };
  XmlHandlers sh;
  sh.start = [&](const char* n, const char** a) {
    if (std::strcmp(n, "row") == 0) {
      in_row = true;
      row = SheetRow();
      const char* r = attribute(a, "r");
      row.number = r ? std::atoi(r) : (ws.rows.empty() ? 1 : ws.rows.back().number + 1);
      next_col = 0;
    } else if (in_row && std::strcmp(n, "c") == 0) {
      const std::size_t c = reference_column(attribute(a, "r"));
      cell_col = c == std::string::npos ? next_col : c;
      next_col = cell_col + 1;
      const char* t = attribute(a, "t");
      cell_type = t ? t : "n";
      const char* s = attribute(a, "s");
      const std::size_t xf = s ? static_cast<std::size_t>(std::atoi(s)) : 0;
      cell_date_style = xf < xf_is_date.size() && xf_is_date[xf];
      value.clear();
    } else if (std::strcmp(n, "v") == 0) {
      in_value = true;
    } else if (std::strcmp(n, "t") == 0 && cell_type == "inlineStr") {
      in_inline_t = true;
    }
  };
  sh.end = [&](const char* n) {
    if (std::strcmp(n, "v") == 0) {
      in_value = false;
    } else if (std::strcmp(n, "t") == 0) {
      in_inline_t = false;
    } else if (std::strcmp(n, "c") == 0) {
      finish_cell();
    } else if (std::strcmp(n, "row") == 0) {
      in_row = false;
      bool any = false;
      for (const Cell& c : row.cells) any |= c.kind != CellKind::empty;
      if (any) {
        width = std::max(width, row.cells.size());
        ws.rows.push_back(std::move(row));
      }
    }
  };
  sh.text = [&](const char* s, int len) {
    if (in_value || in_inline_t) value.append(s, static_cast<std::size_t>(len));
  };
  if (!stream_part(archive.zip, sheet_part, sh, source))
    throw data::InputError(source, 0, "--sheet",
                           source + ": sheet '" + ws.name + "' has no part " + sheet_part);
  for (SheetRow& r : ws.rows) r.cells.resize(width);
  return ws;
}

}  // namespace kolsky::bar::detail
