// Report section: the crack pattern of the simulation (/simulation/cracks) over the camera
// frame, placed as the camera sees the specimen (docs/conventions.md, image frame):
//   image x = centre_x + x / pixel_size,  image y = centre_y - y / pixel_size.
// Each broken semi-spring is drawn as its semi-edge: from the edge vertex nearest the spring
// (a node of block a of its edge) half the edge length toward the spring, the part of the
// interface it stood for (PAPER.md: semi-springs 5 % from the vertex, semi-edges). Without the
// mesh and spring tables a dot marks the spring's position. Tension breaks red, shear blue.
// The frame is the last synthetic frame beside the DIC reference image, else the DIC
// reference image, else the specimen (outline minus flaws) drawn in the camera's pixels.
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "kolsky/dic/roi.h"
#include "report_builder.h"

namespace kolsky::pipelines::detail {
namespace {

// An 8-bit grey copy of a camera image (any depth), stretched to its own range.
cv::Mat to_grey8(const cv::Mat& image) {
  cv::Mat grey = image;
  if (grey.channels() > 1) cv::cvtColor(grey, grey, cv::COLOR_BGR2GRAY);
  double lo = 0, hi = 0;
  cv::minMaxLoc(grey, &lo, &hi);
  cv::Mat out;
  grey.convertTo(out, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0,
                 hi > lo ? -lo * 255.0 / (hi - lo) : 0);
  return out;
}

}  // namespace

Background camera_background(const data::CaseReader& reader, const data::Scenario& s) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (reader.has_attribute("/dic", "reference_image")) {
    const fs::path ref = reader.attribute_string("/dic", "reference_image");
    if (reader.exists("/experiment/synthetic/frame_file")) {
      const auto names = reader.read_strings("/experiment/synthetic/frame_file");
      if (!names.empty()) candidates.push_back(ref.parent_path() / names.back());
    }
    candidates.push_back(ref);
  }
  for (const auto& c : candidates) {
    std::error_code ec;
    if (!fs::exists(c, ec)) continue;
    const cv::Mat image = cv::imread(c.string(), cv::IMREAD_UNCHANGED);
    if (image.empty() || image.cols != s.camera.width_px || image.rows != s.camera.height_px)
      continue;
    return {to_grey8(image), "camera frame " + c.filename().string()};
  }
  const cv::Mat mask =
      dic::specimen_mask(s.specimen, s.camera, s.camera.width_px, s.camera.height_px);
  cv::Mat grey(mask.size(), CV_8U, cv::Scalar(40));
  grey.setTo(cv::Scalar(170), mask);
  return {grey, "the specimen (outline minus flaws) in the camera's pixels; no frame file found"};
}

