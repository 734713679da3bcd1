#include "dic_flags.h"

#include <cmath>
#include <sstream>

#include "kolsky/data/error.h"

namespace kolsky::pipelines {

void check_frame_rate(double frame_rate_Hz) {
  if (!(std::isfinite(frame_rate_Hz) && frame_rate_Hz > 0.0)) {
    std::ostringstream v;
    v << frame_rate_Hz;
    throw data::InputError("", 0, "--frame-rate-Hz",
                           "must be a positive frame rate (got " + v.str() + ")");
  }
}

void check_dic_request(const DicRequest& r) {
  for (std::size_t i = 0; i + 1 < r.seed_px.size(); i += 2) {
    const int x = r.seed_px[i], y = r.seed_px[i + 1];
    if (x < 0 || y < 0 || x >= r.width_px || y >= r.height_px) {
      throw data::InputError("", 0, "--seed",
                             "seed (" + std::to_string(x) + ", " + std::to_string(y) +
                                 ") px lies outside the " + std::to_string(r.width_px) + " x " +
                                 std::to_string(r.height_px) + " px reference image");
    }
  }
  for (int p : r.png_frames) {
    if (p < 1 || static_cast<std::size_t>(p) > r.frames) {
      throw data::InputError("", 0, "--png-frames",
                             "frame " + std::to_string(p) +
                                 " is not in the sequence (frames 1 to " +
                                 std::to_string(r.frames) + ")");
    }
  }
  for (std::size_t k = 0; k < r.times_s.size(); ++k) {
    if (!std::isfinite(r.times_s[k])) {
      throw data::InputError("", 0, r.times_source,
                             "time " + std::to_string(k + 1) + " is not a finite number");
    }
    // The first frame may be the reference again (a sequence given whole, reference
    // included), at the reference's time; after it, times increase strictly.
    const bool reference_again = k == 1 && r.times_s[1] == r.times_s[0];
    if (k > 0 && !reference_again && !(r.times_s[k] > r.times_s[k - 1])) {
      std::ostringstream m;
      m << "frame times must increase: time " << k + 1 << " (" << r.times_s[k]
        << " s) is not after time " << k << " (" << r.times_s[k - 1] << " s)";
      throw data::InputError("", 0, r.times_source, m.str());
    }
  }
}

}  // namespace kolsky::pipelines
