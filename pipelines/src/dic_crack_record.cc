#include "dic_crack_record.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "kolsky/data/atomic_file.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

DicCrackRecord::DicCrackRecord(const dic::Grid& grid, int subset_radius_px,
                               const dic::CrackOptions& options, std::optional<data::Camera> camera)
    : camera_(std::move(camera)), tracker_(grid, subset_radius_px, options) {}

void DicCrackRecord::add(int frame, double time_s, const std::vector<dic::CrackPath>& paths) {
  tracker_.add(frame, time_s, paths);
}

void DicCrackRecord::write(data::GroupWriter& dic) const {
  data::GroupWriter g = dic.subgroup("cracks");
  std::vector<std::int64_t> v_frame, v_crack, v_index, v_measured;
  std::vector<double> v_x, v_y, v_xm, v_ym, v_tx, v_ty, v_open, v_slide, v_open_sd, v_slide_sd;
  std::vector<std::int64_t> p_frame, p_crack;
  std::vector<double> p_time, p_start_x, p_start_y, p_end_x, p_end_y, p_length, p_jump, p_jump_sd;
  std::vector<std::int64_t> t_id, t_first;
  std::vector<double> t_init_frame, t_init_time, t_threshold;
  for (const dic::CrackTrack& t : tracker_.tracks()) {
    t_id.push_back(t.id);
    t_first.push_back(t.first_frame);
    t_init_frame.push_back(t.initiation_frame ? static_cast<double>(*t.initiation_frame) : kNaN);
    t_init_time.push_back(t.initiation_time_s.value_or(kNaN));
    t_threshold.push_back(t.threshold_px);
    for (const dic::CrackTrack::Seen& s : t.history) {
      const auto& vs = s.path.vertices;
      p_frame.push_back(s.frame);
      p_crack.push_back(t.id);
      p_time.push_back(s.time_s);
      p_start_x.push_back(vs.front().x_px);
      p_start_y.push_back(vs.front().y_px);
      p_end_x.push_back(vs.back().x_px);
      p_end_y.push_back(vs.back().y_px);
      p_length.push_back(s.path.length_px);
      p_jump.push_back(s.path.max_jump_px);
      p_jump_sd.push_back(s.path.max_jump_sd_px);
      for (std::size_t i = 0; i < vs.size(); ++i) {
        const dic::CrackVertex& v = vs[i];
        v_frame.push_back(s.frame);
        v_crack.push_back(t.id);
        v_index.push_back(static_cast<std::int64_t>(i));
        v_x.push_back(v.x_px);
        v_y.push_back(v.y_px);
        v_xm.push_back(camera_ ? (v.x_px - camera_->specimen_centre_px.x) * camera_->pixel_size_m
                               : kNaN);
        v_ym.push_back(camera_ ? -(v.y_px - camera_->specimen_centre_px.y) * camera_->pixel_size_m
                               : kNaN);
        v_tx.push_back(v.tangent_x);
        v_ty.push_back(v.tangent_y);
        v_measured.push_back(v.measured ? 1 : 0);
        v_open.push_back(v.measured ? v.opening_px : kNaN);
        v_slide.push_back(v.measured ? v.sliding_px : kNaN);
        v_open_sd.push_back(v.measured ? v.opening_sd_px : kNaN);
        v_slide_sd.push_back(v.measured ? v.sliding_sd_px : kNaN);
      }
    }
  }
  g.set_attribute("crack_count", static_cast<std::int64_t>(t_id.size()));
  g.set_attribute("convention",
                  std::string("opening and sliding: left-side minus right-side displacement "
                              "along the normal (-t_y, t_x) and the tangent t of the path"));
  g.write("vertex_frame", v_frame, "1");
  g.write("vertex_crack", v_crack, "1");
  g.write("vertex_index", v_index, "1");
  g.write("vertex_x_px", v_x, "px");
  g.write("vertex_y_px", v_y, "px");
  g.write("vertex_x_m", v_xm, "m");
  g.write("vertex_y_m", v_ym, "m");
  g.write("vertex_tangent_x", v_tx, "1");
  g.write("vertex_tangent_y", v_ty, "1");
  g.write("vertex_measured", v_measured, "1");
  g.write("opening_px", v_open, "px");
  g.write("sliding_px", v_slide, "px");
  g.write("opening_sd_px", v_open_sd, "px");
  g.write("sliding_sd_px", v_slide_sd, "px");
  g.write("path_frame", p_frame, "1");
  g.write("path_crack", p_crack, "1");
  g.write("path_time_s", p_time, "s");
  g.write("path_start_x_px", p_start_x, "px");
  g.write("path_start_y_px", p_start_y, "px");
  g.write("path_end_x_px", p_end_x, "px");
  g.write("path_end_y_px", p_end_y, "px");
  g.write("path_length_px", p_length, "px");
  g.write("path_max_jump_px", p_jump, "px");
  g.write("path_max_jump_sd_px", p_jump_sd, "px");
  g.write("crack_id", t_id, "1");
  g.write("crack_first_frame", t_first, "1");
  g.write("crack_initiation_frame", t_init_frame, "1");
  g.write("crack_initiation_time_s", t_init_time, "s");
  g.write("crack_threshold_px", t_threshold, "px");
}

