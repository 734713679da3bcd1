#include "kolsky/dic/case_io.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <utility>

#include "kolsky/data/error.h"
#include "kolsky/data/xdmf.h"

namespace kolsky::dic {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string frame_name(int f) {
  std::ostringstream s;
  s << std::setw(4) << std::setfill('0') << f;
  return s.str();
}

}  // namespace

void DicCaseRecord::start(const Grid& g, int frames) {
  grid = g;
  frames_requested = frames;
  frames_done_ = 0;
  const auto n = static_cast<Eigen::Index>(grid.size());
  const auto nf = static_cast<Eigen::Index>(frames);
  for (data::RowMatrixXd* m : {&u_px, &v_px, &exx, &eyy, &exy, &exx_eulerian, &eyy_eulerian,
                               &exy_eulerian, &cc, &displacement_sd_px}) {
    m->resize(nf, n);
  }
  valid.resize(nf, n);
  status.resize(nf, n);
  reference_frame.assign(static_cast<std::size_t>(frames), 0);
}

void DicCaseRecord::add(const FrameOutput& out) {
  const auto r = static_cast<Eigen::Index>(frames_done_);
  const auto n = static_cast<Eigen::Index>(grid.size());
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const auto& p = out.point[i];
    const auto& gl = out.strains.green_lagrange[i];
    const auto& ea = out.strains.eulerian_almansi[i];
    valid(r, k) = p ? 1 : 0;
    status(r, k) = static_cast<int>(out.status[i]);
    u_px(r, k) = p ? p->u : kNaN;
    v_px(r, k) = p ? p->v : kNaN;
    cc(r, k) = p ? p->zncc : kNaN;
    displacement_sd_px(r, k) = p ? p->displacement_sd_px : kNaN;
    exx(r, k) = gl ? gl->xx : kNaN;
    eyy(r, k) = gl ? gl->yy : kNaN;
    exy(r, k) = gl ? gl->xy : kNaN;
    exx_eulerian(r, k) = ea ? ea->xx : kNaN;
    eyy_eulerian(r, k) = ea ? ea->yy : kNaN;
    exy_eulerian(r, k) = ea ? ea->xy : kNaN;
  }
  reference_frame[static_cast<std::size_t>(frames_done_)] = out.reference_frame;
  ++frames_done_;
}

void DicCaseRecord::trim() {
  const auto nd = static_cast<Eigen::Index>(frames_done_);
  const auto n = static_cast<Eigen::Index>(grid.size());
  for (data::RowMatrixXd* m : {&u_px, &v_px, &exx, &eyy, &exy, &exx_eulerian, &eyy_eulerian,
                               &exy_eulerian, &cc, &displacement_sd_px}) {
    m->conservativeResize(nd, n);
  }
  valid.conservativeResize(nd, n);
  status.conservativeResize(nd, n);
  reference_frame.resize(static_cast<std::size_t>(frames_done_));
}

std::vector<double> DicCaseRecord::frame_time_s() const {
  std::vector<double> t(static_cast<std::size_t>(frames_done_));
  for (std::size_t f = 0; f < t.size(); ++f) {
    t[f] = times_s.empty() ? static_cast<double>(f + 1) : times_s[f + 1];
  }
  return t;
}

