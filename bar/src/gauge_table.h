#pragma once
// Rows of cells (a text export split into fields, or a sheet) -> a gauge table: where the data
// starts and ends, the header names and units, the requested columns, the time base, clipping.
#include <map>
#include <string>
#include <vector>

#include "kolsky/bar/gauge_record.h"
#include "kolsky/bar/worksheet.h"

namespace kolsky::bar::detail {

// `metadata` and `warnings` come from the front end (text-only `key: value` lines, the
// encoding and decimal mark found); the table adds its own.
GaugeTable table_from_rows(const Worksheet& sheet, const TableRequest& request,
                           const TableOptions& options, std::map<std::string, std::string> metadata,
                           std::vector<Warning> warnings);

// Bytes outside printable ASCII shown as \xNN, so that messages stay valid text.
std::string printable(const std::string& s);

}  // namespace kolsky::bar::detail
