// Median by partial sorting: the one median of the core (robust line fits, the MAD window
// variance, the profile despiker) and of the survey statistics.
#pragma once

#include <algorithm>
#include <cstddef>

namespace roughscan::core {

// Median of v[0 .. n) (reorders v); the mean of the two middle values for an even n; n >= 1.
inline double MedianInPlace(double* v, std::size_t n) {
  const std::size_t h = n / 2;
  std::nth_element(v, v + h, v + n);
  const double upper = v[h];
  if (n % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v, v + h));
}

}  // namespace roughscan::core
