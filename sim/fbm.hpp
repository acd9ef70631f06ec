// Fractional Brownian surfaces by spectral synthesis: filtered white noise whose 2-D power
// spectral density is a von Karman-type spectrum
//   P(f) = C (1 + (f xi)^2)^-(H+1),   C = rms^2 xi^2 H / pi,
// i.e. P ~ f^-(2H+2) (self-affine with Hurst exponent H) at scales below the correlation
// length xi and flat above it. C makes the integral of P over the plane equal rms^2, so
// `rms_m` is the RMS height of the unbounded field; a terrain much larger than xi shows
// that RMS, a smaller one less (its longest waves are missing).
#pragma once

#include <cstdint>
#include <vector>

namespace roughscan::sim {

struct FbmSpec {
  int nx = 0;             // samples along x
  int ny = 0;             // samples along y
  double cell_m = 0.001;  // sample spacing
  double hurst = 0.7;     // H in (0, 1]
  double rms_m = 0.005;   // RMS height of the unbounded field
  double correlation_length_m = 0.5;
};

// Row-major field (index j * nx + i, i along x) with zero mean. Deterministic in `seed`.
// Throws std::invalid_argument naming the bad field.
std::vector<float> SynthesizeFbm(const FbmSpec& spec, std::uint64_t seed);

// Expected variance of the field sampled on a periodic nx x ny grid (the discrete sum of
// P(f) over the grid's frequencies, DC excluded); the synthesis matches it on average.
double ExpectedFbmVariance(const FbmSpec& spec);

}  // namespace roughscan::sim
