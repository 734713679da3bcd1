// The report's interactive viewer (pipelines/src/report_interactive.h): its data and size bound,
// and the page driven in headless Chromium (?viewer=STEPS, report_viewer.js): the slider changes
// the frame drawn (two screenshots), the hover readout gives the value at a known point, the
// crack overlay follows the frame, a click on a plot moves to the nearest frame, and the page
// loads in a network namespace without a network.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>

#include "../../pipelines/src/report_interactive.h"
#include "kolsky/data/case_file.h"
#include "kolsky/pipelines/report.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {
using ::testing::HasSubstr;

// A hand-built case (Specimen III's /setup: camera 924 x 768 px, centre (462, 384) px,
// 0.1 mm/px). /dic: a 20 x 12 grid, 10 px apart from (362, 324) px, frames k = 0..5 (camera
// frames 1..6) at t = 2 (k + 1) us with
//   u = 0.25 (k + 1) + 0.001 (x - 362) px,   v = -0.1 (k + 1) + 0.002 (y - 324) px,
// and the point (372, 324) not valid. /simulation: two blocks covering the grid, moving
// rigidly by 0.5 (k + 1) px along +x and 0.2 (k + 1) px upward (v = -0.2 (k + 1) px in the
// image) at the same times. /dic/cracks: one path in camera frame 4. /experiment/pulses: 41
// samples from -20 us to 20 us.
constexpr int kFrames = 6, kCols = 20, kRows = 12;

std::filesystem::path viewer_case(const testing::ScratchDir& dir) {
  const auto path = dir / "viewer.h5";
  data::write_setup(
      path, data::load_scenario(testing::scenario_dir() / "study" / "specimen-III-100MPa.toml"));
  data::update_case_file(path, "/dic", [](data::GroupWriter& g) {
    std::vector<double> x, y, times;
    std::vector<std::int64_t> row, col, frame;
    for (int r = 0; r < kRows; ++r) {
      for (int c = 0; c < kCols; ++c) {
        x.push_back(362 + 10 * c);
        y.push_back(324 + 10 * r);
        row.push_back(r);
        col.push_back(c);
      }
    }
    const auto n = static_cast<Eigen::Index>(x.size());
    data::RowMatrixXd u(kFrames, n), v(kFrames, n), valid(kFrames, n);
    for (int k = 0; k < kFrames; ++k) {
      times.push_back(2e-6 * (k + 1));
      frame.push_back(k + 1);
      for (Eigen::Index p = 0; p < n; ++p) {
        const auto i = static_cast<std::size_t>(p);
        u(k, p) = 0.25 * (k + 1) + 0.001 * (x[i] - 362);
        v(k, p) = -0.1 * (k + 1) + 0.002 * (y[i] - 324);
        valid(k, p) = p == 1 ? 0.0 : 1.0;
      }
    }
    g.write("x_px", x, "px");
    g.write("y_px", y, "px");
    g.write("grid_row", row, "1");
    g.write("grid_col", col, "1");
    g.write("u_px", u, "px");
    g.write("v_px", v, "px");
    g.write("valid", valid, "1");
    g.write("frame_time_s", times, "s");
    g.write("camera_frame", frame, "1");
    g.set_attribute("spacing_px", std::int64_t{10});
    g.set_attribute("frame_times_known", std::int64_t{1});
    auto cracks = g.subgroup("cracks");
    cracks.write("vertex_crack", std::vector<std::int64_t>{1, 1}, "1");
    cracks.write("vertex_frame", std::vector<std::int64_t>{4, 4}, "1");
    cracks.write("vertex_index", std::vector<std::int64_t>{0, 1}, "1");
    cracks.write("vertex_x_px", std::vector<double>{400, 420}, "px");
    cracks.write("vertex_y_px", std::vector<double>{330, 340}, "px");
  });
  data::update_case_file(path, "/simulation", [](data::GroupWriter& sim) {
    auto mesh = sim.subgroup("mesh");
    data::RowMatrixXd nodes(6, 2);
    nodes << -0.03, -0.03, 0.03, -0.03, 0.03, 0.03, -0.03, -0.03, 0.03, 0.03, -0.03, 0.03;
    mesh.write("nodes", nodes, "m");
    data::RowMatrixXi triangles(2, 3);
    triangles << 0, 1, 2, 3, 4, 5;
    mesh.write("triangles", triangles, "1");
    auto frames = sim.subgroup("frames");
    std::vector<double> times;
    for (int k = 0; k < kFrames; ++k) {
      times.push_back(2e-6 * (k + 1));
      data::RowMatrixXd d(6, 2);
      for (int i = 0; i < 6; ++i) {
        d(i, 0) = 0.5 * (k + 1) * 1e-4;
        d(i, 1) = 0.2 * (k + 1) * 1e-4;
      }
      char name[8];
      std::snprintf(name, sizeof name, "%04d", k);
      frames.subgroup(name).write("displacement", d, "m");
    }
    frames.write("time", times, "s");
  });
  data::update_case_file(path, "/experiment", [](data::GroupWriter& e) {
    auto p = e.subgroup("pulses");
    std::vector<double> t, ei, er, et, stress, strain, rate, eq;
    for (int i = 0; i <= 40; ++i) {
      const double s = (i - 20) * 1e-6;
      t.push_back(s);
      ei.push_back(1e-4 * std::max(0.0, s * 1e5));
      er.push_back(-0.2 * ei.back());
      et.push_back(0.8 * ei.back());
      stress.push_back(5e12 * std::max(0.0, s));
      strain.push_back(1e2 * std::max(0.0, s));
      rate.push_back(s > 0 ? 100.0 : 0.0);
      eq.push_back(0.0);
    }
    p.write("time_s", t, "s");
    p.write("eps_i", ei, "1");
    p.write("eps_r", er, "1");
    p.write("eps_t", et, "1");
    p.write("stress_Pa", stress, "Pa");
    p.write("strain", strain, "1");
    p.write("strain_rate_per_s", rate, "1/s");
    p.write("equilibrium", eq, "1");
    for (const char* a :
         {"peak_stress_Pa", "strain_at_peak", "mean_strain_rate_per_s", "mean_abs_equilibrium"}) {
      p.set_attribute(a, 1.0);
    }
  });
  return path;
}

