#include "core/measure/stray_rows.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace roughscan::core {

namespace {

// The root of row i's run (path halving).
int RunRoot(std::span<int> parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

int DropStrayRows(const StrayRowOptions& options, std::span<double> col_px,
                  std::span<float> confidence, std::span<int> scratch) {
  const int n = static_cast<int>(col_px.size());
  std::span<int> parent = scratch.first(n), size = scratch.subspan(n, n);
  // Runs: rows linked when their centres agree within max_step_px per row, up to
  // max_gap_rows apart.
  for (int i = 0; i < n; ++i) parent[i] = i, size[i] = 0;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(col_px[i])) continue;
    for (int j = i + 1; j <= std::min(n - 1, i + options.max_gap_rows); ++j)
      if (std::isfinite(col_px[j]) &&
          std::abs(col_px[j] - col_px[i]) <= options.max_step_px * (j - i)) {
        const int a = RunRoot(parent, i), b = RunRoot(parent, j);
        if (a != b) parent[b] = a;
      }
  }
  // A run's length: its rows, or with a seed confidence only its rows that reach it.
  for (int i = 0; i < n; ++i)
    if (std::isfinite(col_px[i]) && confidence[i] >= options.min_seed_confidence)
      ++size[RunRoot(parent, i)];
  // Rows of runs shorter than min_run_rows dropped, unless they are most of the centres.
  int centres = 0, stray = 0;
  for (int i = 0; i < n; ++i)
    if (std::isfinite(col_px[i])) {
      ++centres;
      if (size[RunRoot(parent, i)] < options.min_run_rows) ++stray;
    }
  if (stray > options.max_stray_fraction * centres) return 0;
  int dropped = 0;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(col_px[i]) || size[RunRoot(parent, i)] >= options.min_run_rows) continue;
    col_px[i] = std::numeric_limits<double>::quiet_NaN();
    confidence[i] = 0.0f;
    ++dropped;
  }
  return dropped;
}

}  // namespace roughscan::core
