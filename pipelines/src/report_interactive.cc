// Report section: the interactive viewer (report_interactive.h). The page script
// (pipelines/assets/report_viewer.js) reads the JSON block #kv-data and the base64 block
// #kv-fields written here; docs/guide.md "The interactive viewer" describes what a user sees.
#include "report_interactive.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <utility>

#include "block_locator.h"
#include "dic_reader.h"
#include "report_pulse_curves.h"

namespace kolsky::pipelines::detail {
namespace {

// Code of a missing value (no valid DIC point, outside every block).
constexpr std::uint16_t kNoValue = 65535;
constexpr double kLargestCode = 65534.0;
// Samples of each pulse series at most (every k-th sample of the stored record).
constexpr std::size_t kSeriesSamples = 1500;
// Broken semi-springs drawn at most (the earliest, in the record's order).
constexpr std::size_t kSpringDots = 50000;

std::string number(double v, int precision = 6) {
  if (!std::isfinite(v)) return "null";
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", precision, v);
  return text;
}

// A JSON string literal safe inside <script>: '<', '>' and '&' as \u escapes.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      out += esc;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

template <class V>
std::string array(const V& values, int precision = 6) {
  std::string out = "[";
  bool first = true;
  for (const auto v : values) {
    if (!first) out += ',';
    first = false;
    out += number(static_cast<double>(v), precision);
  }
  return out + "]";
}

// Every k-th sample, k chosen so that at most kSeriesSamples remain.
std::vector<double> thinned(const std::vector<double>& v) {
  const std::size_t k = std::max<std::size_t>(1, (v.size() + kSeriesSamples - 1) / kSeriesSamples);
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); i += k) out.push_back(v[i]);
  return out;
}

std::string curves_json(const PulseCurves& c) {
  return "{\"time_us\":" + array(thinned(c.time_us)) + ",\"eps_i\":" + array(thinned(c.eps_i)) +
         ",\"eps_r\":" + array(thinned(c.eps_r)) + ",\"eps_t\":" + array(thinned(c.eps_t)) +
         ",\"stress_MPa\":" + array(thinned(c.stress_MPa)) +
         ",\"strain\":" + array(thinned(c.strain)) + "}";
}

// Quantised field of one frame: lo + code * step, kNoValue where the value is not finite.
struct Quantised {
  double lo = NAN, step = 0.0;  // lo NaN: no finite value in the frame
};

Quantised quantise(const std::vector<double>& values, std::vector<std::uint8_t>* bytes) {
  double lo = INFINITY, hi = -INFINITY;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  Quantised q;
  if (lo <= hi) {
    q.lo = lo;
    q.step = (hi - lo) / kLargestCode;
  }
  for (const double v : values) {
    std::uint16_t code = kNoValue;
    if (std::isfinite(v)) {
      code =
          q.step > 0.0
              ? static_cast<std::uint16_t>(std::clamp(std::lround((v - q.lo) / q.step), 0L, 65534L))
              : 0;
    }
    bytes->push_back(static_cast<std::uint8_t>(code & 0xff));
    bytes->push_back(static_cast<std::uint8_t>(code >> 8));
  }
  return q;
}

std::size_t base64_chars(std::size_t bytes) { return 4 * ((bytes + 2) / 3); }

struct Located {
  int block = -1;
  std::array<double, 3> weights{};
};

int nearest(const std::vector<double>& times, double t) {
  int best = -1;
  double gap = INFINITY;
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (std::abs(times[k] - t) < gap) {
      gap = std::abs(times[k] - t);
      best = static_cast<int>(k);
    }
  }
  return best;
}

std::string simulation_frame(int k) {
  char name[48];
  std::snprintf(name, sizeof name, "/simulation/frames/%04d/displacement", k);
  return name;
}