TEST(ReportViewer, EveryFrameIsEmbeddedAndAStrideKeepsTheFieldsInTheirBudget) {
  testing::ScratchDir dir("viewer-data");
  const auto path = viewer_case(dir);
  const data::CaseReader reader(path);
  const auto full = detail::viewer_data(reader, detail::ViewerLimits{});
  EXPECT_EQ(full.frames, kFrames);
  EXPECT_EQ(full.stride, 1);
  EXPECT_EQ(full.embedded_points, kRows * kCols);
  EXPECT_TRUE(full.simulated);
  // 6 frames x 4 fields x 240 points x 2 bytes, in base64.
  EXPECT_EQ(full.fields_base64.size(), 4u * ((kFrames * 4 * kRows * kCols * 2 + 2) / 3));
  EXPECT_THAT(full.json, HasSubstr("\"camera_frame\":4"));
  // A budget below that: every 2nd row and column (10 x 6 points), within the budget.
  detail::ViewerLimits small;
  small.field_chars = 10000;
  const auto reduced = detail::viewer_data(reader, small);
  EXPECT_EQ(reduced.frames, kFrames);
  EXPECT_EQ(reduced.stride, 2);
  EXPECT_EQ(reduced.embedded_points, 60);
  EXPECT_LE(reduced.fields_base64.size(), small.field_chars);
  EXPECT_THAT(reduced.json, HasSubstr("\"stride\":2"));
}

