// The height noise of a measured profile, the noise floor it puts under every scale of the
// multiscale variance, the noise-corrected roughness and its confidence interval
// (docs/roughness.md, "Noise floor, corrected sigma and error bars").
//
// Noise model: each measured height is z_j = h(x_j) + e_j with e_j independent, zero mean,
// variance s^2 (the stripe centre of one image row does not depend on the next row's). For
// least squares over a window of m valid samples E[RSS] = s^2 (m - 2) exactly, whatever the
// x_j, so the §5 window variance RSS / m gains s^2 (m - 2) / m on average: the scale's
// noise floor is F(n) = s^2 (n - 2) / n, and the noise-corrected variance is V - F.
//
// s^2 is measured on the profile itself from its three-point residuals: the middle sample
// of three consecutive valid samples against the chord of the outer two,
//   d_j = z_j - (a z_{j-1} + b z_{j+1}),  a = (x_{j+1} - x_j) / (x_{j+1} - x_{j-1}), b = 1 - a,
// which is exactly zero on any straight piece of surface and has variance s^2 (1 + a^2 + b^2)
// on the noise, so e_j = d_j / sqrt(1 + a^2 + b^2) has variance s^2. The surface only enters
// through its curvature over two sample spacings (about 2 mm at the default head).
#pragma once

#include <limits>
#include <span>
#include <vector>

#include "core/base/choice.hpp"
#include "core/measure/multiscale_variance.hpp"

namespace roughscan::core {

// processing.noise_correction: which sigma is the headline: the noise-corrected one
// ("subtract") or the paper's uncorrected one ("off").
enum class NoiseCorrection { kSubtract, kOff };
inline constexpr ChoiceTable<NoiseCorrection, 2> kNoiseCorrectionNames{
    {{NoiseCorrection::kSubtract, "subtract"}, {NoiseCorrection::kOff, "off"}}};
constexpr const auto& ChoiceNames(NoiseCorrection) { return kNoiseCorrectionNames; }

// The per-sample height noise of one profile from its three-point residuals e_j (above).
struct HeightNoise {
  double variance_m2 = std::numeric_limits<double>::quiet_NaN();      // mean of e_j^2
  double mad_variance_m2 = std::numeric_limits<double>::quiet_NaN();  // (1.4826 MAD(e))^2
  int triples = 0;  // residuals used (three consecutive finite samples, x strictly ordered)
};

// Estimates s^2 of one profile (x, z as MultiscaleVariance::Compute takes them; NaN marks a
// missing sample, which breaks the triples through it). `scratch` holds the residuals (for
// the MAD); reused, no allocation once warmed. NaN with fewer than 2 triples.
HeightNoise EstimateHeightNoise(std::span<const double> x_m, std::span<const double> z_m,
                                std::vector<double>& scratch);

// The white-noise term of docs/design.md §5 for a window of n samples: s^2 (n - 2) / n
// (NaN for n < 3 or a non-finite s^2).
double NoiseFloorVariance(double noise_variance_m2, int samples);

// One scale of a run (or of any set of frames): everything a report or a classifier needs.
// All stds in metres; NaN where undefined.
struct ScaleRoughness {
  double scale_m = std::numeric_limits<double>::quiet_NaN();
  double std_m = std::numeric_limits<double>::quiet_NaN();              // sqrt(mean v_f), paper
  double noise_floor_std_m = std::numeric_limits<double>::quiet_NaN();  // sqrt(mean F_f)
  // sqrt(mean (v_f - F_f)); when upper_bound, the 95 % upper bound sqrt(ci_high) instead.
  double corrected_std_m = std::numeric_limits<double>::quiet_NaN();
  double std_ci_low_m = std::numeric_limits<double>::quiet_NaN();  // 95 % interval of std_m
  double std_ci_high_m = std::numeric_limits<double>::quiet_NaN();
  double corrected_ci_low_m = std::numeric_limits<double>::quiet_NaN();  // of corrected_std_m
  double corrected_ci_high_m = std::numeric_limits<double>::quiet_NaN();
  // The signal is not resolved above the noise floor: the corrected variance's 95 % interval
  // reaches zero (or, with too few frames for an interval, its mean is <= 0).
  bool upper_bound = false;
  int frames = 0;   // frames averaged
  int batches = 0;  // batches of consecutive frames behind the interval (0: no interval)

