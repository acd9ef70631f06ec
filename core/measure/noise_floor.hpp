// The height noise of a measured profile, the noise floor it puts under every scale of the
// multiscale variance, the noise-corrected roughness and its confidence interval
// (docs/roughness.md, "Noise floor, corrected sigma and error bars").
//
// Noise model: each measured height is z_j = h(x_j) + e_j with e_j zero mean, variance s^2.
// If the e_j were independent (white), then for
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
// Neighbouring rows' errors are in fact correlated; the multi-lag floor below adds the
// correlation's term to the white-noise one.
#pragma once

#include <array>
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

// ---- The multi-lag floor (docs/roughness.md, "The multi-lag floor") ----
//
// The heights of neighbouring rows err together (autocovariance c_k = s^2 rho_k, rho_1 about
// 0.3-0.4 in the simulator, gone by lag 4), which the three-point residual partly cancels: it
// reads c_0 - 4/3 c_1 + 1/3 c_2, not c_0. For correlated noise the floor of a window of n
// samples is (least squares, E[RSS] = tr((I - P) Sigma), uniform spacing)
//   F(n) = (c_0 (n - 2) + sum_{k>=1} c_k tau_k(n)) / n,
//   tau_k(n) = -2 ((n - k) / n + S_k / S_xx),  S_k = sum_i u_i u_{i+k},  u_i = i - (n - 1) / 2,
// whose first term is the definition's white-noise term s^2 (n - 2) / n. The c_k come from
// the mean squares Q(L) of the normalised lag-L chord residuals
//   d_j(L) = (z_j - a z_{j-L} - b z_{j+L}) / sqrt(1 + a^2 + b^2)   (a, b from x as above),
//   Q(L) = c_0 - 4/3 c_L + 1/3 c_{2L} + A L^3,
// with c_k = 0 beyond kNoiseCorrelationLags and A L^3 the surface: a relief that is smooth
// at the sample spacing but for kinks (bilinear cells) adds A L^3 to every chord. Least
// squares over L = 1..kFitLags gives c_0..c_3 and A; the model is then checked at lag
// kChordLags, which it was not fitted on. A fine rough surface (fBm at the sample spacing)
// grows slower than L^3 and fails the check (its curvature cannot be told from the noise's
// correlation): there the floor stays the three-point one, s^2 (n - 2) / n.
inline constexpr int kChordLags = 8;               // chord lags summed, 1..8
inline constexpr int kFitLags = 6;                 // fitted on 1..6
inline constexpr int kNoiseCorrelationLags = 3;    // c_k = 0 beyond lag 3
inline constexpr double kCheckFullWeight = 0.075;  // |misfit at lag 8| up to which the fit counts
inline constexpr double kCheckNoWeight = 0.125;    // and from which it does not (linear between)
// Fewer chords at some lag: no fit (the three-point floor). The misfit at lag 8 scatters by
// about 0.075 over one frame's 240 chords (development seeds), so 2000 (about 8 frames)
// bring it to about 0.026, well inside the 0.05 between a relief that passes (|misfit| up to
// 0.05) and one that fails (0.16 and more).
inline constexpr double kMinChordsPerLag = 2000;

// Sums of d_j(L)^2 and their counts per lag L = 1..kChordLags (index L - 1), over any number of
// profiles (a run pools its frames).
struct ChordSums {
  std::array<double, kChordLags> sum_sq_m2{};
  std::array<double, kChordLags> count{};
};

// Adds one profile's chord residuals (consecutive finite samples j - L, j, j + L, x strictly
// ordered through them) to `sums`.
void AddChordResiduals(std::span<const double> x_m, std::span<const double> z_m, ChordSums& sums);

// The chain's pool measures the sensor's correlation, so a frame of false stripe centres must
// not enter it: one such frame (outdoor.yaml's frame 7, three-point noise 0.98 mm against
// 0.13 mm) outweighs the chain's other chords, and its chords, which jump across gaps, make
// the fit pass its check with a floor five times the three-point one (docs/roughness.md,
// "Pooling the frames"). A frame whose mean square chord at some lag exceeds
// kChordOutlierFactor times the pool's (once the pool has kMinChordsForOutlierTest chords at
// every lag) is left out of the pool. On the development runs a frame reaches at most 4.0
// times the pool's (rough paper seed 11; 2.3 on the coarse relief), outdoor's frame 7 395.
inline constexpr double kChordOutlierFactor = 10.0;
inline constexpr double kMinChordsForOutlierTest = 400;

// Adds a frame's chord sums to the chain's pool unless they are an outlier of it (above);
// returns whether they were added.
bool PoolFrameChords(const ChordSums& frame, ChordSums& pool);

// The fitted floor model, in units of Q(1) (the three-point s^2 of the pooled profiles).
struct FloorModel {
  double weight = 0.0;  // 1: the multi-lag floor; 0: the three-point floor s^2 (n - 2) / n
  double misfit = std::numeric_limits<double>::quiet_NaN();    // (Q(8) - model(8)) / Q(8)
  std::array<double, kNoiseCorrelationLags + 1> covariance{};  // c_0..c_3 / Q(1)
  double curvature = 0.0;                                      // A / Q(1)
  // F(n) / s^2 for a profile whose three-point estimate is s^2: weight times the fitted floor
  // plus (1 - weight) (n - 2) / n. NaN for n < 3.
  double FloorFactor(int samples) const;
};