void write_dic_group(data::GroupWriter& g, const DicCaseRecord& r,
                     const std::function<void(data::GroupWriter&)>& extra) {
  const auto n = static_cast<Eigen::Index>(r.grid.size());
  const int done = r.frames_done();
  std::vector<double> xs(r.grid.size()), ys(r.grid.size());
  std::vector<std::int64_t> rows(r.grid.size()), cols(r.grid.size());
  data::RowMatrixXd xy(n, 2);
  for (std::size_t k = 0; k < r.grid.size(); ++k) {
    xs[k] = r.grid.x_px[k];
    ys[k] = r.grid.y_px[k];
    rows[k] = r.grid.lattice_j[k];
    cols[k] = r.grid.lattice_i[k];
    xy(static_cast<Eigen::Index>(k), 0) = xs[k];
    xy(static_cast<Eigen::Index>(k), 1) = ys[k];
  }
  std::vector<std::int64_t> camera_frame(static_cast<std::size_t>(done));
  for (int f = 0; f < done; ++f) camera_frame[static_cast<std::size_t>(f)] = f + 1;
  g.set_attribute("method", std::string("Ncorr (IC-GN, first-order, ZNSSD, RG-DIC)"));
  g.set_attribute("reference_image", r.reference_image);
  g.set_attribute("subset_radius_px", static_cast<std::int64_t>(r.subset_radius_px));
  g.set_attribute("spacing_px", static_cast<std::int64_t>(r.spacing_px));
  g.set_attribute("interpolation", std::string(interpolation_name(r.interpolation)));
  g.set_attribute("min_correlation", r.min_correlation);
  g.set_attribute("strain_radius_grid_points",
                  static_cast<std::int64_t>(r.strain_radius_grid_points));
  g.set_attribute("frame_times_known", static_cast<std::int64_t>(r.times_s.empty() ? 0 : 1));
  if (r.pixel_size_m) g.set_attribute("pixel_size_m", *r.pixel_size_m);
  g.set_attribute("termination", std::string(r.interrupted ? "interrupted" : "finished"));
  g.set_attribute("frames_requested", static_cast<std::int64_t>(r.frames_requested));
  g.write("x_px", xs, "px");
  g.write("y_px", ys, "px");
  g.write("grid_xy_px", xy, "px");
  g.write("grid_row", rows, "1");
  g.write("grid_col", cols, "1");
  g.write("frame_time_s", r.frame_time_s(), r.times_s.empty() ? "1" : "s");
  g.write("camera_frame", camera_frame, "1");
  g.write("reference_frame", r.reference_frame, "1");
  g.write("u_px", r.u_px, "px");
  g.write("v_px", r.v_px, "px");
  g.write("exx", r.exx, "1");
  g.write("eyy", r.eyy, "1");
  g.write("exy", r.exy, "1");
  g.write("exx_eulerian", r.exx_eulerian, "1");
  g.write("eyy_eulerian", r.eyy_eulerian, "1");
  g.write("exy_eulerian", r.exy_eulerian, "1");
  g.write("cc", r.cc, "1");
  g.write("displacement_sd_px", r.displacement_sd_px, "px");
  g.write("valid", r.valid, "1");
  g.write("status", r.status, "1");
  std::string names;
  for (int c = 0; c < kPointStatusCount; ++c) {
    if (c > 0) names += ',';
    names += status_name(static_cast<PointStatus>(c));
  }
  g.set_attribute("status_names", names);
  if (extra) extra(g);
  data::GroupWriter fg = g.subgroup("frames");
  for (Eigen::Index f = 0; f < done; ++f) {
    data::GroupWriter one = fg.subgroup(frame_name(static_cast<int>(f) + 1));
    data::RowMatrixXd d(n, 2), e(n, 3);
    d.col(0) = r.u_px.row(f).transpose();
    d.col(1) = r.v_px.row(f).transpose();
    e.col(0) = r.exx.row(f).transpose();
    e.col(1) = r.eyy.row(f).transpose();
    e.col(2) = r.exy.row(f).transpose();
    one.write("displacement_px", d, "px");
    one.write("strain", e, "1");
    one.write("cc", std::vector<double>(r.cc.row(f).begin(), r.cc.row(f).end()), "1");
    std::vector<double> vd(static_cast<std::size_t>(n));
    for (Eigen::Index k = 0; k < n; ++k) {
      vd[static_cast<std::size_t>(k)] = static_cast<double>(r.valid(f, k));
    }
    one.write("valid", vd, "1");
  }
}

std::filesystem::path write_dic_xdmf(const std::filesystem::path& case_path,
                                     const DicCaseRecord& r) {
  const int n = static_cast<int>(r.grid.size());
  data::XdmfSeries series;
  series.name = "dic";
  series.geometry_path = "/dic/grid_xy_px";
  series.node_count = n;
  series.times_s = r.frame_time_s();
  for (int f = 0; f < r.frames_done(); ++f) {
    const std::string base = "/dic/frames/" + frame_name(f + 1);
    series.attributes.push_back(
        {{"displacement_px", base + "/displacement_px", data::XdmfCenter::node, n, 2},
         {"strain", base + "/strain", data::XdmfCenter::node, n, 3},
         {"cc", base + "/cc", data::XdmfCenter::node, n, 1},
         {"valid", base + "/valid", data::XdmfCenter::node, n, 1}});
  }
  const std::filesystem::path xdmf =
      case_path.parent_path() / (case_path.stem().string() + ".dic.xdmf");
  data::write_xdmf(xdmf, case_path.filename().string(), series);
  return xdmf;
}

