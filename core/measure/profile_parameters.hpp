// Standard profile roughness parameters and the scaling exponent of the multiscale
// roughness (docs/roughness.md §"Profile parameters"), for a measured or a true profile.
//
// Profile parameters (ISO 4287 style, on the whole evaluation length, no lambda_c filter):
// the finite samples (x_i, z_i), sorted by x, minus their least-squares line (the mean
// line), give residuals r_i, i = 1..N:
//   Ra  = (1/N) sum |r_i|                 arithmetic mean deviation
//   Rq  = sqrt((1/N) sum r_i^2)           root mean square deviation
//   Rsk = (1/N) sum r_i^3 / Rq^3          skewness (0 for a symmetric profile)
//   Rku = (1/N) sum r_i^4 / Rq^4          kurtosis (3 for a Gaussian profile)
//   Rz  = mean over 5 equal sampling lengths of (max r - min r)   (ISO 4287 Rz, ISO 4288's
//         five sampling lengths)
// On the residuals resampled to a uniform grid (spacing dx = median |x_{i+1} - x_i|,
// linear interpolation, so gaps are bridged by straight lines), M points:
//   autocorrelation rho(k) = [sum_{i<M-k} r_i r_{i+k} / (M-k)] / [sum r_i^2 / M];
//   correlation length = the first lag k dx where rho falls to 0.2 (linear between lags;
//         the threshold of ISO 25178-2 Sal, applied to a profile); NaN when rho stays
//         above 0.2 up to half the profile;
//   PSD  P(f_j) = 2 dx / (M U) |sum_i w_i r_i exp(-2 pi i j i / M)|^2, f_j = j / (M dx),
//         w the Hann window, U = mean w^2 (one-sided, m^2 / (cycles/m));
//   PSD slope = least-squares slope of log P vs log f over j = 2 .. M/4 (a fractal profile
//         of Hurst exponent H has P ~ f^-(2H+1), so H_psd = (-slope - 1) / 2).
//
// Scaling exponent: for a self-affine (fBm) profile of Hurst exponent H the detrended
// window std of docs/design.md §5 grows as sigma(w) ~ w^H, so the least-squares slope of
// log sigma vs log w over the scales estimates H. Its 95 % interval comes from batch means:
// the frames are cut into B consecutive blocks (B = min(10, frames / 2), the blocks absorb
// the correlation of neighbouring frames), each block's mean variance per scale gives a
// slope s_b, and the interval is slope +- t_{0.975, B-1} sd(s_b) / sqrt(B).
#pragma once

#include <limits>
#include <span>
#include <vector>

namespace roughscan::core {

inline constexpr double kProfileNaN = std::numeric_limits<double>::quiet_NaN();

struct ProfileParameters {
  int samples = 0;  // finite samples used (0: too few, every value NaN)
  double ra_m = kProfileNaN;
  double rq_m = kProfileNaN;
  double rsk = kProfileNaN;
  double rku = kProfileNaN;
  double rz_m = kProfileNaN;
  double correlation_length_m = kProfileNaN;
  double psd_slope = kProfileNaN;        // of log P vs log f (dimensionless)
  double psd_f_low_per_m = kProfileNaN;  // the band the slope was fitted over (cycles/m)
  double psd_f_high_per_m = kProfileNaN;
};

// Fewest finite samples for which the parameters are computed.
inline constexpr int kMinProfileParameterSamples = 16;

// The parameters of one profile (x in profile order, NaN marks a missing sample in x or z).
// Fewer than kMinProfileParameterSamples finite samples, or no spread in x: samples = 0 and
// every value NaN. Throws std::invalid_argument when the lengths differ.
ProfileParameters ComputeProfileParameters(std::span<const double> x_m,
                                           std::span<const double> z_m);

// Least-squares slope of log y vs log x over the points where both are finite and > 0;
// NaN with fewer than two such points.
double LogLogSlope(std::span<const double> x, std::span<const double> y);

struct ScalingExponent {
  double slope = kProfileNaN;  // of log sigma vs log w over the run-mean variance (NaN: < 2 scales)
  double ci_low = kProfileNaN;  // 95 % interval from batch means (NaN with fewer than 2 blocks)
  double ci_high = kProfileNaN;
  int scales = 0;  // scales with a finite mean variance
  int blocks = 0;  // batch-means blocks
};

// The scaling exponent of per-frame variances `frame_variance_m2[f][k]` (frame f, scale k;
// NaN: none) at `scales_m`: the slope of the run-mean sigma, and its 95 % interval.
ScalingExponent FitScalingExponent(std::span<const double> scales_m,
                                   const std::vector<std::vector<double>>& frame_variance_m2);

// The scaling exponent of one profile: the slope of the whole profile's `variance_m2`, and a
// 95 % interval from its consecutive blocks `block_variance_m2[b][k]` (ProfileSummary's; NaN:
// the block has no variance at scale k): each block's slope s_b over the scales it holds, and
// slope +- t_{0.975, B-1} sd(s_b) / sqrt(B) over the B blocks with a slope (batch means, the
// blocks taken as frames are above). No interval with fewer than 2 such blocks.
ScalingExponent FitProfileScalingExponent(
    std::span<const double> scales_m, const std::vector<double>& variance_m2,
    const std::vector<std::vector<double>>& block_variance_m2);

}  // namespace roughscan::core
