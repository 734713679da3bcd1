#include "kolsky/calibrate/measurements.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kolsky/data/error.h"
#include "kolsky/dic/case_io.h"

namespace kolsky::calibrate {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double mad_sd(const std::vector<double>& v) {
  const double m = median(v);
  std::vector<double> dev(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) dev[i] = std::abs(v[i] - m);
  return 1.4826 * median(dev);
}

// Case-file inputs (docs/calibration.md, "Case-file inputs"). The /experiment/pulses layout
// belongs to `kolsky pulses` (every path read is in this file); /dic is read by the dic module
// (dic::read_dic_fields).
constexpr const char* kPulsesGroup = "/experiment/pulses";
constexpr const char* kGaugesGroup = "/experiment/gauges";
std::string first_existing(const data::CaseReader& r, const std::string& group,
                           std::initializer_list<const char*> names) {
  for (const char* n : names) {
    const std::string p = group + "/" + n;
    if (r.exists(p)) return p;
  }
  std::string all;
  for (const char* n : names) all += (all.empty() ? "" : " or ") + group + "/" + n;
  throw data::CaseFileError(r.path().string() + ": missing dataset " + all);
}

}  // namespace

double baseline_noise_sd(const std::vector<double>& time_s, const std::vector<double>& value,
                         double baseline_end_s) {
  std::vector<double> v;
  for (std::size_t i = 0; i < time_s.size() && i < value.size(); ++i) {
    if (time_s[i] < baseline_end_s) v.push_back(value[i]);
  }
  if (v.size() < 8) return 0.0;
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= v.size();
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (v.size() - 1));
}

double second_difference_noise_sd(const std::vector<double>& value) {
  if (value.size() < 3) return 0.0;
  std::vector<double> d2(value.size() - 2);
  for (std::size_t i = 1; i + 1 < value.size(); ++i) {
    d2[i - 1] = value[i + 1] - 2.0 * value[i] + value[i - 1];
  }
  return mad_sd(d2) / std::sqrt(6.0);
}

double dic_noise_sd_px(const DicSeries& dic) {
  std::vector<double> d2;
  const int frames = static_cast<int>(dic.frame_time_s.size());
  for (int q = 0; q < static_cast<int>(dic.x_px.size()); ++q) {
    for (int f = 1; f + 1 < frames; ++f) {
      if (!dic.valid(f - 1, q) || !dic.valid(f, q) || !dic.valid(f + 1, q)) continue;
      d2.push_back(dic.u_px(f + 1, q) - 2.0 * dic.u_px(f, q) + dic.u_px(f - 1, q));
      d2.push_back(dic.v_px(f + 1, q) - 2.0 * dic.v_px(f, q) + dic.v_px(f - 1, q));
    }
  }
  return d2.size() < 8 ? 0.0 : mad_sd(d2) / std::sqrt(6.0);
}

namespace {
// A measured record must hold numbers: a NaN there is the experiment's, and is named as such
// (otherwise every run's residuals turn non-finite and the calibrator blames the simulation).
void check_finite_measurement(const data::CaseReader& reader, const std::string& dataset,
                              const std::vector<double>& values) {
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) {
      throw data::CaseFileError(reader.path().string() + ": the experiment holds a non-finite " +
                                "value: " + dataset + "[" + std::to_string(k) +
                                "] = " + std::to_string(values[k]) +
                                " (the measured record, not the simulation); rerun `kolsky "
                                "pulses` or repair the record");
    }
  }
}
}  // namespace

std::optional<DicSeries> read_dic_series(const data::CaseReader& reader, const data::Camera& camera,
                                         const CaseDataOptions& options) {
  const auto fields = options.use_dic ? dic::read_dic_fields(reader) : std::nullopt;
  if (!fields) return std::nullopt;
  DicSeries d;
  d.frame_time_s = fields->frame_time_s;
  d.x_px = fields->x_px;
  d.y_px = fields->y_px;
  d.u_px = fields->u_px;
  d.v_px = fields->v_px;
  d.valid = fields->valid;
  for (Eigen::Index f = 0; f < d.u_px.rows(); ++f) {
    for (Eigen::Index k = 0; k < d.u_px.cols(); ++k) {
      if (d.valid(f, k) != 0 && !(std::isfinite(d.u_px(f, k)) && std::isfinite(d.v_px(f, k)))) {
        throw data::CaseFileError(
            reader.path().string() + ": the experiment's DIC holds a non-finite displacement " +
            "marked valid: /dic/u_px or /dic/v_px at frame row " + std::to_string(f) + ", point " +
            std::to_string(k) + " (the measured data, not the simulation)");
      }
    }
  }
  d.centre_px = camera.specimen_centre_px;
  d.pixel_size_m = camera.pixel_size_m;
  d.noise_sd_px = std::max(dic_noise_sd_px(d), options.dic_noise_floor_px);
  return d;
}