// Least-squares fit of the model above to pooled chord sums, with its check at lag 8.
// Weight 0 (the three-point floor) without kMinChordsPerLag chords at every lag or with a
// fitted c_0 <= 0.
FloorModel FitFloorModel(const ChordSums& sums);

// The floor of a window of n samples from the three-point s^2 and a fitted model:
// s^2 FloorFactor(n) (NaN for n < 3 or a non-finite s^2).
double NoiseFloorVariance(double noise_variance_m2, int samples, const FloorModel& model);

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
  int frames = 0;  // frames that measured the scale (std_m's mean is over all of them)
  // Of those, frames left out of the corrected value, its floor and its interval as gross
  // outliers of the run (kOutlierFrameRobustSigmas below).
  int rejected_frames = 0;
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

// Outlier frames of the corrected value (docs/roughness.md, "Pooling the frames"). A frame
// whose variance at a scale is far above its neighbours' is a measurement error, not ground:
// one false stripe centre (a lone bright pixel about 100 px off the line, which nothing
// competes with, so its confidence is 1) 60-80 mm off the ground inside a short window adds
// about d^2 / n to that window's variance, and one such frame in 100 lifts the run's 20 mm
// std 1.3-1.9 times. Ground does not do this: its roughness changes over many frames (the
// stripe moves 10 mm a frame), a false centre lives in one. So the rule is a Hampel
// identifier in time (as processing.despike is along the rows), on y_f = ln v_f (the frames'
// variances are skewed) over the frames with v_f > 0, per scale:
//   b_f, a_f = medians of y over the kOutlierFrameNeighbours frames before, after f;
//   r_f = y_f - median of those 2 K frames;   sigma = 1.4826 MAD(r)   (the frame-to-frame
//   scatter, blind to a change of ground);
//   f is left out when min(y_f - b_f, y_f - a_f) > kOutlierFrameRobustSigmas * sigma,
// each side counted only with at least kOutlierFrameMinSide frames. It is one-sided (a false
// centre only adds variance), needs the frame above both sides, so a step in the ground
// (the first frames on rougher ground) is never left out, and is off under
// kMinFramesForRejection frames or for sigma = 0. On the development runs (coarse relief
// seeds 11-13 and 51-56, the quickstart and the three classes, seeds 11-12) the largest
// excess of a frame without a false centre is 4.9 sigma (seed 51, 180 mm) and the smallest of
// the one frame with one (seed 54) 8.3 sigma (50 mm; 13.6 to 26.6 at 10-30 mm); 7 lies
// between. A run without such a frame keeps every frame, and its corrected value is the
// plain mean. The running average's windows (20 frames) are too few for the MAD: they are
// not filtered.
inline constexpr double kOutlierFrameRobustSigmas = 7.0;
inline constexpr int kOutlierFrameNeighbours = 5;
inline constexpr int kOutlierFrameMinSide = 3;
inline constexpr int kMinFramesForRejection = 40;

// Summarises frames f = 0 .. frames-1 (chronological) of per-scale variances v_f and noise
// floors F_f (both row-major frames x scales; NaN: the frame did not measure that scale,
// skipped; a NaN floor counts as 0 for the correction). Per scale the uncorrected (the
// paper's) value is the mean of v_f over all frames; the corrected value and the floor are
// the means of v_f - F_f and F_f over the frames that are not outliers (above); the 95 % interval
// is from batch means: the kept frames are cut into B = min(kMaxBatches, frames) runs of
// consecutive frames, the standard error of the mean is sd(batch means) / sqrt(B) and the interval
// mean ± t_{0.975, B-1} se, on the variance, then square-rooted (a lower end below 0 becomes 0);
// the corrected variance's half width also holds the floor's systematic part, sqrt(h^2 +
// (kFloorRelativeUncertainty F)^2). Consecutive batches make the interval honest when neighbouring
// frames see correlated ground (a bootstrap over single frames would assume them independent).
// Throws std::invalid_argument when the sizes differ.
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
  FloorModel floor_model;
  std::vector<ScaleRoughness> scales;
  // Each of the kProfileBlocks blocks' uncorrected variance per scale (block b, scale s), as
  // the interval takes them; NaN where the block gives none (a scale wider than half a block).
  std::vector<std::vector<double>> block_variance_m2;
};

// Summarises one profile with `kernel` (its scales and detrender). The values are the whole
// profile's (floor s^2 FloorFactor(n) per scale, the model fitted on the whole profile); the
// interval comes from cutting the samples into kProfileBlocks consecutive blocks, each taken like a
// frame (its windows, its own spacing and noise, as the block computed alone gives them), whose
// batch-means half width (as in SummariseRoughness) is put around the whole profile's variance,
// corrected and uncorrected. A scale wider than half a block gets no interval (NaN ends;
// upper_bound then from the corrected value alone). `frames` holds the whole profile's windows. The
// blocks' sums come from the same kernel pass as the whole profile's.
ProfileSummary SummariseProfile(MultiscaleVariance& kernel, std::span<const double> x_m,
                                std::span<const double> z_m);

// Two-sided 95 % Student t quantile t_{0.975, dof} (dof >= 1; 1.96 beyond the table).
double StudentT975(int dof);

}  // namespace roughscan::core
