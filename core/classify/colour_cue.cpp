#include "core/classify/colour_cue.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace roughscan::core {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kMinPixels = 100;

bool Unclipped(const cv::Vec3b& p) {
  return p[0] > 0 && p[1] > 0 && p[2] > 0 && p[0] < 255 && p[1] < 255 && p[2] < 255;
}
}  // namespace

bool MeasureColourCue(const cv::Mat& bgr, int exclude_col_begin, int exclude_col_end,
                      ColourFeatures& out) {
  out.fill(kNaN);
  if (bgr.empty()) return false;
  if (bgr.type() != CV_8UC3)
    throw std::invalid_argument("MeasureColourCue: image must be CV_8UC3, got type " +
                                std::to_string(bgr.type()));
  const auto excluded = [&](int c) { return c >= exclude_col_begin && c < exclude_col_end; };

  // Chromaticity: channel sums over the usable pixels.
  double sum_b = 0, sum_g = 0, sum_r = 0;
  std::int64_t pixels = 0;
  // Texture: |I(r+1,c) - I(r,c)| over vertically adjacent usable pairs.
  double sum_gradient = 0, sum_pair_intensity = 0;
  std::int64_t pairs = 0;
  for (int r = 0; r < bgr.rows; ++r) {
    const auto* row = bgr.ptr<cv::Vec3b>(r);
    const auto* next = r + 1 < bgr.rows ? bgr.ptr<cv::Vec3b>(r + 1) : nullptr;
    for (int c = 0; c < bgr.cols; ++c) {
      if (excluded(c) || !Unclipped(row[c])) continue;
      const cv::Vec3b& p = row[c];
      sum_b += p[0];
      sum_g += p[1];
      sum_r += p[2];
      ++pixels;
      if (next && Unclipped(next[c])) {
        const double i0 = p[0] + p[1] + p[2];
        const double i1 = next[c][0] + next[c][1] + next[c][2];
        sum_gradient += std::abs(i1 - i0);
        sum_pair_intensity += 0.5 * (i0 + i1);
        ++pairs;
      }
    }
  }
  if (pixels < kMinPixels || pairs < kMinPixels) return false;
  const double total = sum_b + sum_g + sum_r;
  out[0] = sum_r / total;
  out[1] = sum_g / total;
  // A perfectly uniform patch has no texture: floor the ratio at 1e-4 (one grey level in
  // 255 over 40 pixels) so the logarithm stays finite.
  out[2] = std::log(std::max(sum_gradient / sum_pair_intensity, 1e-4));
  return true;
}

}  // namespace roughscan::core