// The DIC crack paths of each frame: {"frame":camera_frame,"crack":id,"x_px":[],"y_px":[]}.
std::string dic_cracks_json(const data::CaseReader& r) {
  const std::string g = "/dic/cracks/";
  if (!r.exists(g + "vertex_crack") || !r.exists(g + "vertex_frame") ||
      !r.exists(g + "vertex_x_px") || !r.exists(g + "vertex_y_px"))
    return "[]";
  const auto crack = r.read_int_vector(g + "vertex_crack");
  const auto frame = r.read_int_vector(g + "vertex_frame");
  const auto x = r.read_vector(g + "vertex_x_px");
  const auto y = r.read_vector(g + "vertex_y_px");
  std::vector<std::int64_t> order;
  if (r.exists(g + "vertex_index")) order = r.read_int_vector(g + "vertex_index");
  const std::size_t n = std::min({crack.size(), frame.size(), x.size(), y.size()});
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<std::pair<std::int64_t, std::size_t>>>
      paths;
  for (std::size_t i = 0; i < n; ++i) {
    paths[{frame[i], crack[i]}].push_back(
        {order.size() == crack.size() ? order[i] : static_cast<std::int64_t>(i), i});
  }
  std::string out = "[";
  for (auto& [key, vertices] : paths) {
    std::sort(vertices.begin(), vertices.end());
    std::vector<double> px, py;
    for (const auto& [place, i] : vertices) {
      px.push_back(x[i]);
      py.push_back(y[i]);
    }
    if (out.size() > 1) out += ',';
    out += "{\"frame\":" + std::to_string(key.first) + ",\"crack\":" + std::to_string(key.second) +
           ",\"x_px\":" + array(px, 7) + ",\"y_px\":" + array(py, 7) + "}";
  }
  return out + "]";
}

// The simulated open edges of /comparison/cracks, each shown from its crack's first DIC frame:
// {"first_frame":f,"crack":id,"x0_px":..,"y0_px":..,"x1_px":..,"y1_px":..} as parallel arrays.
std::string compared_cracks_json(const data::CaseReader& r) {
  const std::string g = "/comparison/cracks/";
  if (!r.exists(g + "sim_segment_x0_px")) return "null";
  const auto seg_crack = r.exists(g + "sim_segment_crack")
                             ? r.read_int_vector(g + "sim_segment_crack")
                             : std::vector<std::int64_t>{};
  const auto x0 = r.read_vector(g + "sim_segment_x0_px");
  const auto y0 = r.read_vector(g + "sim_segment_y0_px");
  const auto x1 = r.read_vector(g + "sim_segment_x1_px");
  const auto y1 = r.read_vector(g + "sim_segment_y1_px");
  std::map<std::int64_t, std::int64_t> first_frame;
  if (r.exists(g + "sim_crack_id") && r.exists(g + "sim_crack_first_frame")) {
    const auto id = r.read_int_vector(g + "sim_crack_id");
    const auto first = r.read_int_vector(g + "sim_crack_first_frame");
    for (std::size_t i = 0; i < id.size() && i < first.size(); ++i) first_frame[id[i]] = first[i];
  }
  const std::size_t n = std::min({x0.size(), y0.size(), x1.size(), y1.size()});
  std::vector<double> first(n, 0.0), crack(n, 0.0);
  for (std::size_t i = 0; i < n && i < seg_crack.size(); ++i) {
    crack[i] = static_cast<double>(seg_crack[i]);
    const auto f = first_frame.find(seg_crack[i]);
    if (f != first_frame.end()) first[i] = static_cast<double>(f->second);
  }
  auto head = [n](const std::vector<double>& v) {
    return std::vector<double>(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n));
  };
  return "{\"first_frame\":" + array(first) + ",\"crack\":" + array(crack) +
         ",\"x0_px\":" + array(head(x0), 7) + ",\"y0_px\":" + array(head(y0), 7) +
         ",\"x1_px\":" + array(head(x1), 7) + ",\"y1_px\":" + array(head(y1), 7) + "}";
}