  // The headline value under a correction setting, and its interval.
  double Sigma(NoiseCorrection c) const {
    return c == NoiseCorrection::kSubtract ? corrected_std_m : std_m;
  }
  double CiLow(NoiseCorrection c) const {
    return c == NoiseCorrection::kSubtract ? corrected_ci_low_m : std_ci_low_m;
  }
  double CiHigh(NoiseCorrection c) const {
    return c == NoiseCorrection::kSubtract ? corrected_ci_high_m : std_ci_high_m;
  }
};

// Systematic uncertainty of the floor, as a fraction of the floor variance, added in
// quadrature to the corrected variance's 95 % half width. The three-point estimator reads
// the noise variance 23-25 % low on coarse relief (adjacent rows' height errors are
// positively correlated, which the chord residual partly cancels) and 31 % high on the
// quickstart's fine fBm (its curvature over 2 mm enters), against the noise the truth
// implies at 20-50 mm (docs/roughness.md; development seeds 11, 12 and quickstart seed 1).
inline constexpr double kFloorRelativeUncertainty = 0.3;

// Most batches of consecutive frames the interval is built from (batch means).
inline constexpr int kMaxBatches = 10;

// Summarises frames f = 0 .. frames-1 (chronological) of per-scale variances v_f and noise
// floors F_f (both row-major frames x scales; NaN: the frame did not measure that scale,
// skipped; a NaN floor counts as 0 for the correction). Per scale the run value is the mean
// over frames; the 95 % interval is from batch means: the kept frames are cut into
// B = min(kMaxBatches, frames) runs of consecutive frames, the standard error of the mean
// is sd(batch means) / sqrt(B) and the interval mean ± t_{0.975, B-1} se, on the variance,
// then square-rooted (a lower end below 0 becomes 0); the corrected variance's half width
// also holds the floor's systematic part, sqrt(h^2 + (kFloorRelativeUncertainty F)^2). Consecutive
// batches make the interval honest when neighbouring frames see correlated ground (a bootstrap over
// single frames would assume them independent). Throws std::invalid_argument when the sizes differ.
std::vector<ScaleRoughness> SummariseRoughness(std::span<const double> scales_m,
                                               std::span<const double> variance_m2,
                                               std::span<const double> floor_variance_m2,
                                               int frames);

// Blocks a single profile is cut into for its interval (SummariseProfile).
inline constexpr int kProfileBlocks = 10;

// EstimateHeightNoise without the MAD (mad_variance_m2 NaN), plus each part's own estimate
// over the triples wholly inside it (what EstimateHeightNoise on that part alone gives), for
// `parts` as MultiscaleVariance::Compute takes them: one pass, no allocation per sample.
HeightNoise EstimateHeightNoiseByParts(std::span<const double> x_m, std::span<const double> z_m,
                                       std::span<const std::size_t> parts,
                                       std::vector<HeightNoise>& part_noise);

// One profile on its own (roughscan analyze): the kernel's result on the whole profile, its
// height noise (no MAD) and per scale the values and intervals.
struct ProfileSummary {
  MultiscaleResult multiscale;
  HeightNoise noise;
  std::vector<ScaleRoughness> scales;
};

// Summarises one profile with `kernel` (its scales and detrender). The values are the whole
// profile's (floor s^2 (n - 2) / n per scale); the interval comes from cutting the samples
// into kProfileBlocks consecutive blocks, each taken like a frame (its windows, its own
// spacing and noise, as the block computed alone gives them), whose batch-means half width
// (as in SummariseRoughness) is put around the whole profile's variance, corrected and
// uncorrected. A scale wider than half a block gets no interval (NaN ends; upper_bound then
// from the corrected value alone). `frames` holds the whole profile's windows. The blocks'
// sums come from the same kernel pass as the whole profile's.
ProfileSummary SummariseProfile(MultiscaleVariance& kernel, std::span<const double> x_m,
                                std::span<const double> z_m);

// Two-sided 95 % Student t quantile t_{0.975, dof} (dof >= 1; 1.96 beyond the table).
double StudentT975(int dof);

}  // namespace roughscan::core
