#include "core/measure/profile_despiker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/base/median.hpp"

namespace roughscan::core {

int DespikeProfile(std::span<double> height_m, const DespikeOptions& options,
                   std::vector<double>& scratch) {
  if (options.half_width_rows < 1)
    throw std::invalid_argument("despike: half_width_rows must be >= 1, got " +
                                std::to_string(options.half_width_rows));
  if (!(options.threshold > 0))
    throw std::invalid_argument("despike: threshold must be > 0, got " +
                                std::to_string(options.threshold));
  if (!(options.floor_m >= 0))
    throw std::invalid_argument("despike: floor_m must be >= 0, got " +
                                std::to_string(options.floor_m));
  const int n = static_cast<int>(height_m.size());
  const int k = options.half_width_rows;
  // scratch = [the heights as measured | neighbourhood | absolute deviations].
  scratch.resize(static_cast<std::size_t>(n) + 4 * static_cast<std::size_t>(k));
  double* original = scratch.data();
  double* neighbours = original + n;
  double* deviations = neighbours + 2 * k;
  std::copy(height_m.begin(), height_m.end(), original);

  int replaced = 0;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(original[i])) continue;
    // The finite neighbours (row i itself excluded).
    int m = 0;
    for (int j = std::max(0, i - k); j <= std::min(n - 1, i + k); ++j)
      if (j != i && std::isfinite(original[j])) neighbours[m++] = original[j];
    if (m < k) continue;
    // Median and MAD of the neighbourhood.
    const double median = MedianInPlace(neighbours, static_cast<std::size_t>(m));
    for (int j = 0; j < m; ++j) deviations[j] = std::abs(neighbours[j] - median);
    const double sigma = 1.4826 * MedianInPlace(deviations, static_cast<std::size_t>(m));
    if (std::abs(original[i] - median) > options.threshold * std::max(sigma, options.floor_m)) {
      height_m[i] = median;
      ++replaced;
    }
  }
  return replaced;
}

}  // namespace roughscan::core