bool has_measured_pulses(const data::CaseReader& reader) {
  return reader.exists(kPulsesGroup) && reader.exists(std::string(kPulsesGroup) + "/eps_r");
}

Measurements read_measurements(const data::CaseReader& reader, const data::Camera& camera,
                               const CaseDataOptions& options) {
  Measurements m;
  const std::string pg = kPulsesGroup;
  if (!reader.exists(pg) || !reader.exists(pg + "/eps_r")) {
    throw data::CaseFileError(reader.path().string() + ": no measured pulses (" + pg +
                              "/eps_r); run `kolsky pulses` on the gauge records first");
  }
  const std::vector<double> time =
      reader.read_vector(first_existing(reader, pg, {"time_s", "time"}));
  for (GaugeChannel c : options.channels) {
    GaugeSeries s;
    s.channel = c;
    s.name = channel_name(c);
    std::string path;
    switch (c) {
      case GaugeChannel::incident:
        path = pg + "/eps_i";
        break;
      case GaugeChannel::reflected:
        path = pg + "/eps_r";
        break;
      case GaugeChannel::transmitted:
        path = pg + "/eps_t";
        break;
      case GaugeChannel::stress:
        path = first_existing(reader, pg, {"stress_Pa", "stress"});
        break;
    }
    s.value = reader.read_vector(path);
    s.time_s = time;
    if (s.value.size() != time.size()) {
      throw data::CaseFileError(reader.path().string() + ": " + path +
                                " and the time base differ in length");
    }
    if (time.empty()) throw data::CaseFileError(reader.path().string() + ": " + path + " is empty");
    check_finite_measurement(reader, first_existing(reader, pg, {"time_s", "time"}), time);
    check_finite_measurement(reader, path, s.value);
    const bool whole = !(options.window_end_s > options.window_start_s);
    s.window_start_s = whole ? time.front() : options.window_start_s;
    s.window_end_s = whole ? time.back() : options.window_end_s;
    // eps_i and eps_r come from one gauge record: the reflected window starts d later on the
    // gauge clock, so where the pulse is longer than the round trip each holds the other's
    // tail (GaugeSeries::incident_overlap_s).
    if ((c == GaugeChannel::incident || c == GaugeChannel::reflected) &&
        reader.has_attribute(pg, "incident_start_s") &&
        reader.has_attribute(pg, "reflected_start_s")) {
      s.incident_overlap_s = reader.attribute_double(pg, "reflected_start_s") -
                             reader.attribute_double(pg, "incident_start_s");
    }
    // Pre-pulse baseline of the raw gauge record (gauge clock, before the pulse's detected
    // start), else face-clock samples before 0, else the second-difference estimate.
    double sd = 0.0;
    const bool incident_bar = c != GaugeChannel::transmitted && c != GaugeChannel::stress;
    const std::string raw =
        std::string(kGaugesGroup) + (incident_bar ? "/incident_strain" : "/transmitted_strain");
    const char* start_attr = incident_bar ? "incident_start_s" : "transmitted_start_s";
    if (c != GaugeChannel::stress && reader.exists(raw) &&
        reader.exists(std::string(kGaugesGroup) + "/time_s") &&
        reader.has_attribute(pg, start_attr)) {
      sd = baseline_noise_sd(reader.read_vector(std::string(kGaugesGroup) + "/time_s"),
                             reader.read_vector(raw), reader.attribute_double(pg, start_attr));
    }
    if (!(sd > 0.0)) sd = baseline_noise_sd(time, s.value, 0.0);
    if (!(sd > 0.0)) sd = second_difference_noise_sd(s.value);
    s.noise_sd = std::max(sd, options.gauge_noise_floor);
    if (!(s.noise_sd > 0.0)) {
      double peak = 0.0;
      for (double v : s.value) peak = std::max(peak, std::abs(v));
      s.noise_sd = std::max(1e-3 * peak, std::numeric_limits<double>::min());
    }
    m.gauges.push_back(std::move(s));
  }
  if (auto d = read_dic_series(reader, camera, options)) m.dic.push_back(std::move(*d));
  return m;
}

}  // namespace kolsky::calibrate
