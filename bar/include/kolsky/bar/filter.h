#pragma once
// Zero-phase low-pass filtering of uniformly sampled gauge records.
#include <vector>

namespace kolsky::bar {

// Second-order Butterworth low-pass (bilinear transform, prewarped), run forward and backward
// (zero phase, -6 dB at the cutoff, fourth-order roll-off). Ends are padded by odd reflection.
// Requires 0 < cutoff_Hz < 0.5 / dt_s.
std::vector<double> lowpass_zero_phase(const std::vector<double>& x, double dt_s, double cutoff_Hz);

}  // namespace kolsky::bar
