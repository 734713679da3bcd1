#pragma once
// The synthetic shot of the strength and shear twins through CDEM (cdem_strength_test.cc,
// cdem_shear_twin_test.cc, the calibrate benchmark): the model of a coarse disc with breaking
// on, and noisy measurements of a truth run (the samplers also serve cdem_twin_test.cc).
#include <random>

#include "kolsky/calibrate/calibrator.h"
#include "kolsky/calibrate/cdem_forward_model.h"

namespace kolsky::calibrate::testing {

// The model on the scene's mesh, breaking on, one fixed time step (0.9 of the stable one) for
// every run, so that runs differ only by their parameters.
inline CdemForwardModel breaking_disc_model(const data::Scenario& scene) {
  CdemOptions copt;
  copt.fracture = true;
  CdemForwardModel probe(scene, copt);
  copt.time_step_s = 0.9 * probe.stable_time_step_s({});
  return CdemForwardModel(scene, probe.mesh(), copt);
}

// A face wave of a truth run every 0.5 us over [t_start, t_end] with white noise, compared over
// [0, t_end]; its noise level estimated from the pre-pulse baseline as a lab would.
template <typename Noise>
GaugeSeries noisy_face_wave(const SimulatedShot& truth, GaugeChannel c, double t_start,
                            double t_end, Noise& noise, std::mt19937& rng) {
  GaugeSeries g;
  g.name = channel_name(c);
  g.channel = c;
  for (double t = t_start; t <= t_end; t += 0.5e-6) {
    g.time_s.push_back(t);
    g.value.push_back(truth.gauge(c, t) + noise(rng));
  }
  g.window_start_s = 0.0;
  g.window_end_s = t_end;
  g.noise_sd = baseline_noise_sd(g.time_s, g.value, 0.0);
  return g;
}

// Fills the first `frames` camera frames of `d` (its points x_px, y_px set) with the truth run's
// displacements plus white noise (u then v at each point, frame by frame), and estimates the
// noise level from the field.
template <typename Noise>
void sample_dic_frames(const data::Scenario& scene, const SimulatedShot& truth, int frames,
                       Noise& noise, std::mt19937& rng, DicSeries* d) {
  const int points = static_cast<int>(d->x_px.size());
  d->u_px.resize(frames, points);
  d->v_px.resize(frames, points);
  d->valid.setOnes(frames, points);
  for (int f = 0; f < frames; ++f) {
    d->frame_time_s.push_back(scene.camera.frame_time_s(f));
    for (int q = 0; q < points; ++q) {
      double ux = 0.0, uy = 0.0;
      truth.displacement((d->x_px[q] - d->centre_px.x) * d->pixel_size_m,
                         -(d->y_px[q] - d->centre_px.y) * d->pixel_size_m, d->frame_time_s[f], &ux,
                         &uy);
      d->u_px(f, q) = ux / d->pixel_size_m + noise(rng);
      d->v_px(f, q) = -uy / d->pixel_size_m + noise(rng);
    }
  }
  d->noise_sd_px = dic_noise_sd_px(*d);
}

// Noisy reflected and transmitted face waves (every 0.5 us from -30 us, window [0, t_end],
// white noise of gauge_noise strain) and DIC on a 3 mm grid inside r = 12 mm every 2 us to t_end
// (white noise of dic_noise_px), of a truth run; noise levels estimated from the records as a
// lab would.
inline Measurements disc_twin_data(const data::Scenario& scene, const SimulatedShot& truth,
                                   unsigned seed, double t_end, double gauge_noise,
                                   double dic_noise_px) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauge_error(0.0, gauge_noise), dic_error(0.0, dic_noise_px);
  Measurements data;
  for (GaugeChannel c : {GaugeChannel::reflected, GaugeChannel::transmitted}) {
    data.gauges.push_back(noisy_face_wave(truth, c, -30e-6, t_end, gauge_error, rng));
  }
  DicSeries d;
  d.centre_px = scene.camera.specimen_centre_px;
  d.pixel_size_m = scene.camera.pixel_size_m;
  for (double x = -12e-3; x <= 12.1e-3; x += 3e-3) {
    for (double y = -12e-3; y <= 12.1e-3; y += 3e-3) {
      if (x * x + y * y > 12e-3 * 12e-3) continue;
      d.x_px.push_back(d.centre_px.x + x / d.pixel_size_m);
      d.y_px.push_back(d.centre_px.y - y / d.pixel_size_m);
    }
  }
  sample_dic_frames(scene, truth, static_cast<int>(t_end / 2e-6) + 1, dic_error, rng, &d);
  data.dic.push_back(d);
  return data;
}

}  // namespace kolsky::calibrate::testing