// The broken semi-springs of /simulation/cracks at their reference positions in the camera's
// pixels, with their times: {"x_px":[],"y_px":[],"time_us":[],"tension":[]}.
std::string simulated_cracks_json(const data::CaseReader& r, const data::Camera* cam) {
  if (cam == nullptr || !r.exists("/simulation/cracks/position") ||
      !r.exists("/simulation/cracks/time") || !r.exists("/simulation/cracks/mode"))
    return "null";
  const auto mode = r.read_int_vector("/simulation/cracks/mode");
  if (mode.empty()) return "null";
  const auto position = r.read_matrix("/simulation/cracks/position");
  const auto time = r.read_vector("/simulation/cracks/time");
  const std::size_t n =
      std::min({mode.size(), time.size(), static_cast<std::size_t>(position.rows()), kSpringDots});
  std::vector<double> x, y, t, tension;
  for (std::size_t i = 0; i < n; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    x.push_back(cam->specimen_centre_px.x + position(row, 0) / cam->pixel_size_m);
    y.push_back(cam->specimen_centre_px.y - position(row, 1) / cam->pixel_size_m);
    t.push_back(time[i] * 1e6);
    tension.push_back(mode[i] == 1 ? 1.0 : 0.0);
  }
  return "{\"x_px\":" + array(x, 7) + ",\"y_px\":" + array(y, 7) + ",\"time_us\":" + array(t) +
         ",\"tension\":" + array(tension) + "}";
}

}  // namespace

