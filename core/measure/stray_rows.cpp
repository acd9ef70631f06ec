#include "core/measure/stray_rows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roughscan::core {

int DropStrayRows(int max_gap_rows, double max_step_px, std::span<double> col_px,
                  std::span<float> confidence, std::span<double> scratch) {
  const int n = static_cast<int>(col_px.size());
  // Decided on the centres as extracted (a copy), so that a dropped row does not change
  // its neighbours' test.
  std::copy(col_px.begin(), col_px.end(), scratch.begin());
  int dropped = 0;
  for (int i = 0; i < n; ++i) {
    const double c = scratch[i];
    if (!std::isfinite(c)) continue;
    // The nearest centre on each side within max_gap_rows decides for that side.
    bool agrees = false;
    for (int dir = -1; dir <= 1 && !agrees; dir += 2)
      for (int g = 1; g <= max_gap_rows; ++g) {
        const int j = i + dir * g;
        if (j < 0 || j >= n) break;
        if (!std::isfinite(scratch[j])) continue;
        agrees = std::abs(scratch[j] - c) <= max_step_px * g;
        break;
      }
    if (!agrees) {
      col_px[i] = std::numeric_limits<double>::quiet_NaN();
      confidence[i] = 0.0f;
      ++dropped;
    }
  }
  return dropped;
}

}  // namespace roughscan::core
