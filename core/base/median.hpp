// Median by partial sorting: the one median of the code base (robust line fits, the MAD
// window variance, the profile despiker, the survey statistics, the simulator's sample
// spacing, the stripe verb's row background).
#pragma once

#include <algorithm>
#include <cstddef>

namespace roughscan::core {

// The median absolute deviation (MAD) of a normal variable per unit sigma, Phi^-1(3/4), and
// its inverse: sigma = MAD * kMadToSigma = MAD / kMadPerSigma.
inline constexpr double kMadPerSigma = 0.6744897501960817;
inline constexpr double kMadToSigma = 1.482602218505602;

// The upper middle element of v[0 .. n) in sorted order, v[n / 2] after partial sorting
// (reorders v); n >= 1. The median for an odd n; for an even n the larger middle value,
// which is an element of v (a pixel level, a sample spacing).
template <class T>
T UpperMedianInPlace(T* v, std::size_t n) {
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

// Median of v[0 .. n) (reorders v); the mean of the two middle values for an even n; n >= 1.
inline double MedianInPlace(double* v, std::size_t n) {
  const std::size_t h = n / 2;
  std::nth_element(v, v + h, v + n);
  const double upper = v[h];
  if (n % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v, v + h));
}

}  // namespace roughscan::core