void DicCrackRecord::write_csv(const fs::path& directory) const {
  std::ostringstream v, t;
  v << std::setprecision(9)
    << "frame,crack,vertex,x_px,y_px,x_mm,y_mm,tangent_x,tangent_y,opening_px,sliding_px,"
       "opening_sd_px,sliding_sd_px\n";
  t << std::setprecision(9)
    << "crack,first_frame,initiation_frame,initiation_time_us,threshold_px,last_frame,"
       "last_length_px,last_max_jump_px\n";
  for (const dic::CrackTrack& track : tracker_.tracks()) {
    for (const dic::CrackTrack::Seen& s : track.history) {
      for (std::size_t i = 0; i < s.path.vertices.size(); ++i) {
        const dic::CrackVertex& x = s.path.vertices[i];
        v << s.frame << ',' << track.id << ',' << i << ',' << x.x_px << ',' << x.y_px << ',';
        if (camera_) {
          v << (x.x_px - camera_->specimen_centre_px.x) * camera_->pixel_size_m * 1e3 << ','
            << -(x.y_px - camera_->specimen_centre_px.y) * camera_->pixel_size_m * 1e3 << ',';
        } else {
          v << ",,";
        }
        v << x.tangent_x << ',' << x.tangent_y << ',';
        if (x.measured) {
          v << x.opening_px << ',' << x.sliding_px << ',' << x.opening_sd_px << ','
            << x.sliding_sd_px << '\n';
        } else {
          v << ",,,\n";
        }
      }
    }
    const dic::CrackTrack::Seen& last = track.history.back();
    t << track.id << ',' << track.first_frame << ',';
    if (track.initiation_frame) t << *track.initiation_frame;
    t << ',';
    if (track.initiation_time_s) t << *track.initiation_time_s * 1e6;
    t << ',' << track.threshold_px << ',' << last.frame << ',' << last.path.length_px << ','
      << last.path.max_jump_px << '\n';
  }
  data::write_file_atomically(directory / "cracks.csv", v.str());
  data::write_file_atomically(directory / "crack_tracks.csv", t.str());
}

void DicCrackRecord::draw(cv::Mat& picture, int frame) const {
  for (const dic::CrackTrack& track : tracker_.tracks()) {
    for (const dic::CrackTrack::Seen& s : track.history) {
      if (s.frame != frame) continue;
      std::vector<cv::Point> line;
      for (const dic::CrackVertex& v : s.path.vertices) {
        line.emplace_back(static_cast<int>(std::lround(v.x_px)),
                          static_cast<int>(std::lround(v.y_px)));
      }
      cv::polylines(picture, line, false, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
      cv::polylines(picture, line, false, cv::Scalar(255, 0, 255), 2, cv::LINE_AA);
      cv::putText(picture, "crack " + std::to_string(track.id), line.back() + cv::Point(4, -4),
                  cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 0, 255), 1);
    }
  }
}

std::string DicCrackRecord::summary() const {
  std::ostringstream s;
  const auto& tracks = tracker_.tracks();
  s << tracks.size() << " crack(s)";
  for (const dic::CrackTrack& t : tracks) {
    s << "; crack " << t.id << ": seen from frame " << t.first_frame;
    if (t.initiation_frame) {
      s << ", initiated at frame " << *t.initiation_frame;
      if (t.initiation_time_s) {
        s << " (" << std::setprecision(4) << *t.initiation_time_s * 1e6 << " us)";
      }
    } else {
      s << ", not opened beyond its noise threshold";
    }
    s << ", last length " << std::setprecision(4) << t.history.back().path.length_px << " px";
  }
  return s.str();
}

}  // namespace kolsky::pipelines
