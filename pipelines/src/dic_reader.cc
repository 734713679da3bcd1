#include "dic_reader.h"

#include <algorithm>
#include <cmath>

namespace kolsky::pipelines::detail {

std::optional<DicFields> read_dic(const data::CaseReader& r) {
  if (!r.exists("/dic/u_px") || !r.exists("/dic/x_px")) return std::nullopt;
  DicFields d;
  d.x_px = r.read_vector("/dic/x_px");
  d.y_px = r.read_vector("/dic/y_px");
  for (auto v : r.read_int_vector("/dic/grid_row")) d.row.push_back(static_cast<int>(v));
  for (auto v : r.read_int_vector("/dic/grid_col")) d.col.push_back(static_cast<int>(v));
  if (d.row.size() != d.x_px.size() || d.col.size() != d.x_px.size()) return std::nullopt;
  // Grid indices may start anywhere: shift them to zero.
  const int r0 = d.row.empty() ? 0 : *std::min_element(d.row.begin(), d.row.end());
  const int c0 = d.col.empty() ? 0 : *std::min_element(d.col.begin(), d.col.end());
  for (auto& v : d.row) v -= r0;
  for (auto& v : d.col) v -= c0;
  d.rows = d.row.empty() ? 0 : *std::max_element(d.row.begin(), d.row.end()) + 1;
  d.cols = d.col.empty() ? 0 : *std::max_element(d.col.begin(), d.col.end()) + 1;
  const auto u = r.read_matrix("/dic/u_px");
  const auto v = r.read_matrix("/dic/v_px");
  const auto valid = r.read_matrix("/dic/valid");
  const auto times = r.read_vector("/dic/frame_time_s");
  const auto frames = r.read_int_vector("/dic/camera_frame");
  for (Eigen::Index f = 0; f < u.rows(); ++f) {
    DicFrame fr;
    fr.camera_frame = static_cast<int>(frames[static_cast<std::size_t>(f)]);
    fr.time_s = times[static_cast<std::size_t>(f)];
    for (Eigen::Index k = 0; k < u.cols(); ++k) {
      const bool ok = valid(f, k) != 0.0 && std::isfinite(u(f, k)) && std::isfinite(v(f, k));
      fr.u_px.push_back(ok ? u(f, k) : NAN);
      fr.v_px.push_back(ok ? v(f, k) : NAN);
      fr.valid.push_back(ok ? 1 : 0);
    }
    d.frames.push_back(std::move(fr));
  }
  return d;
}

}  // namespace kolsky::pipelines::detail