ViewerData viewer_data(const data::CaseReader& reader, const ViewerLimits& limits) {
  ViewerData out;
  const auto dic = read_dic(reader);
  if (!dic) return out;
  const bool have_setup = reader.exists("/setup/scenario_toml");
  std::unique_ptr<data::Scenario> scenario;
  if (have_setup) scenario = std::make_unique<data::Scenario>(data::read_setup(reader));
  const data::Camera* cam = scenario ? &scenario->camera : nullptr;
  const bool times_known = !reader.has_attribute("/dic", "frame_times_known") ||
                           reader.attribute_int("/dic", "frame_times_known") != 0;
  const bool have_sim = cam != nullptr && times_known && reader.exists("/simulation/frames/time") &&
                        reader.exists("/simulation/mesh/nodes") &&
                        reader.exists("/simulation/mesh/triangles");
  const int field_count = have_sim ? 4 : 2;
  const std::size_t frames = dic->frames.size();
  const std::size_t points = dic->x_px.size();

  // The smallest stride whose fields fit the budget.
  auto kept = [&](int stride) {
    std::vector<std::size_t> idx;
    for (std::size_t p = 0; p < points; ++p) {
      if (dic->row[p] % stride == 0 && dic->col[p] % stride == 0) idx.push_back(p);
    }
    return idx;
  };
  auto chars = [&](std::size_t n) {
    return base64_chars(frames * static_cast<std::size_t>(field_count) * n * 2);
  };
  int stride = 1;
  std::vector<std::size_t> idx = kept(stride);
  while (idx.size() > 1 && chars(idx.size()) > limits.field_chars) {
    auto next = kept(stride + 1);
    if (next.empty()) break;
    idx = std::move(next);
    ++stride;
  }

  // Grid geometry of the embedded points: x = x0 + col * dx, y = y0 + row * dy.
  std::vector<double> col(idx.size()), row(idx.size()), x(idx.size()), y(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    col[i] = dic->col[idx[i]] / stride;
    row[i] = dic->row[idx[i]] / stride;
    x[i] = dic->x_px[idx[i]];
    y[i] = dic->y_px[idx[i]];
  }
  auto fit = [&](const std::vector<double>& k, const std::vector<double>& v, double fallback) {
    const auto [lo, hi] = std::minmax_element(k.begin(), k.end());
    double step = fallback, sum_lo = 0, sum_hi = 0;
    int n_lo = 0, n_hi = 0;
    for (std::size_t i = 0; i < k.size(); ++i) {
      if (k[i] == *lo) sum_lo += v[i], ++n_lo;
      if (k[i] == *hi) sum_hi += v[i], ++n_hi;
    }
    if (*hi > *lo) step = (sum_hi / n_hi - sum_lo / n_lo) / (*hi - *lo);
    double origin = 0;
    for (std::size_t i = 0; i < k.size(); ++i) origin += v[i] - k[i] * step;
    return std::pair<double, double>{origin / static_cast<double>(k.size()), step};
  };
  const double spacing = reader.has_attribute("/dic", "spacing_px")
                             ? static_cast<double>(reader.attribute_int("/dic", "spacing_px"))
                             : 1.0;
  const auto [x0, dx] = fit(col, x, spacing * stride);
  const auto [y0, dy] = fit(row, y, spacing * stride);

  // The simulated displacement at each embedded point: its block and weights, once.
  std::vector<double> sim_times;
  std::vector<Located> located(idx.size());
  std::unique_ptr<BlockLocator> locator;
  if (have_sim) {
    sim_times = reader.read_vector("/simulation/frames/time");
    locator = std::make_unique<BlockLocator>(reader.read_matrix("/simulation/mesh/nodes"),
                                             reader.read_int_matrix("/simulation/mesh/triangles"));
    for (std::size_t i = 0; i < idx.size(); ++i) {
      const double sx = (x[i] - cam->specimen_centre_px.x) * cam->pixel_size_m;
      const double sy = (cam->specimen_centre_px.y - y[i]) * cam->pixel_size_m;
      located[i].block = locator->find(sx, sy, &located[i].weights);
    }
  }

  std::vector<std::uint8_t> bytes;
  bytes.reserve(frames * static_cast<std::size_t>(field_count) * idx.size() * 2);
  std::string frames_json = "[", quant_json = "[";
  int cached_k = -1;
  data::RowMatrixXd u_sim;
  for (std::size_t f = 0; f < frames; ++f) {
    const DicFrame& d = dic->frames[f];
    std::vector<double> u(idx.size()), v(idx.size());
    for (std::size_t i = 0; i < idx.size(); ++i) {
      u[i] = d.u_px[idx[i]];
      v[i] = d.v_px[idx[i]];
    }
    std::vector<Quantised> q{quantise(u, &bytes), quantise(v, &bytes)};
    int k = -1;
    if (have_sim) {
      k = nearest(sim_times, d.time_s);
      if (k != cached_k && k >= 0) {
        u_sim = reader.read_matrix(simulation_frame(k));
        cached_k = k;
      }
      std::vector<double> us(idx.size(), NAN), vs(idx.size(), NAN);
      for (std::size_t i = 0; i < idx.size() && k >= 0; ++i) {
        if (located[i].block < 0) continue;
        double ux = 0, uy = 0;
        for (int c = 0; c < 3; ++c) {
          const auto node = locator->triangles()(located[i].block, c);
          ux += located[i].weights[static_cast<std::size_t>(c)] * u_sim(node, 0);
          uy += located[i].weights[static_cast<std::size_t>(c)] * u_sim(node, 1);
        }
        // Image y runs downward, the specimen's y upward.
        us[i] = ux / cam->pixel_size_m;
        vs[i] = -uy / cam->pixel_size_m;
      }
      q.push_back(quantise(us, &bytes));
      q.push_back(quantise(vs, &bytes));
    }
    if (f > 0) {
      frames_json += ',';
      quant_json += ',';
    }
    frames_json +=
        "{\"camera_frame\":" + std::to_string(d.camera_frame) +
        ",\"time_us\":" + number(d.time_s * (times_known ? 1e6 : 1.0), 9) + ",\"sim_time_us\":" +
        (k >= 0 ? number(sim_times[static_cast<std::size_t>(k)] * 1e6, 9) : "null") + "}";
    quant_json += "[";
    for (std::size_t c = 0; c < q.size(); ++c) {
      if (c > 0) quant_json += ',';
      quant_json += number(q[c].lo, 10);
      quant_json += ',';
      quant_json += number(q[c].step, 10);
    }
    quant_json += "]";
  }
  frames_json += "]";
  quant_json += "]";

  std::string why_measured, why_simulated;
  const auto measured = measured_pulse_curves(reader, &why_measured);
  const auto simulated = simulated_pulse_curves(reader, &why_simulated);

  std::string background = "null";
  if (cam != nullptr) {
    const Background bg = camera_background(reader, *scenario);
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", bg.grey, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
    background = "{\"uri\":" + quoted("data:image/jpeg;base64," + base64(jpeg)) +
                 ",\"what\":" + quoted(bg.what) + "}";
  }
  std::string camera = "null";
  if (cam != nullptr) {
    camera = "{\"width_px\":" + std::to_string(cam->width_px) +
             ",\"height_px\":" + std::to_string(cam->height_px) +
             ",\"pixel_size_mm\":" + number(cam->pixel_size_m * 1e3, 9) + ",\"centre_px\":[" +
             number(cam->specimen_centre_px.x, 9) + "," + number(cam->specimen_centre_px.y, 9) +
             "]}";
  }

  std::ostringstream json;
  json << "{\"fields\":"
       << (have_sim ? "[\"u_dic\",\"v_dic\",\"u_sim\",\"v_sim\"]" : "[\"u_dic\",\"v_dic\"]")
       << ",\"times_known\":" << (times_known ? "true" : "false") << ",\"simulation_note\":"
       << quoted(have_sim ? ""
                 : !times_known
                     ? "the DIC frames have no times, so no simulated frame can be matched"
                     : "no /simulation/frames with /setup and /simulation/mesh")
       << ",\"stride\":" << stride << ",\"grid_points\":" << points
       << ",\"grid\":{\"x0_px\":" << number(x0, 9) << ",\"y0_px\":" << number(y0, 9)
       << ",\"dx_px\":" << number(dx, 9) << ",\"dy_px\":" << number(dy, 9)
       << "},\"points\":{\"col\":" << array(col) << ",\"row\":" << array(row)
       << ",\"x_px\":" << array(x, 8) << ",\"y_px\":" << array(y, 8)
       << "},\"frames\":" << frames_json << ",\"quant\":" << quant_json << ",\"camera\":" << camera
       << ",\"background\":" << background << ",\"cracks\":{\"dic\":" << dic_cracks_json(reader)
       << ",\"compared\":" << compared_cracks_json(reader)
       << ",\"springs\":" << simulated_cracks_json(reader, cam)
       << "},\"pulses\":{\"measured\":" << (measured ? curves_json(*measured) : "null")
       << ",\"simulated\":" << (simulated ? curves_json(*simulated) : "null") << "}}";
  out.json = json.str();
  out.fields_base64 = base64(bytes);
  out.frames = static_cast<int>(frames);
  out.grid_points = static_cast<int>(points);
  out.embedded_points = static_cast<int>(idx.size());
  out.stride = stride;
  out.simulated = have_sim;
  return out;
}

