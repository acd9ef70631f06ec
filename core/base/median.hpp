// Median by partial sorting: the one median of the code base (robust line fits, the MAD
// window variance, the profile despiker, the survey statistics, the simulator's sample
// spacing, the stripe verb's row background); and, for 8-bit values that must stay in
// place (an image row), by histogram (the pipeline's line-survival test).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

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

// The lower median of the 8-bit values v[0 .. n) by their histogram, without reordering or
// allocating: the smallest level with at least half of the values at or below it; n >= 1.
inline int LowerMedian8(const std::uint8_t* v, int n) {
  std::array<int, 256> histogram{};
  for (int k = 0; k < n; ++k) ++histogram[v[k]];
  int seen = 0;
  for (int level = 0; level < 256; ++level) {
    seen += histogram[level];
    if (2 * seen >= n) return level;
  }
  return 255;
}

}  // namespace roughscan::core