// 180 frames of the whole 924 x 768 camera on a grid `spacing` px apart (Specimen III's
// /setup), every point valid, u = 0.01 k + 0.001 x px, v = -0.005 k px, and two blocks over the
// camera moving by 0.01 k px: the largest /dic a 924 x 768 camera gives at that spacing.
std::filesystem::path full_camera_case(const testing::ScratchDir& dir, int spacing) {
  const auto path = dir / ("full-" + std::to_string(spacing) + ".h5");
  data::write_setup(
      path, data::load_scenario(testing::scenario_dir() / "study" / "specimen-III-100MPa.toml"));
  constexpr int frames = 180;
  data::update_case_file(path, "/dic", [&](data::GroupWriter& g) {
    std::vector<double> x, y, times;
    std::vector<std::int64_t> row, col, frame;
    for (int r = 0; r * spacing < 768; ++r) {
      for (int c = 0; c * spacing < 924; ++c) {
        x.push_back(c * spacing);
        y.push_back(r * spacing);
        row.push_back(r);
        col.push_back(c);
      }
    }
    const auto n = static_cast<Eigen::Index>(x.size());
    data::RowMatrixXd u(frames, n), v(frames, n);
    for (int k = 0; k < frames; ++k) {
      times.push_back(2e-6 * k);
      frame.push_back(k + 1);
      for (Eigen::Index p = 0; p < n; ++p) {
        u(k, p) = 0.01 * k + 0.001 * x[static_cast<std::size_t>(p)];
        v(k, p) = -0.005 * k;
      }
    }
    g.write("x_px", x, "px");
    g.write("y_px", y, "px");
    g.write("grid_row", row, "1");
    g.write("grid_col", col, "1");
    g.write("u_px", u, "px");
    g.write("v_px", v, "px");
    g.write("valid", data::RowMatrixXd(data::RowMatrixXd::Ones(frames, n)), "1");
    g.write("frame_time_s", times, "s");
    g.write("camera_frame", frame, "1");
    g.set_attribute("spacing_px", std::int64_t{spacing});
  });
  data::update_case_file(path, "/simulation", [&](data::GroupWriter& sim) {
    auto mesh = sim.subgroup("mesh");
    data::RowMatrixXd nodes(6, 2);
    nodes << -0.05, -0.04, 0.05, -0.04, 0.05, 0.04, -0.05, -0.04, 0.05, 0.04, -0.05, 0.04;
    mesh.write("nodes", nodes, "m");
    data::RowMatrixXi triangles(2, 3);
    triangles << 0, 1, 2, 3, 4, 5;
    mesh.write("triangles", triangles, "1");
    auto group = sim.subgroup("frames");
    std::vector<double> times;
    for (int k = 0; k < frames; ++k) {
      times.push_back(2e-6 * k);
      char name[8];
      std::snprintf(name, sizeof name, "%04d", k);
      group.subgroup(name).write(
          "displacement", data::RowMatrixXd(data::RowMatrixXd::Constant(6, 2, 0.01 * k * 1e-4)),
          "m");
    }
    group.write("time", times, "s");
  });
  return path;
}

// The bound of issue 30: under 25 MB for 180 frames of a 924 x 768 camera. At 8 px (116 x 96
// points) the four fields would take 21.4 MB of base64: every 2nd row and column is kept.
TEST(ReportViewer, TheWholeCameraAt8PxFor180FramesGivesAPageUnder25MB) {
  testing::ScratchDir dir("viewer-size");
  const auto path = full_camera_case(dir, 8);
  const auto start = std::chrono::steady_clock::now();
  const ReportSummary s = write_report(path, dir / "out", ReportOptions{});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto bytes = std::filesystem::file_size(s.html_path);
  const auto d = detail::viewer_data(data::CaseReader(path), detail::ViewerLimits{});
  std::printf(
      "[ measured ] %d frames, %d of %d points (stride %d), fields %zu chars, page %ju "
      "bytes, report %.1f s\n",
      d.frames, d.embedded_points, d.grid_points, d.stride, d.fields_base64.size(),
      static_cast<std::uintmax_t>(bytes), seconds);
  EXPECT_EQ(d.frames, 180);
  EXPECT_EQ(d.grid_points, 116 * 96);
  EXPECT_EQ(d.stride, 2);
  EXPECT_EQ(d.embedded_points, 58 * 48);
  EXPECT_LT(bytes, 25'000'000u);
}

std::string chromium() {
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (std::filesystem::exists(c)) return c;
  }
  return "";
}

