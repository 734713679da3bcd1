#include "dic_reader.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "kolsky/data/error.h"
#include "kolsky/dic/case_io.h"

namespace kolsky::pipelines::detail {

std::optional<DicFields> read_dic(const data::CaseReader& r) {
  const auto fields = dic::read_dic_fields(r);
  if (!fields) return std::nullopt;
  const auto missing = [&](const std::string& dataset) {
    return data::CaseFileError(r.path().string() + ": missing dataset " + dataset);
  };
  if (fields->grid_row.empty()) throw missing("/dic/grid_row");
  if (fields->grid_col.empty()) throw missing("/dic/grid_col");
  if (fields->camera_frame.empty()) throw missing("/dic/camera_frame");
  DicFields d;
  d.x_px = fields->x_px;
  d.y_px = fields->y_px;
  for (auto v : fields->grid_row) d.row.push_back(static_cast<int>(v));
  for (auto v : fields->grid_col) d.col.push_back(static_cast<int>(v));
  // Grid indices may start anywhere: shift them to zero.
  const int r0 = *std::min_element(d.row.begin(), d.row.end());
  const int c0 = *std::min_element(d.col.begin(), d.col.end());
  for (auto& v : d.row) v -= r0;
  for (auto& v : d.col) v -= c0;
  d.rows = *std::max_element(d.row.begin(), d.row.end()) + 1;
  d.cols = *std::max_element(d.col.begin(), d.col.end()) + 1;
  const auto& u = fields->u_px;
  const auto& v = fields->v_px;
  for (Eigen::Index f = 0; f < u.rows(); ++f) {
    DicFrame fr;
    fr.camera_frame = static_cast<int>(fields->camera_frame[static_cast<std::size_t>(f)]);
    fr.time_s = fields->frame_time_s[static_cast<std::size_t>(f)];
    for (Eigen::Index k = 0; k < u.cols(); ++k) {
      const bool ok = fields->valid(f, k) != 0 && std::isfinite(u(f, k)) && std::isfinite(v(f, k));
      fr.u_px.push_back(ok ? u(f, k) : NAN);
      fr.v_px.push_back(ok ? v(f, k) : NAN);
      fr.valid.push_back(ok ? 1 : 0);
    }
    d.frames.push_back(std::move(fr));
  }
  return d;
}

}  // namespace kolsky::pipelines::detail