void report_cracks(const data::CaseReader& reader, ReportBuilder& out) {
  out.section("cracks", "Crack pattern: simulation over the camera frame");
  const bool have_cracks =
      reader.exists("/simulation/cracks/position") && reader.exists("/simulation/cracks/mode");
  if (!have_cracks) {
    out.missing(
        "/simulation/cracks: the crack record of a run with fracture (kolsky simulate "
        "--fracture)");
  }
  if (!reader.exists("/setup/scenario_toml")) {
    out.missing("/setup: the camera placement needed to draw the cracks over the frame");
  }
  if (!have_cracks || !reader.exists("/setup/scenario_toml")) {
    out.paragraph("No crack pattern to show.");
    return;
  }
  const data::Scenario s = data::read_setup(reader);
  const auto& cam = s.camera;
  const auto mode = reader.read_int_vector("/simulation/cracks/mode");
  const std::size_t n = mode.size();
  data::RowMatrixXd position(0, 2);
  if (n > 0) position = reader.read_matrix("/simulation/cracks/position");
  std::vector<double> time;
  if (n > 0 && reader.exists("/simulation/cracks/time"))
    time = reader.read_vector("/simulation/cracks/time");
  std::vector<std::int64_t> spring;
  if (n > 0 && reader.exists("/simulation/cracks/spring"))
    spring = reader.read_int_vector("/simulation/cracks/spring");
  // Mesh and spring tables for the semi-edges.
  const bool have_edges = !spring.empty() && reader.exists("/simulation/springs/edge_blocks") &&
                          reader.exists("/simulation/springs/edge_length") &&
                          reader.exists("/simulation/mesh/nodes") &&
                          reader.exists("/simulation/mesh/triangles");
  data::RowMatrixXi edge_blocks, triangles;
  data::RowMatrixXd nodes;
  std::vector<double> edge_length;
  if (have_edges) {
    edge_blocks = reader.read_int_matrix("/simulation/springs/edge_blocks");
    edge_length = reader.read_vector("/simulation/springs/edge_length");
    nodes = reader.read_matrix("/simulation/mesh/nodes");
    triangles = reader.read_int_matrix("/simulation/mesh/triangles");
  }
  const Background bg = camera_background(reader, s);
  std::vector<unsigned char> png;
  cv::imencode(".png", bg.grey, png);

  auto px = [&](double x, double y) {
    return std::pair<double, double>{cam.specimen_centre_px.x + x / cam.pixel_size_m,
                                     cam.specimen_centre_px.y - y / cam.pixel_size_m};
  };
  const double w = cam.width_px, h = cam.height_px;
  const double stroke = std::max(1.0, w / 500.0);
  std::string lines;
  int tension = 0, shear = 0, segments = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool is_tension = mode[i] == 1;
    (is_tension ? tension : shear) += 1;
    const char* colour = is_tension ? "#e0201b" : "#1f5fd6";
    const double x = position(static_cast<Eigen::Index>(i), 0);
    const double y = position(static_cast<Eigen::Index>(i), 1);
    const std::string tip =
        time.size() == n ? " data-time-us=\"" + format_number(time[i] * 1e6) + "\"" : "";
    const std::string kind = is_tension ? "tension" : "shear";
    bool drawn = false;
    if (have_edges) {
      const auto e = static_cast<Eigen::Index>(spring[i] / 2);
      if (e >= 0 && e < edge_blocks.rows() && static_cast<std::size_t>(e) < edge_length.size()) {
        const auto a = edge_blocks(e, 0);
        double best = 1e300, vx = 0, vy = 0;
        for (int k = 0; a >= 0 && a < triangles.rows() && k < 3; ++k) {
          const auto node = triangles(a, k);
          const double d = std::hypot(nodes(node, 0) - x, nodes(node, 1) - y);
          if (d < best) {
            best = d;
            vx = nodes(node, 0);
            vy = nodes(node, 1);
          }
        }
        if (best > 0 && best < edge_length[static_cast<std::size_t>(e)]) {
          const double half = 0.5 * edge_length[static_cast<std::size_t>(e)];
          const double ex = vx + (x - vx) / best * half, ey = vy + (y - vy) / best * half;
          const auto [x0, y0] = px(vx, vy);
          const auto [x1, y1] = px(ex, ey);
          lines += "<line class=\"crack " + kind + "\"" + tip + " x1=\"" + format_number(x0, 6) +
                   "\" y1=\"" + format_number(y0, 6) + "\" x2=\"" + format_number(x1, 6) +
                   "\" y2=\"" + format_number(y1, 6) + "\" stroke=\"" + colour +
                   "\" stroke-width=\"" + format_number(stroke) + "\" stroke-linecap=\"round\"/>\n";
          drawn = true;
          ++segments;
        }
      }
    }
    if (!drawn) {
      const auto [cx, cy] = px(x, y);
      lines += "<circle class=\"crack " + kind + "\"" + tip + " cx=\"" + format_number(cx, 6) +
               "\" cy=\"" + format_number(cy, 6) + "\" r=\"" + format_number(1.2 * stroke) +
               "\" fill=\"" + colour + "\"/>\n";
    }
  }
  const double legend = std::max(14.0, h / 40.0);
  std::string overlay = lines;
  overlay += "<rect x=\"8\" y=\"8\" width=\"" + format_number(legend * 9) + "\" height=\"" +
             format_number(legend * 2.6) + "\" fill=\"white\" fill-opacity=\"0.8\"/>";
  overlay += "<text x=\"14\" y=\"" + format_number(8 + legend * 1.1) + "\" font-size=\"" +
             format_number(legend) + "\" fill=\"#e0201b\">tension (" + std::to_string(tension) +
             ")</text>";
  overlay += "<text x=\"14\" y=\"" + format_number(8 + legend * 2.3) + "\" font-size=\"" +
             format_number(legend) + "\" fill=\"#1f5fd6\">shear (" + std::to_string(shear) +
             ")</text>\n";
  std::string summary = std::to_string(n) + " broken semi-springs: " + std::to_string(tension) +
                        " in tension, " + std::to_string(shear) + " in shear";
  if (!time.empty()) {
    summary += "; first at t = " + format_number(time.front() * 1e6) +
               " us, last at t = " + format_number(time.back() * 1e6) + " us";
  }
  out.paragraph(html_escape(summary) + ". Drawn at their reference positions (" +
                (have_edges ? std::string("semi-edges") : std::string("dots: no mesh tables")) +
                ") over " + html_escape(bg.what) + ", " + format_number(cam.pixel_size_m * 1e3) +
                " mm/px, specimen centre at (" + format_number(cam.specimen_centre_px.x) + ", " +
                format_number(cam.specimen_centre_px.y) + ") px.");
  out.overlay_figure("cracks", png, cam.width_px, cam.height_px, overlay,
                     "Crack pattern of the simulation: tension breaks red, shear breaks blue (" +
                         std::to_string(segments) + " semi-edges drawn).");
}

}  // namespace kolsky::pipelines::detail