std::optional<DicCaseFields> read_dic_fields(const data::CaseReader& r) {
  if (!r.exists("/dic/u_px") || !r.exists("/dic/x_px")) return std::nullopt;
  DicCaseFields d;
  d.x_px = r.read_vector("/dic/x_px");
  d.y_px = r.read_vector("/dic/y_px");
  if (r.exists("/dic/grid_row")) d.grid_row = r.read_int_vector("/dic/grid_row");
  if (r.exists("/dic/grid_col")) d.grid_col = r.read_int_vector("/dic/grid_col");
  d.u_px = r.read_matrix("/dic/u_px");
  d.v_px = r.read_matrix("/dic/v_px");
  d.valid = r.read_int_matrix("/dic/valid");
  // Files written before the unit was in the name say frame_time.
  const std::string times = r.exists("/dic/frame_time_s") ? "/dic/frame_time_s" : "/dic/frame_time";
  d.frame_time_s = r.read_vector(times);
  d.frame_time_unit = r.unit(times);
  if (r.exists("/dic/camera_frame")) d.camera_frame = r.read_int_vector("/dic/camera_frame");
  // Shapes: u, v and valid are frames x points, with one point per x_px entry and one frame per
  // frame_time_s (and camera_frame) entry. A file that disagrees is named, not read past.
  const auto n = static_cast<Eigen::Index>(d.x_px.size());
  const auto bad = [&](const std::string& dataset, const std::string& what) {
    return data::CaseFileError(r.path().string() + ": dataset " + dataset + " " + what);
  };
  const auto shape = [](Eigen::Index rows, Eigen::Index cols) {
    return std::to_string(rows) + " x " + std::to_string(cols);
  };
  const auto frames = d.u_px.rows();
  if (n == 0) throw bad("/dic/x_px", "is empty: no DIC grid points");
  if (d.y_px.size() != d.x_px.size()) {
    throw bad("/dic/y_px",
              "has " + std::to_string(d.y_px.size()) + " points, /dic/x_px " + std::to_string(n));
  }
  if (frames == 0 || d.u_px.cols() == 0) {
    throw bad("/dic/u_px",
              "is empty (" + shape(frames, d.u_px.cols()) + "): no DIC frames to compare");
  }
  if (d.u_px.cols() != n) {
    throw bad("/dic/u_px", "is " + shape(frames, d.u_px.cols()) +
                               " (frames x points), but the grid has " + std::to_string(n) +
                               " points (transposed or from another grid?)");
  }
  const std::string u_shape = shape(frames, d.u_px.cols());
  if (d.v_px.rows() != frames || d.v_px.cols() != n) {
    throw bad("/dic/v_px", "is " + shape(d.v_px.rows(), d.v_px.cols()) + ", /dic/u_px " + u_shape +
                               " (frames x points)");
  }
  if (d.valid.rows() != frames || d.valid.cols() != n) {
    throw bad("/dic/valid", "is " + shape(d.valid.rows(), d.valid.cols()) + ", /dic/u_px " +
                                u_shape + " (frames x points)");
  }
  if (d.frame_time_s.size() != static_cast<std::size_t>(frames)) {
    throw bad(times, "has " + std::to_string(d.frame_time_s.size()) + " times for the " +
                         std::to_string(frames) + " frames of /dic/u_px");
  }
  if (!d.camera_frame.empty() && d.camera_frame.size() != static_cast<std::size_t>(frames)) {
    throw bad("/dic/camera_frame", "has " + std::to_string(d.camera_frame.size()) +
                                       " entries for the " + std::to_string(frames) +
                                       " frames of /dic/u_px");
  }
  for (const auto* grid : {&d.grid_row, &d.grid_col}) {
    if (!grid->empty() && grid->size() != d.x_px.size()) {
      throw bad(grid == &d.grid_row ? "/dic/grid_row" : "/dic/grid_col",
                "has " + std::to_string(grid->size()) + " points, /dic/x_px " + std::to_string(n));
    }
  }
  return d;
}

}  // namespace kolsky::dic