// Chromium on the report with ?viewer=STEPS: its DOM (dump) or a screenshot of a 1400 x 1000
// window. `prefix` runs before the browser (e.g. a network namespace).
std::string browse(const testing::ScratchDir& dir, const std::filesystem::path& html,
                   const std::string& steps, const std::string& output,
                   const std::string& prefix = "") {
  static int run = 0;
  const std::string out = (dir / ("run" + std::to_string(++run))).string();
  const std::string action =
      output.empty() ? " --dump-dom" : " --screenshot=" + (dir / output).string();
  const std::string command = prefix + "timeout 90 " + chromium() +
                              " --headless --no-sandbox --disable-gpu --disable-quic"
                              " --no-first-run --disable-background-networking"
                              " --disable-component-update --disable-sync --user-data-dir=" +
                              (dir / "profile").string() +
                              " --window-size=1400,1000 --virtual-time-budget=3000" + action +
                              " 'file://" + std::filesystem::absolute(html).string() +
                              "?viewer=" + steps + "' > " + out + " 2>/dev/null";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  return testing::read_text_file(out);
}

std::string text_of(const std::string& dom, const std::string& id) {
  std::smatch m;
  if (!std::regex_search(dom, m, std::regex("id=\"" + id + "\"[^>]*>([^<]*)<"))) return "";
  return m[1];
}

std::string attribute_of_viewer(const std::string& dom, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(dom, m, std::regex("<div id=\"kv\"[^>]*" + name + "=\"([^\"]*)\"")))
    return "";
  return m[1];
}

class ReportViewerPage : public ::testing::Test {
 protected:
  void SetUp() override {
    if (chromium().empty()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh)";
    html_ = write_report(viewer_case(dir_), dir_ / "out", ReportOptions{}).html_path;
  }
  testing::ScratchDir dir_{"viewer-page"};
  std::filesystem::path html_;
};

// The lines of #kv-drive-log, one per step.
std::vector<std::string> drive_log(const std::string& page) {
  std::vector<std::string> lines;
  const auto start = page.find("id=\"kv-drive-log\"");
  if (start == std::string::npos) return lines;
  const std::string dom = page.substr(start, page.find("</ol>", start) - start);
  const std::regex li("<li>([^<]*)</li>");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), li); it != std::sregex_iterator();
       ++it)
    lines.push_back((*it)[1]);
  return lines;
}

TEST_F(ReportViewerPage, TheHoverReadoutGivesTheValuesAtAKnownPoint) {
  // Point (412, 374) px, frame k = 2: u = 0.75 + 0.05 = 0.8 px measured, 1.5 px simulated;
  // v = -0.3 + 0.1 = -0.2 px measured, -0.6 px simulated. In mm: x = (412 - 462) 0.1 = -5 mm,
  // y = (384 - 374) 0.1 = 1 mm. Then the point not valid in any frame, and a place with no
  // point.
  const std::string dom =
      browse(dir_, html_,
             "only;frame:2;hover:412,374;quantity:v;hover:412,374;hover:372,324;hover:300,300", "");
  EXPECT_THAT(text_of(dom, "kv-check"), HasSubstr("viewer check: ok frames=6 points=240"));
  EXPECT_EQ(attribute_of_viewer(dom, "data-frame"), "2");
  const auto log = drive_log(dom);
  ASSERT_EQ(log.size(), 7u) << dom.substr(0, 2000);
  const std::string& u = log[2];
  EXPECT_THAT(u, HasSubstr("frame=2 "));
  EXPECT_THAT(u, HasSubstr("x = 412.0 px, y = 374.0 px (x = -5.00 mm, y = 1.00 mm)"));
  EXPECT_THAT(u, HasSubstr("DIC u = 0.800 px (0.0800 mm)"));
  EXPECT_THAT(u, HasSubstr("simulation u = 1.500 px"));
  EXPECT_THAT(u, HasSubstr("difference -0.700 px"));
  const std::string& v = log[4];
  EXPECT_THAT(v, HasSubstr("DIC v = -0.200 px"));
  EXPECT_THAT(v, HasSubstr("simulation v = -0.600 px"));
  EXPECT_THAT(v, HasSubstr("difference 0.400 px"));
  EXPECT_THAT(log[5], HasSubstr("DIC v = not valid"));
  EXPECT_THAT(log[6], HasSubstr("no DIC point here"));
}

