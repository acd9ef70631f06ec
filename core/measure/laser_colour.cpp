#include "core/measure/laser_colour.hpp"

#include <algorithm>

namespace roughscan::core {

bool LaserColourMetered(const std::array<bool, 3>& metered_rgb) {
  return metered_rgb[0] && (metered_rgb[1] || metered_rgb[2]);
}

namespace {

// The brightest of the metered channels other than red (BGR order: green 1, blue 0).
int OtherChannels(const cv::Vec3b& bgr_pixel, const std::array<bool, 3>& metered_rgb) {
  int other = 0;
  if (metered_rgb[1]) other = std::max(other, static_cast<int>(bgr_pixel[1]));
  if (metered_rgb[2]) other = std::max(other, static_cast<int>(bgr_pixel[0]));
  return other;
}

}  // namespace

bool LaserRed(const cv::Vec3b& bgr_pixel, const std::array<bool, 3>& metered_rgb) {
  const double red = bgr_pixel[2];
  return red > 0 && red - OtherChannels(bgr_pixel, metered_rgb) >= kLaserRedFraction * red;
}

void LaserColourRow(const cv::Vec3b* row, int cols, const std::array<bool, 3>& metered_rgb,
                    std::vector<double>& signal) {
  signal.resize(static_cast<std::size_t>(std::max(cols, 0)));
  for (int col = 0; col < cols; ++col)
    signal[static_cast<std::size_t>(col)] =
        std::max(0, static_cast<int>(row[col][2]) - OtherChannels(row[col], metered_rgb));
}

}  // namespace roughscan::core
