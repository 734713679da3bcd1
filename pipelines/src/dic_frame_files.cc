#include "dic_frame_files.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"

namespace kolsky::pipelines::detail {

std::string frame_name(int f) {
  std::ostringstream s;
  s << std::setw(4) << std::setfill('0') << f;
  return s.str();
}

void write_png(const std::filesystem::path& path, const cv::Mat& frame, const dic::Grid& grid,
               const dic::FrameOutput& out, const DicCrackRecord& cracks) {
  cv::Mat grey8;
  double lo = 0, hi = 0;
  cv::minMaxLoc(frame, &lo, &hi);
  frame.convertTo(grey8, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0,
                  hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  cv::Mat field(grid.ny, grid.nx, CV_32F, cv::Scalar(0)),
      mask(grid.ny, grid.nx, CV_8U, cv::Scalar(0));
  double fmin = 1e300, fmax = -1e300;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (!out.point[k]) continue;
    const double m = std::hypot(out.point[k]->u, out.point[k]->v);
    field.at<float>(grid.lattice_j[k], grid.lattice_i[k]) = static_cast<float>(m);
    mask.at<unsigned char>(grid.lattice_j[k], grid.lattice_i[k]) = 255;
    fmin = std::min(fmin, m);
    fmax = std::max(fmax, m);
  }
  cv::Mat picture;
  cv::cvtColor(grey8, picture, cv::COLOR_GRAY2BGR);
  if (fmax >= fmin) {
    const int levels = 12;
    const double span = fmax > fmin ? fmax - fmin : 1.0;
    const cv::Size size((grid.nx - 1) * grid.spacing_px + 1, (grid.ny - 1) * grid.spacing_px + 1);
    cv::Mat big, big_mask;
    cv::resize(field, big, size, 0, 0, cv::INTER_LINEAR);
    cv::resize(mask, big_mask, size, 0, 0, cv::INTER_NEAREST);
    cv::Mat level(size, CV_8U);
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c) {
        const int l = std::clamp(static_cast<int>((big.at<float>(r, c) - fmin) / span * levels), 0,
                                 levels - 1);
        level.at<unsigned char>(r, c) = static_cast<unsigned char>(l * 255 / (levels - 1));
      }
    cv::Mat colour;
    cv::applyColorMap(level, colour, cv::COLORMAP_JET);
    for (int r = 0; r < std::min(size.height, picture.rows); ++r)
      for (int c = 0; c < std::min(size.width, picture.cols); ++c) {
        if (!big_mask.at<unsigned char>(r, c)) continue;
        const bool edge = (c + 1 < size.width &&
                           level.at<unsigned char>(r, c + 1) != level.at<unsigned char>(r, c)) ||
                          (r + 1 < size.height &&
                           level.at<unsigned char>(r + 1, c) != level.at<unsigned char>(r, c));
        cv::Vec3b& p = picture.at<cv::Vec3b>(r, c);
        const cv::Vec3b q = colour.at<cv::Vec3b>(r, c);
        for (int ch = 0; ch < 3; ++ch)
          p[ch] = edge ? 0 : static_cast<unsigned char>((p[ch] + q[ch]) / 2);
      }
    std::ostringstream label;
    label << std::setprecision(3) << "|u| px: " << fmin << " (blue) to " << fmax << " (red), "
          << levels << " levels";
    cv::putText(picture, label.str(), cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(255, 255, 255), 2);
  }
  cracks.draw(picture, out.frame);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", picture, png)) {
    throw data::OutputError(path.string() + ": cannot encode the PNG");
  }
  data::write_file_atomically(path, std::string(png.begin(), png.end()));
}

void write_csv(const std::filesystem::path& path, const dic::Grid& grid,
               const dic::FrameOutput& out) {
  std::ostringstream csv;
  csv << "x_px,y_px,u_px,v_px,exx,eyy,exy,cc,valid\n" << std::setprecision(9);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    csv << grid.x_px[k] << ',' << grid.y_px[k] << ',';
    if (out.point[k]) {
      csv << out.point[k]->u << ',' << out.point[k]->v << ',';
      if (out.strains.green_lagrange[k]) {
        const auto& e = *out.strains.green_lagrange[k];
        csv << e.xx << ',' << e.yy << ',' << e.xy << ',';
      } else {
        csv << ",,,";
      }
      csv << out.point[k]->zncc << ",1\n";
    } else {
      csv << ",,,,,,0\n";
    }
  }
  data::write_file_atomically(path, csv.str());
}

}  // namespace kolsky::pipelines::detail