TEST_F(ReportViewerPage, MovingTheSliderChangesTheFrameShown) {
  const std::string dom = browse(dir_, html_, "only;frame:1", "");
  const std::string rect = attribute_of_viewer(dom, "data-panel-rect");
  int left = 0, top = 0, width = 0, height = 0;
  ASSERT_EQ(std::sscanf(rect.c_str(), "%d,%d,%d,%d", &left, &top, &width, &height), 4) << rect;
  // Inside the DIC panel's border.
  const cv::Rect panel(left + 2, top + 2, width - 4, height - 4);
  auto shot = [&](const std::string& steps, const std::string& name) {
    browse(dir_, html_, steps, name);
    const cv::Mat image = cv::imread((dir_ / name).string(), cv::IMREAD_COLOR);
    EXPECT_FALSE(image.empty()) << name;
    EXPECT_TRUE((cv::Rect(0, 0, image.cols, image.rows) & panel) == panel) << name;
    return image.empty() ? image : image(panel).clone();
  };
  const cv::Mat first = shot("only;frame:1", "frame1.png");
  const cv::Mat again = shot("only;frame:1", "frame1-again.png");
  const cv::Mat later = shot("only;frame:4", "frame4.png");
  ASSERT_FALSE(first.empty() || again.empty() || later.empty());
  auto changed = [](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    cv::cvtColor(d, d, cv::COLOR_BGR2GRAY);
    return cv::countNonZero(d > 8);
  };
  EXPECT_EQ(changed(first, again), 0);
  // With colour limits over all frames, u grows by 0.75 px everywhere from frame 1 to 4: the
  // whole field changes colour (240 cells of about 10 x 10 px at this zoom).
  EXPECT_GT(changed(first, later), 5000);
}

TEST_F(ReportViewerPage, CracksFollowTheFrameAndAPlotClickMovesToTheNearestFrame) {
  // The path is in camera frame 4 (index 3) only. Frames at 2, 4, ..., 12 us: a click at
  // 7.3 us goes to 8 us (index 3), at 2.9 us to 2 us (index 0).
  const auto log = drive_log(browse(
      dir_, html_, "frame:3;frame:2;frame:0;click-plot:pulses,7.3;click-plot:stress,2.9", ""));
  ASSERT_EQ(log.size(), 5u);
  EXPECT_THAT(log[0], HasSubstr("frame=3 cracks=1,0,0"));
  EXPECT_THAT(log[1], HasSubstr("frame=2 cracks=0,0,0"));
  EXPECT_THAT(log[3], HasSubstr("frame=3 cracks=1,0,0"));
  EXPECT_THAT(log[4], HasSubstr("frame=0 "));
}

TEST_F(ReportViewerPage, ThePageLoadsWithTheNetworkOff) {
  // A user and network namespace of its own: no interface but a loopback that is down.
  if (std::system("unshare -rn true > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "unshare -rn is not permitted here";
  // /proc/net/dev lists the interfaces of the caller's namespace: there, the loopback alone.
  const std::string interfaces = (dir_ / "interfaces").string();
  ASSERT_EQ(std::system(("unshare -rn cat /proc/net/dev > " + interfaces).c_str()), 0);
  const std::string listed = testing::read_text_file(interfaces);
  EXPECT_EQ(std::count(listed.begin(), listed.end(), ':'), 1) << listed;
  EXPECT_THAT(listed, HasSubstr("lo:"));
  const std::string dom = browse(dir_, html_, "frame:3;hover:412,374", "", "unshare -rn ");
  EXPECT_THAT(text_of(dom, "kv-check"), HasSubstr("viewer check: ok frames=6"));
  EXPECT_THAT(text_of(dom, "kv-check"), HasSubstr("background=1 fetched=0"));
  EXPECT_THAT(text_of(dom, "render-check"), HasSubstr("render check: ok"));
  EXPECT_THAT(text_of(dom, "render-check"), HasSubstr("errors=0"));
  EXPECT_THAT(text_of(dom, "kv-readout"), HasSubstr("DIC u = 1.050 px"));
}

}  // namespace
}  // namespace kolsky::pipelines
