#include "core/measure/line_survival.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/base/median.hpp"

namespace roughscan::core {

int DropCancelledRows(const cv::Mat& current, const cv::Mat& diff, const cv::Rect& window,
                      double min_fraction, int half_width_px, std::span<double> col_px,
                      std::span<float> confidence) {
  int dropped = 0;
  for (int i = 0; i < window.height; ++i) {
    if (!std::isfinite(col_px[i])) continue;
    const std::uint8_t* cur = current.ptr<std::uint8_t>(window.y + i) + window.x;
    const std::uint16_t* d = diff.ptr<std::uint16_t>(i);
    // A_cur: the row's line in the current plane, its brightest value above the row's median.
    const int a_cur = *std::max_element(cur, cur + window.width) - LowerMedian8(cur, window.width);
    // A_diff: what the difference kept at the centre found.
    const int c = static_cast<int>(std::lround(col_px[i])) - window.x;
    const int lo = std::max(c - half_width_px, 0);
    const int hi = std::min(c + half_width_px + 1, window.width);
    int diff_peak = 0;
    for (int k = lo; k < hi; ++k) diff_peak = std::max(diff_peak, static_cast<int>(d[k]));
    if (a_cur > 0 && diff_peak / 256.0 < min_fraction * a_cur) {
      col_px[i] = std::numeric_limits<double>::quiet_NaN();
      confidence[i] = 0.0f;
      ++dropped;
    }
  }
  return dropped;
}

}  // namespace roughscan::core
