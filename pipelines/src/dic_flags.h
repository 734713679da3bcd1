#pragma once
// `kolsky dic`: the checks of its flags against the reference image and the sequence, made
// before any frame is correlated. Each throws data::InputError naming the flag and the value.
#include <cstddef>
#include <string>
#include <vector>

namespace kolsky::pipelines {

struct DicRequest {
  int width_px = 0, height_px = 0;  // of the reference image
  std::size_t frames = 0;           // deformed frames in the sequence
  std::vector<int> seed_px;         // x y pairs
  std::vector<int> png_frames;      // 1-based
  std::vector<double> times_s;      // reference first; empty when unknown
  std::string times_source;         // "--frame-times FILE", "--frame-rate-Hz", ...
};

// Seeds inside the image, PNG frame numbers within 1..frames, times finite and increasing.
void check_dic_request(const DicRequest& request);

// --frame-rate-Hz, when given, must be a positive finite number.
void check_frame_rate(double frame_rate_Hz);

}  // namespace kolsky::pipelines
