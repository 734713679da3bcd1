#pragma once
// The cracks `kolsky dic` measures over a sequence (issue 22, point 3): followed from frame to
// frame (dic::CrackTracker), written under /dic/cracks of the case file (docs/case-file.md), to
// cracks.csv and crack_tracks.csv beside the frame CSVs, and drawn in the frame PNGs.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/data/settings.h"
#include "kolsky/dic/cracks.h"

namespace kolsky::pipelines {

class DicCrackRecord {
 public:
  // `camera`, when known (the case file's scenario), places the paths in specimen metres.
  DicCrackRecord(const dic::Grid& grid, int subset_radius_px, const dic::CrackOptions& options,
                 std::optional<data::Camera> camera);
  void add(int frame, double time_s, const std::vector<dic::CrackPath>& paths);
  // The /dic/cracks subgroup of `dic`.
  void write(data::GroupWriter& dic) const;
  // cracks.csv (one row per path vertex per frame) and crack_tracks.csv (one row per crack).
  void write_csv(const std::filesystem::path& directory) const;
  // The paths of `frame` as polylines over `picture` (BGR, reference image coordinates).
  void draw(cv::Mat& picture, int frame) const;
  const std::vector<dic::CrackTrack>& tracks() const { return tracker_.tracks(); }
  // One line for the command's output.
  std::string summary() const;

 private:
  std::optional<data::Camera> camera_;
  dic::CrackTracker tracker_;
};

}  // namespace kolsky::pipelines
