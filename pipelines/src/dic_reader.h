#pragma once
// Internal: the DIC results of a case file (/dic, docs/case-file.md, read by
// dic::read_dic_fields) as the report uses them: the grid from zero, invalid points NaN.
#include <optional>
#include <vector>

#include "kolsky/data/case_file.h"

namespace kolsky::pipelines::detail {

struct DicFrame {
  int camera_frame = 0;
  double time_s = 0.0;
  std::vector<double> u_px, v_px;
  std::vector<std::uint8_t> valid;
};

struct DicFields {
  std::vector<double> x_px, y_px;  // reference positions of the grid points
  std::vector<int> row, col;       // grid indices of each point
  int rows = 0, cols = 0;
  std::vector<DicFrame> frames;
};

// Empty when the case file holds no DIC results. Throws data::CaseFileError for a /dic without
// the grid indices or camera frames the report draws by.
std::optional<DicFields> read_dic(const data::CaseReader& reader);

}  // namespace kolsky::pipelines::detail
