// `kolsky roi REF --out mask.png`: the region-of-interest mask that `kolsky dic --roi` takes,
// drawn in the browser over the reference frame (a page served on the loopback interface only,
// at a random port, until the mask is saved or --timeout-s passes), or written at once from
// --shape lines. --case starts from the case file's specimen outline minus its flaws
// (dic::specimen_mask). docs/dic.md "Drawing the ROI".
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "commands.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/dic/images.h"
#include "kolsky/dic/roi.h"
#include "kolsky/pipelines/roi_shapes.h"
#include "roi_page.h"
// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace kolsky::pipelines {
namespace {

struct RoiArgs {
  std::string reference;
  std::string out;
  std::string case_file;
  std::vector<std::string> shapes;
  double timeout_s = 600;
};

std::string png_bytes(const cv::Mat& image) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", image, buf)) throw std::runtime_error("cannot encode a PNG");
  return std::string(buf.begin(), buf.end());
}

// The reference as 8-bit grey for display: 16-bit containers scaled by their own maximum.
cv::Mat display_image(const cv::Mat& reference) {
  if (reference.depth() == CV_8U) return reference;
  double max = 0;
  cv::minMaxLoc(reference, nullptr, &max);
  cv::Mat out;
  reference.convertTo(out, CV_8U, max > 0 ? 255.0 / max : 1.0);
  return out;
}

// The base mask as a green overlay, transparent outside.
cv::Mat overlay(const cv::Mat& base) {
  cv::Mat rgba(base.size(), CV_8UC4, cv::Scalar(0, 0, 0, 0));
  rgba.setTo(cv::Scalar(0, 255, 0, 255), base);
  return rgba;
}

std::size_t write_mask(const cv::Mat& base, const std::vector<RoiShape>& shapes,
                       const std::string& out) {
  const cv::Mat mask = apply_roi_shapes(base, shapes);
  const std::size_t inside = static_cast<std::size_t>(cv::countNonZero(mask));
  if (inside == 0) throw data::InputError(out + ": the mask would be empty (no pixel inside)");
  const std::filesystem::path tmp = out + ".tmp.png";
  if (!cv::imwrite(tmp.string(), mask)) throw data::InputError(out + ": cannot write");
  std::filesystem::rename(tmp, out);
  return inside;
}

void run(const RoiArgs& a) {
  std::vector<std::string> warnings;
  const cv::Mat reference = dic::read_frame({a.reference, 0}, &warnings);
  for (const auto& w : warnings) std::cerr << "kolsky roi: warning: " << w << "\n";
  if (a.out.empty()) throw data::InputError("--out: required (the mask PNG to write)");
  if (std::filesystem::path(a.out).extension() != ".png") {
    throw data::InputError(a.out + ": the mask is written as PNG; name it NAME.png");
  }
  cv::Mat base(reference.size(), CV_8U, cv::Scalar(0));
  std::string note = "Start: an empty mask.";
  if (!a.case_file.empty()) {
    const data::CaseReader reader(a.case_file);
    const data::Scenario s = data::read_setup(reader);
    base = dic::specimen_mask(s.specimen, s.camera, reference.cols, reference.rows);
    note = "Start: the specimen outline minus its flaws from " + a.case_file + ".";
  }
  if (!a.shapes.empty()) {
    std::string text;
    for (const auto& s : a.shapes) text += s + "\n";
    const auto shapes = parse_roi_shapes(text, "--shape");
    const std::size_t inside = write_mask(base, shapes, a.out);
    std::cout << "wrote " << a.out << " (" << reference.cols << " x " << reference.rows << " px, "
              << inside << " px inside, " << shapes.size() << " shape(s))\n";
    return;
  }
  if (!(a.timeout_s > 0)) throw data::InputError("--timeout-s: must be positive");

  httplib::Server server;
  std::mutex m;
  std::condition_variable done_cv;
  bool done = false;
  std::string outcome;
  const std::string page = roi_page_html(), ref_png = png_bytes(display_image(reference));
  const std::string base_png = png_bytes(overlay(base));
  const bool has_base = !a.case_file.empty();
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(page, "text/html; charset=utf-8");
  });
  server.Get("/reference.png", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(ref_png, "image/png");
  });
  server.Get("/base.png", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(base_png, "image/png");
  });
  server.Get("/info", [&](const httplib::Request&, httplib::Response& res) {
    std::string escaped;
    for (char ch : note)
      escaped += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
    res.set_content(std::string("{\"base\":") + (has_base ? "true" : "false") + ",\"note\":\"" +
                        escaped + "\"}",
                    "application/json");
  });
  server.Post("/save", [&](const httplib::Request& req, httplib::Response& res) {
    try {
      const auto shapes = parse_roi_shapes(req.body, "the page's shapes");
      const std::size_t inside = write_mask(base, shapes, a.out);
      std::ostringstream msg;
      msg << "wrote " << a.out << " (" << reference.cols << " x " << reference.rows << " px, "
          << inside << " px inside, " << shapes.size() << " shape(s))";
      res.set_content(msg.str() + "; you may close this page", "text/plain");
      std::lock_guard lock(m);
      outcome = msg.str();
      done = true;
      done_cv.notify_all();
    } catch (const std::exception& e) {
      res.status = 400;
      res.set_content(std::string("not saved: ") + e.what(), "text/plain");
    }
  });
  const int port = server.bind_to_any_port("127.0.0.1");
  if (port <= 0) throw std::runtime_error("cannot listen on 127.0.0.1");
  std::cout << "kolsky roi: open http://127.0.0.1:" << port << "/ and draw the region; "
            << "Save writes " << a.out << " (stops by itself after " << a.timeout_s << " s)"
            << std::endl;
  std::thread listener([&] { server.listen_after_bind(); });
  bool saved = false;
  {
    std::unique_lock lock(m);
    saved =
        done_cv.wait_for(lock, std::chrono::duration<double>(a.timeout_s), [&] { return done; });
  }
  // Let the page receive the answer to its save before the server stops.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  server.stop();
  listener.join();
  if (!saved) {
    throw data::InputError("no mask saved within --timeout-s " + std::to_string(a.timeout_s) +
                           " s; nothing written");
  }
  std::cout << outcome << "\n";
}

}  // namespace

void add_roi_command(CLI::App& app) {
  auto a = std::make_shared<RoiArgs>();
  auto* c = app.add_subcommand(
      "roi",
      "Draw the DIC region of interest over the reference frame in the browser (a local page) "
      "and save the mask that `kolsky dic --roi` takes");
  c->add_option("REF", a->reference, "Reference frame (image file)")->required();
  c->add_option("--out", a->out, "Mask to write (PNG, 255 inside, 0 outside)")->required();
  c->add_option("--case", a->case_file,
                "Start from this case file's specimen outline minus its flaws (/setup)");
  c->add_option("--shape", a->shapes,
                "Write at once, no page: 'include|exclude polygon X,Y,X,Y,...', "
                "'include|exclude rect X0,Y0,X1,Y1' or 'include|exclude circle X,Y,R' (px; "
                "repeatable, applied in order)");
  c->add_option("--timeout-s", a->timeout_s, "Stop the page after this many seconds")
      ->capture_default_str();
  c->callback([a] { run(*a); });
}

}  // namespace kolsky::pipelines
