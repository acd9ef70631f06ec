#include "core/classify/colour_cue.hpp"
#include "core/base/math.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace roughscan::core {

namespace {
using core::kNaN;  // core/base/math.hpp
constexpr std::int64_t kMinPixels = 100;

// Which of B, G, R carry light: a channel whose sum over the patch is below
// kDarkChannelFraction of the brightest channel's is dark.
std::array<bool, 3> LitChannels(const cv::Mat& bgr, int exclude_begin, int exclude_end) {
  std::array<double, 3> sum{};
  for (int r = 0; r < bgr.rows; ++r) {
    const auto* row = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < bgr.cols; ++c) {
      if (c >= exclude_begin && c < exclude_end) continue;
      for (int k = 0; k < 3; ++k) sum[k] += row[c][k];
    }
  }
  const double brightest = std::max({sum[0], sum[1], sum[2]});
  std::array<bool, 3> lit{};
  for (int k = 0; k < 3; ++k) lit[k] = brightest > 0 && sum[k] >= kDarkChannelFraction * brightest;
  return lit;
}
}  // namespace

std::optional<std::size_t> ColourFeatureIndex(std::string_view name) {
  for (std::size_t i = 0; i < kColourFeatureNames.size(); ++i)
    if (kColourFeatureNames[i] == name) return i;
  return std::nullopt;
}

bool MeasureColourCue(const cv::Mat& bgr, int exclude_col_begin, int exclude_col_end,
                      ColourFeatures& out) {
  out.fill(kNaN);
  if (bgr.empty()) return false;
  if (bgr.type() != CV_8UC3)
    throw std::invalid_argument("MeasureColourCue: image must be CV_8UC3, got type " +
                                std::to_string(bgr.type()));
  const auto excluded = [&](int c) { return c >= exclude_col_begin && c < exclude_col_end; };
  const std::array<bool, 3> lit = LitChannels(bgr, exclude_col_begin, exclude_col_end);
  const bool colour = lit[0] && lit[1] && lit[2];
  // A pixel is usable when no lit channel sits at 0 or 255; I sums the lit channels.
  const auto usable = [&](const cv::Vec3b& p) {
    for (int k = 0; k < 3; ++k)
      if (lit[k] && (p[k] == 0 || p[k] == 255)) return false;
    return true;
  };
  const auto intensity = [&](const cv::Vec3b& p) {
    return (lit[0] ? p[0] : 0) + (lit[1] ? p[1] : 0) + (lit[2] ? p[2] : 0);
  };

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
      if (excluded(c) || !usable(row[c])) continue;
      const cv::Vec3b& p = row[c];
      sum_b += p[0];
      sum_g += p[1];
      sum_r += p[2];
      ++pixels;
      if (next && usable(next[c])) {
        const double i0 = intensity(p);
        const double i1 = intensity(next[c]);
        sum_gradient += std::abs(i1 - i0);
        sum_pair_intensity += 0.5 * (i0 + i1);
        ++pairs;
      }
    }
  }
  if (pixels < kMinPixels || pairs < kMinPixels || !(sum_pair_intensity > 0)) return false;
  // A perfectly uniform patch has no texture: floor the ratio at 1e-4 (one grey level in
  // 255 over 40 pixels) so the logarithm stays finite.
  out[2] = std::log(std::max(sum_gradient / sum_pair_intensity, 1e-4));
  if (!colour) return true;  // no colour behind the filter: chromaticity not measured
  const double total = sum_b + sum_g + sum_r;
  out[0] = sum_r / total;
  out[1] = sum_g / total;
  out[3] = std::log(sum_r / sum_g);
  out[4] = std::log(sum_b / sum_g);
  return true;
}

}  // namespace roughscan::core
