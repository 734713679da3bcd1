// Reading a 1,000,000-row gauge workbook (.xlsx: time, incident, transmitted, microstrain in
// the headers) into a gauge table (issue 28). The workbook is written once by libxlsxwriter
// in its constant-memory mode, outside the timed loop. Figures: docs/performance.md.
#include <benchmark/benchmark.h>
#include <xlsxwriter.h>

#include <cmath>
#include <filesystem>

#include "kolsky/bar/gauge_record.h"

namespace {
namespace fs = std::filesystem;

fs::path workbook(int rows) {
  const fs::path path =
      fs::temp_directory_path() / ("kolsky-bench-" + std::to_string(rows) + ".xlsx");
  if (fs::exists(path)) return path;
  lxw_workbook_options options = {LXW_TRUE, nullptr, LXW_TRUE};
  lxw_workbook* wb = workbook_new_opt(path.string().c_str(), &options);
  lxw_worksheet* ws = workbook_add_worksheet(wb, "shot");
  worksheet_write_string(ws, 0, 0, "Time/s", nullptr);
  worksheet_write_string(ws, 0, 1, "incident_bar_signal/\xce\xbc\xce\xb5", nullptr);
  worksheet_write_string(ws, 0, 2, "transmission_bar_signal/\xce\xbc\xce\xb5", nullptr);
  for (int k = 0; k < rows; ++k) {
    const auto r = static_cast<lxw_row_t>(k + 1);
    worksheet_write_number(ws, r, 0, 32e-9 * k - 8.16e-5, nullptr);
    worksheet_write_number(ws, r, 1, 500.0 * std::sin(1e-4 * k) + 1e-3 * (k % 97), nullptr);
    worksheet_write_number(ws, r, 2, 250.0 * std::sin(1e-4 * k - 0.3), nullptr);
  }
  workbook_close(wb);
  return path;
}

void BM_ReadWorkbook(benchmark::State& state) {
  const fs::path path = workbook(static_cast<int>(state.range(0)));
  kolsky::bar::TableRequest req;
  req.time_column = "Time/s";
  req.columns = {"incident_bar_signal", "transmission_bar_signal"};
  for (auto _ : state) {
    const auto t = kolsky::bar::read_gauge_table(path, req, {});
    benchmark::DoNotOptimize(t.columns[0].data());
  }
  state.counters["rows"] = static_cast<double>(state.range(0));
  state.counters["MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
}
BENCHMARK(BM_ReadWorkbook)->Arg(1000000)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
