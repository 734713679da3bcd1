#pragma once
// Measured data a calibration compares with: gauge histories and DIC displacements, each with
// its noise level (docs/calibration.md, "Noise and weights").
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/calibrate/forward_model.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/settings.h"

namespace kolsky::calibrate {

// One measured history on the face clock, compared over [window_start_s, window_end_s].
struct GaugeSeries {
  std::string name;
  GaugeChannel channel = GaugeChannel::transmitted;
  std::vector<double> time_s;
  std::vector<double> value;  // strain, or Pa for GaugeChannel::stress
  double window_start_s = 0.0;
  double window_end_s = 0.0;
  double noise_sd = 0.0;  // same unit as value; > 0
  // Incident-bar superposition (docs/calibration.md, "Gauge superposition"): a series cut from
  // the incident-bar gauge record by `kolsky pulses` holds both waves wherever they overlap at
  // the gauge. With d = incident_overlap_s (the gauge-clock delay between the reflected and the
  // incident windows, 2 x_g / C_b for automatic windows) the measured series are
  //   eps_r,meas(t) = eps_r(t) + eps_i(t + d),   eps_i,meas(t) = eps_i(t) + eps_r(t - d),
  // and the Eq. (11) stress built from them likewise. 0: the series is a pure face wave.
  double incident_overlap_s = 0.0;
};

// DIC displacements of reference points in the image (x to the right, y downward, pixels),
// frame times on the camera clock. Rows are frames, columns points.
struct DicSeries {
  std::vector<double> frame_time_s;
  std::vector<double> x_px, y_px;  // reference positions
  data::RowMatrixXd u_px, v_px;    // displacement, image axes
  data::RowMatrixXi valid;         // 1 where the point correlated in that frame
  double noise_sd_px = 0.0;        // > 0
  // Placement at nominal values: specimen-frame origin in the image and the pixel size.
  data::Point2 centre_px;
  double pixel_size_m = 1e-4;
};

struct Measurements {
  std::vector<GaugeSeries> gauges;
  std::vector<DicSeries> dic;  // zero or one entry
};

// Sample standard deviation of the samples before `baseline_end_s` (the pre-pulse baseline).
// Returns 0 with fewer than 8 such samples.
double baseline_noise_sd(const std::vector<double>& time_s, const std::vector<double>& value,
                         double baseline_end_s);
// Robust noise estimate of a series sampled on a smooth signal: 1.4826 MAD of the second
// differences / sqrt(6) (white noise e gives var(e_{k+1} - 2 e_k + e_{k-1}) = 6 var(e)).
double second_difference_noise_sd(const std::vector<double>& value);
// The same over all valid DIC points and both components, differencing along frames.
double dic_noise_sd_px(const DicSeries& dic);

// Which measured series to read from a case file.
struct CaseDataOptions {
  std::vector<GaugeChannel> channels = {GaugeChannel::reflected, GaugeChannel::transmitted};
  double window_start_s = 0.0;
  double window_end_s = 0.0;  // <= window_start_s: the whole record
  bool use_dic = true;
  double gauge_noise_floor = 0.0;  // lower bound of the gauge noise (value units)
  double dic_noise_floor_px = 0.01;
};

// Reads /experiment/pulses (or /experiment/gauges) and /dic from `reader` with the dataset
// paths listed in docs/calibration.md ("Case-file inputs"). Throws data::CaseFileError naming
// the missing dataset when neither gauge group is present.
Measurements read_measurements(const data::CaseReader& reader, const data::Camera& camera,
                               const CaseDataOptions& options);
// The /dic part of read_measurements() alone (nullopt without /dic/u_px or with use_dic off),
// for a shot that has DIC but no pulses.
std::optional<DicSeries> read_dic_series(const data::CaseReader& reader, const data::Camera& camera,
                                         const CaseDataOptions& options);
// True when the case file holds the measured pulses read_measurements() needs.
bool has_measured_pulses(const data::CaseReader& reader);

}  // namespace kolsky::calibrate