void report_interactive(const data::CaseReader& reader, ReportBuilder& out,
                        const ViewerLimits& limits) {
  out.section("viewer", "Interactive viewer: every DIC frame against the simulation");
  const ViewerData d = viewer_data(reader, limits);
  // What is missing is listed by the static fields section (report_fields.cc).
  if (d.json.empty()) {
    out.paragraph("No DIC frames to show (/dic).");
    return;
  }
  std::string note = "All " + std::to_string(d.frames) + " DIC frames; ";
  note += d.stride == 1
              ? "every one of the " + std::to_string(d.grid_points) + " grid points"
              : std::to_string(d.embedded_points) + " of the " + std::to_string(d.grid_points) +
                    " grid points (every " + std::to_string(d.stride) +
                    "th row and column, to keep the page's size bounded)";
  note +=
      ", values to 1/65534 of each frame's range. Drag the slider or press play; the mouse wheel "
      "zooms, dragging pans, hovering reads the values. Click a plot to go to the frame nearest "
      "that time.";
  out.paragraph(html_escape(note));
  out.raw(std::string("<style>") + report_viewer_style() + "</style>\n");
  out.raw("<div id=\"kv\" class=\"kv\">viewer: needs JavaScript</div>\n");
  out.raw("<script type=\"application/json\" id=\"kv-data\">" + d.json + "</script>\n");
  out.raw("<script type=\"text/plain\" id=\"kv-fields\">" + d.fields_base64 + "</script>\n");
  out.raw(std::string("<script>") + report_viewer_script() + "</script>\n");
}

}  // namespace kolsky::pipelines::detail
