#include "dic_reader.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "kolsky/data/error.h"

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
  // Shapes: u, v and valid are frames x points, with one point per x_px entry and one frame per
  // frame_time_s and camera_frame entry. A file that disagrees is named, not read past.
  const auto n = static_cast<Eigen::Index>(d.x_px.size());
  const auto bad = [&](const std::string& dataset, const std::string& what) {
    return data::CaseFileError(r.path().string() + ": dataset " + dataset + " " + what);
  };
  const auto shape = [](const data::RowMatrixXd& m) {
    return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
  };
  if (n == 0) throw bad("/dic/x_px", "is empty: no DIC grid points");
  if (d.y_px.size() != d.x_px.size()) {
    throw bad("/dic/y_px",
              "has " + std::to_string(d.y_px.size()) + " points, /dic/x_px " + std::to_string(n));
  }
  if (u.rows() == 0 || u.cols() == 0) {
    throw bad("/dic/u_px", "is empty (" + shape(u) + "): no DIC frames to compare");
  }
  if (u.cols() != n) {
    throw bad("/dic/u_px", "is " + shape(u) + " (frames x points), but the grid has " +
                               std::to_string(n) + " points (transposed or from another grid?)");
  }
  for (const auto& [name, m] : {std::pair<std::string, const data::RowMatrixXd*>{"/dic/v_px", &v},
                                {"/dic/valid", &valid}}) {
    if (m->rows() != u.rows() || m->cols() != u.cols()) {
      throw bad(name, "is " + shape(*m) + ", /dic/u_px " + shape(u) + " (frames x points)");
    }
  }
  if (times.size() != static_cast<std::size_t>(u.rows())) {
    throw bad("/dic/frame_time_s", "has " + std::to_string(times.size()) + " times for the " +
                                       std::to_string(u.rows()) + " frames of /dic/u_px");
  }
  if (frames.size() != static_cast<std::size_t>(u.rows())) {
    throw bad("/dic/camera_frame", "has " + std::to_string(frames.size()) + " entries for the " +
                                       std::to_string(u.rows()) + " frames of /dic/u_px");
  }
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
