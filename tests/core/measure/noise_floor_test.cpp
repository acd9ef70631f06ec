// Noise floor, corrected sigma and intervals (core/measure/noise_floor.hpp) against analytic
// truth: the noise's known variance, the definition's s^2 (n - 2) / n, the noise-free
// profile's own variance, and the nominal coverage of a 95 % interval.
#include "core/measure/noise_floor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/measure/multiscale_variance.hpp"

namespace roughscan::core {
namespace {

// x with jittered spacing around 1 mm (like triangulated rows), strictly increasing.
std::vector<double> JitteredX(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> jitter(0.7e-3, 1.3e-3);
  std::vector<double> x(n);
  double at = 0.0;
  for (int i = 0; i < n; ++i) x[i] = at += jitter(rng);
  return x;
}

TEST(NoiseFloorTest, ThreePointResidualsMeasureTheNoiseAndIgnoreLines) {
  std::mt19937 rng(7);
  const std::vector<double> x = JitteredX(20000, rng);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<double> line(x.size()), noisy(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    line[i] = 0.01 + 0.3 * x[i];
    noisy[i] = line[i] + noise(rng);
  }
  std::vector<double> scratch;
  const HeightNoise clean = EstimateHeightNoise(x, line, scratch);
  EXPECT_LT(clean.variance_m2, 1e-24);
  const HeightNoise measured = EstimateHeightNoise(x, noisy, scratch);
  EXPECT_EQ(measured.triples, 20000 - 2);
  EXPECT_NEAR(measured.variance_m2, 1e-8, 0.04e-8);
  EXPECT_NEAR(measured.mad_variance_m2, 1e-8, 0.06e-8);
  // A missing sample breaks the three triples through it.
  noisy[100] = std::nan("");
  EXPECT_EQ(EstimateHeightNoise(x, noisy, scratch).triples, 20000 - 2 - 3);
}

TEST(NoiseFloorTest, HeightNoiseByPartsIsEachPartAlone) {
  std::mt19937 rng(8);
  const std::vector<double> x = JitteredX(5000, rng);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<double> z(x.size());
  for (double& v : z) v = noise(rng);
  z[1234] = std::nan("");
  const std::vector<std::size_t> parts{0, 700, 2500, 2500, 5000};
  std::vector<HeightNoise> by_part;
  std::vector<double> scratch;
  const HeightNoise whole = EstimateHeightNoiseByParts(x, z, parts, by_part);
  const HeightNoise alone_whole = EstimateHeightNoise(x, z, scratch);
  EXPECT_EQ(whole.variance_m2, alone_whole.variance_m2);
  EXPECT_EQ(whole.triples, alone_whole.triples);
  EXPECT_TRUE(std::isnan(whole.mad_variance_m2));
  ASSERT_EQ(by_part.size(), 4u);
  for (std::size_t p = 0; p < 4; ++p) {
    const auto sx = std::span(x).subspan(parts[p], parts[p + 1] - parts[p]);
    const auto sz = std::span(z).subspan(parts[p], parts[p + 1] - parts[p]);
    const HeightNoise alone = EstimateHeightNoise(sx, sz, scratch);
    EXPECT_EQ(by_part[p].triples, alone.triples) << p;
    if (alone.triples >= 2)
      EXPECT_EQ(by_part[p].variance_m2, alone.variance_m2) << p;
    else
      EXPECT_TRUE(std::isnan(by_part[p].variance_m2)) << p;
  }
}

TEST(NoiseFloorTest, FloorIsTheDefinitionsWhiteNoiseTerm) {
  // Pure white noise: each scale's §5 variance is s^2 (n - 2) / n.
  std::mt19937 rng(11);
  const std::vector<double> x = JitteredX(40000, rng);
  std::normal_distribution<double> noise(0.0, 2e-4);
  std::vector<double> z(x.size());
  for (double& v : z) v = noise(rng);
  const std::vector<double> scales{0.005, 0.02, 0.1};
  MultiscaleVariance kernel(scales, Detrend::kLeastSquares);
  MultiscaleResult result;
  kernel.Compute(x, z, result);
  std::vector<double> scratch;
  const double s2 = EstimateHeightNoise(x, z, scratch).variance_m2;
  for (std::size_t k = 0; k < scales.size(); ++k) {
    const int n = result.samples[k];
    EXPECT_NEAR(NoiseFloorVariance(s2, n), 4e-8 * (n - 2) / n, 0.05 * 4e-8) << scales[k];
    EXPECT_NEAR(result.variance_m2[k], NoiseFloorVariance(s2, n), 0.05 * 4e-8) << scales[k];
  }
  EXPECT_TRUE(std::isnan(NoiseFloorVariance(s2, 2)));
  // No signal: every scale is below the floor, reported as an upper bound.
  const ProfileSummary summary = SummariseProfile(kernel, x, z);
  EXPECT_EQ(summary.noise.variance_m2, s2);  // the same residuals, summed in the same order
  for (const ScaleRoughness& s : summary.scales) {
    EXPECT_TRUE(s.upper_bound) << s.scale_m;
    EXPECT_EQ(s.corrected_ci_low_m, 0.0);
    // The bound: the floor's systematic part sqrt(0.3 F), at most the uncorrected std.
    EXPECT_LT(s.corrected_std_m, 0.7 * s.std_m) << s.scale_m;
  }
}

TEST(NoiseFloorTest, CorrectedSigmaRecoversTheNoiseFreeProfile) {
  // A smooth surface (sum of sines) plus noise as large as its 20 mm roughness.
  std::mt19937 rng(3);
  const std::vector<double> x = JitteredX(50000, rng);
  std::normal_distribution<double> noise(0.0, 1.5e-4);
  std::vector<double> clean(x.size()), noisy(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    clean[i] = 1e-3 * std::sin(2 * M_PI * x[i] / 0.05) + 4e-3 * std::sin(2 * M_PI * x[i] / 0.31);
    noisy[i] = clean[i] + noise(rng);
  }
  const std::vector<double> scales{0.02, 0.05, 0.1};
  MultiscaleVariance kernel(scales, Detrend::kLeastSquares);
  MultiscaleResult truth, measured;
  kernel.Compute(x, clean, truth);
  kernel.Compute(x, noisy, measured);
  const auto r = SummariseProfile(kernel, x, noisy).scales;
  for (std::size_t k = 0; k < scales.size(); ++k) {
    const double true_std = std::sqrt(truth.variance_m2[k]);
    EXPECT_FALSE(r[k].upper_bound);
    // 3 %: the 50 mm sine's curvature grows the chords as L^4, which the floor model's check
    // at lag 8 partly rejects (weight about 0.15), so the floor is a little under the noise's.
    EXPECT_NEAR(r[k].corrected_std_m, true_std, 0.03 * true_std) << scales[k];
    if (k == 0) {
      EXPECT_GT(r[k].std_m, 1.05 * true_std);  // uncorrected: high at 20 mm
    }
    EXPECT_LE(r[k].corrected_ci_low_m, r[k].corrected_std_m);
    EXPECT_GE(r[k].corrected_ci_high_m, r[k].corrected_std_m);
  }
}

TEST(NoiseFloorTest, BatchMeansIntervalCoversTheMeanAtItsNominalRate) {
  // 2000 runs of 40 frames: frame variances iid around a known mean; the interval must
  // cover sqrt(mean) about 95 % of the time.
  std::mt19937 rng(5);
  std::gamma_distribution<double> spread(8.0, 1.0);  // skewed like variances, mean 8
  const int frames = 40, runs = 2000;
  const std::vector<double> scales{0.05};
  int covered = 0;
  for (int run = 0; run < runs; ++run) {
    std::vector<double> v(frames), no_floor(frames, 0.0), floor(frames, 2.0);
    for (double& x : v) x = spread(rng);
    const auto r = SummariseRoughness(scales, v, no_floor, frames);
    ASSERT_EQ(r[0].batches, kMaxBatches);
    covered += r[0].std_ci_low_m <= std::sqrt(8.0) && std::sqrt(8.0) <= r[0].std_ci_high_m;
    // With a floor F the corrected interval is the same one, shifted by F and widened by
    // the floor's systematic part in quadrature.
    const auto c = SummariseRoughness(scales, v, floor, frames);
    const double mean = c[0].std_m * c[0].std_m;
    const double half = 0.5 * (std::pow(r[0].std_ci_high_m, 2) - std::pow(r[0].std_ci_low_m, 2));
    const double widened = std::hypot(half, kFloorRelativeUncertainty * 2.0);
    ASSERT_NEAR(std::pow(c[0].corrected_ci_high_m, 2), mean - 2.0 + widened, 1e-9);
  }
  EXPECT_NEAR(covered / double(runs), 0.95, 0.02);
}

TEST(NoiseFloorTest, SummaryRefusesMismatchedSizesAndSkipsMissingFrames) {
  const std::vector<double> scales{0.01, 0.02};
  const std::vector<double> v{1.0, 2.0, 3.0};
  try {
    SummariseRoughness(scales, v, v, 2);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SummariseRoughness: 2 frames x 2 scales need 4 values, got 3 and 3");
  }
  // Frame 1 did not measure scale 1: that scale averages frames 0 and 2 only.
  const double nan = std::nan("");
  const std::vector<double> var{4.0, 9.0, 4.0, nan, 4.0, 25.0};
  const std::vector<double> floor{1.0, 0.0, 1.0, 0.0, 1.0, 0.0};
  const auto r = SummariseRoughness(scales, var, floor, 3);
  EXPECT_DOUBLE_EQ(r[0].std_m, 2.0);
  EXPECT_DOUBLE_EQ(r[0].noise_floor_std_m, 1.0);
  EXPECT_DOUBLE_EQ(r[0].corrected_std_m, std::sqrt(3.0));
  EXPECT_EQ(r[1].frames, 2);
  EXPECT_DOUBLE_EQ(r[1].std_m, std::sqrt(17.0));
  EXPECT_EQ(r[0].Sigma(NoiseCorrection::kOff), r[0].std_m);
  EXPECT_EQ(r[0].Sigma(NoiseCorrection::kSubtract), r[0].corrected_std_m);
}

// Frames of a run: variances v_f = F + T g_f / 8 with g_f ~ Gamma(8, 1) (skewed like the
// frames' variances, mean 8), so E[v_f - F] = T exactly; floors F.
std::vector<double> GammaFrames(int frames, double true_m2, double floor_m2, std::mt19937& rng) {
  std::gamma_distribution<double> spread(8.0, 1.0);
  std::vector<double> v(frames);
  for (double& x : v) x = floor_m2 + true_m2 * spread(rng) / 8.0;
  return v;
}

TEST(NoiseFloorTest, OutlierFrameLeavesTheCorrectedValueAndItsIntervalAtTheTruth) {
  // 100 frames of true variance T = (0.2 mm)^2 over a floor F = (0.15 mm)^2; one frame carries
  // a false stripe centre: 100 times the variance (seed 54's frame 59 at 20 mm read 200
  // times). The paper's mean takes it in full; the corrected value leaves it out.
  const std::vector<double> scales{0.02};
  const double t = 4e-8, f = 2.25e-8;
  const int frames = 100, runs = 1000;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> where(0, frames - 1);
  int covered = 0;
  for (int run = 0; run < runs; ++run) {
    std::vector<double> v = GammaFrames(frames, t, f, rng);
    const std::vector<double> floor(frames, f);
    double clean_sum = 0.0;
    for (double x : v) clean_sum += x;
    const int bad = where(rng);
    clean_sum -= v[bad];
    v[bad] *= 100.0;
    const auto r = SummariseRoughness(scales, v, floor, frames);
    ASSERT_EQ(r[0].rejected_frames, 1) << "run " << run;
    ASSERT_EQ(r[0].frames, frames);
    // The uncorrected value is the plain mean of all frames, the outlier included.
    ASSERT_NEAR(r[0].std_m, std::sqrt((clean_sum + v[bad]) / frames), 1e-15);
    // The corrected one is the plain mean of the other 99 frames, minus the floor.
    ASSERT_NEAR(r[0].corrected_std_m, std::sqrt(clean_sum / (frames - 1) - f), 1e-15);
    // One run's mean of 99 Gamma(8) frames has a relative sd of 3.6 % in variance, 1.8 % in
    // std; 8 % is 4.5 of those.
    ASSERT_NEAR(r[0].corrected_std_m / std::sqrt(t), 1.0, 0.08) << "run " << run;
    ASSERT_FALSE(r[0].upper_bound);
    covered += r[0].corrected_ci_low_m <= std::sqrt(t) && std::sqrt(t) <= r[0].corrected_ci_high_m;
  }
  // The interval (batch means over the kept frames, widened by 0.3 F in quadrature) covers
  // the truth at least at its nominal rate; the widening makes it conservative here.
  EXPECT_GE(covered / double(runs), 0.95);
}

TEST(NoiseFloorTest, RunWithoutOutlierKeepsEveryFrame) {
  // No outlier: no frame is left out and the corrected value is the plain mean, to rounding.
  const std::vector<double> scales{0.02};
  const double t = 4e-8, f = 2.25e-8;
  std::mt19937 rng(12);
  for (int run = 0; run < 200; ++run) {
    const std::vector<double> v = GammaFrames(100, t, f, rng);
    const std::vector<double> floor(100, f);
    double sum = 0.0;
    for (double x : v) sum += x - f;
    const auto r = SummariseRoughness(scales, v, floor, 100);
    ASSERT_EQ(r[0].rejected_frames, 0) << "run " << run;
    ASSERT_NEAR(r[0].corrected_std_m, std::sqrt(sum / 100), 1e-15);
  }
  // A change of ground is no outlier: a patch of 10 consecutive frames of 100 T (rougher
  // ground crossed for 10 cm), which a rule on the whole run's spread would cut as ten
  // outliers (10 % of the frames, z about 13): every frame is kept.
  {
    std::vector<double> v = GammaFrames(100, t, f, rng);
    for (int i = 40; i < 50; ++i) v[i] = f + 100.0 * (v[i] - f);
    const std::vector<double> floor(100, f);
    double sum = 0.0;
    for (double x : v) sum += x - f;
    const auto r = SummariseRoughness(scales, v, floor, 100);
    EXPECT_EQ(r[0].rejected_frames, 0);
    // One batch of ten holds the patch, so the interval reaches zero (an upper bound), and
    // it holds the run's mean.
    EXPECT_TRUE(r[0].upper_bound);
    EXPECT_GE(r[0].corrected_ci_high_m, std::sqrt(sum / 100));
  }
  // Under kMinFramesForRejection frames nothing is left out, an outlier neither.
  std::vector<double> v = GammaFrames(kMinFramesForRejection - 1, t, f, rng);
  const std::vector<double> floor(v.size(), f);
  v[3] *= 100.0;
  const auto r = SummariseRoughness(scales, v, floor, static_cast<int>(v.size()));
  EXPECT_EQ(r[0].rejected_frames, 0);
  EXPECT_GT(r[0].corrected_ci_high_m, 2.0 * std::sqrt(t));
}

// ---- The multi-lag floor ----

// AR(1) noise of variance s^2 and lag-1 correlation rho: e_i = rho e_{i-1} + sqrt(1 - rho^2) w_i.
std::vector<double> Ar1Noise(std::size_t n, double s, double rho, std::mt19937& rng) {
  std::normal_distribution<double> w(0.0, 1.0);
  std::vector<double> e(n);
  double prev = w(rng);
  for (double& v : e) {
    prev = rho * prev + std::sqrt(1.0 - rho * rho) * w(rng);
    v = s * prev;
  }
  return e;
}

// The floor correlated noise puts under a least-squares window of n equally spaced samples,
// from the definition: E[RSS] / n = tr((I - P) Sigma) / n, Sigma_ij = s^2 rho^|i-j| (every lag).
double Ar1FloorVariance(double s, double rho, int n) {
  const double centre = 0.5 * (n - 1), sxx = n * (n * double(n) - 1) / 12.0;
  double trace = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double p = 1.0 / n + (i - centre) * (j - centre) / sxx;  // the hat matrix
      trace += ((i == j ? 1.0 : 0.0) - p) * s * s * std::pow(rho, std::abs(i - j));
    }
  return trace / n;
}

// Uniform 0.85 mm spacing, as the default head's rows.
std::vector<double> UniformX(std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = 0.85e-3 * i;
  return x;
}

TEST(NoiseFloorTest, LagOneChordIsTheThreePointResidual) {
  std::mt19937 rng(21);
  const std::vector<double> x = JitteredX(3000, rng);
  std::vector<double> z = Ar1Noise(x.size(), 1e-4, 0.3, rng);
  z[500] = std::nan("");
  ChordSums sums;
  AddChordResiduals(x, z, sums);
  std::vector<double> scratch;
  const HeightNoise noise = EstimateHeightNoise(x, z, scratch);
  EXPECT_EQ(sums.count[0], noise.triples);
  EXPECT_NEAR(sums.sum_sq_m2[0] / sums.count[0], noise.variance_m2, 1e-12 * noise.variance_m2);
  // A missing sample removes the three chords through it at every lag.
  for (int l = 0; l < kChordLags; ++l) EXPECT_EQ(sums.count[l], 3000 - 2 * (l + 1) - 3) << l;
}

TEST(NoiseFloorTest, MultiLagFloorOfWhiteNoiseIsTheDefinitionsWhiteNoiseTerm) {
  std::mt19937 rng(22);
  const std::vector<double> x = JitteredX(100000, rng);
  const std::vector<double> z = Ar1Noise(x.size(), 1e-4, 0.0, rng);
  ChordSums sums;
  AddChordResiduals(x, z, sums);
  const FloorModel model = FitFloorModel(sums);
  EXPECT_EQ(model.weight, 1.0);
  EXPECT_NEAR(model.covariance[0], 1.0, 0.03);
  for (int k = 1; k <= kNoiseCorrelationLags; ++k) EXPECT_NEAR(model.covariance[k], 0.0, 0.03);
  for (int n : {12, 24, 60, 200}) EXPECT_NEAR(model.FloorFactor(n), (n - 2.0) / n, 0.03) << n;
  EXPECT_TRUE(std::isnan(model.FloorFactor(2)));
}

TEST(NoiseFloorTest, MultiLagFloorOfAr1NoiseIsItsAnalyticFloor) {
  // rho = 0.4: the three-point residual reads s^2 (1 - 4/3 rho + 1/3 rho^2) = 0.52 s^2, and
  // its white-noise floor is 30-45 % below the true one; the multi-lag floor is within 4 %.
  std::mt19937 rng(23);
  const double s = 1e-4, rho = 0.4;
  const std::vector<double> x = UniformX(200000);
  const std::vector<double> z = Ar1Noise(x.size(), s, rho, rng);
  std::vector<double> scratch;
  const double s2 = EstimateHeightNoise(x, z, scratch).variance_m2;
  EXPECT_NEAR(s2, s * s * (1 - 4 * rho / 3 + rho * rho / 3), 0.02 * s * s);
  ChordSums sums;
  AddChordResiduals(x, z, sums);
  const FloorModel model = FitFloorModel(sums);
  EXPECT_EQ(model.weight, 1.0);
  EXPECT_NEAR(model.covariance[1] / model.covariance[0], rho, 0.05);
  const std::vector<double> scales{0.01, 0.02, 0.05, 0.1};
  MultiscaleVariance kernel(scales, Detrend::kLeastSquares);
  MultiscaleResult measured;
  kernel.Compute(x, z, measured);
  for (std::size_t k = 0; k < scales.size(); ++k) {
    const int n = measured.samples[k];
    const double truth = Ar1FloorVariance(s, rho, n);
    EXPECT_NEAR(measured.variance_m2[k], truth, 0.03 * truth) << n;  // the definition agrees
    EXPECT_NEAR(NoiseFloorVariance(s2, n, model), truth, 0.04 * truth) << n;
    EXPECT_LT(NoiseFloorVariance(s2, n), 0.7 * truth) << n;  // the white-noise floor: low
  }
}

TEST(NoiseFloorTest, FrameOfFalseCentresStaysOutOfTheChordPool) {
  // A chain of 40 frames of AR(1) noise (rho 0.4, 240 rows each) pools to the analytic floor;
  // one frame with 30 times the noise (a frame of false centres) is kept out of the pool, and
  // the fit is the same as without it. Frames at twice the noise enter; before the pool has
  // kMinChordsForOutlierTest chords nothing is tested.
  std::mt19937 rng(24);
  const double s = 1e-4, rho = 0.4;
  const std::vector<double> x = UniformX(240);
  ChordSums pool, clean;
  ChordSums first;
  AddChordResiduals(x, Ar1Noise(x.size(), 30 * s, rho, rng), first);
  EXPECT_TRUE(PoolFrameChords(first, pool));  // an empty pool tests nothing
  pool = ChordSums{};
  for (int f = 0; f < 40; ++f) {
    ChordSums frame;
    AddChordResiduals(x, Ar1Noise(x.size(), (f % 2 ? 2 : 1) * s, rho, rng), frame);
    ASSERT_TRUE(PoolFrameChords(frame, pool)) << f;
    ASSERT_TRUE(PoolFrameChords(frame, clean)) << f;
    if (f == 20) {
      ChordSums wild;
      AddChordResiduals(x, Ar1Noise(x.size(), 30 * s, rho, rng), wild);
      EXPECT_FALSE(PoolFrameChords(wild, pool));
    }
  }
  for (int l = 0; l < kChordLags; ++l) {
    EXPECT_EQ(pool.count[l], clean.count[l]);
    EXPECT_EQ(pool.sum_sq_m2[l], clean.sum_sq_m2[l]);
  }
  const FloorModel model = FitFloorModel(pool);
  EXPECT_EQ(model.weight, 1.0);
  EXPECT_NEAR(model.covariance[1] / model.covariance[0], rho, 0.1);
}

TEST(NoiseFloorTest, MultiLagFloorSeesThroughAKinkedAndASmoothSurface) {
  // AR(1) noise (rho 0.35) on (a) a piecewise-linear surface with a kink every 10 mm (a
  // bilinear relief) and (b) a 1 mm sine of 100 mm wavelength: the fit puts the surface in its L^3
  // term and the floor stays the noise's; the corrected variance is the noise-free profile's.
  const double s = 1e-4, rho = 0.35;
  for (int surface = 0; surface < 2; ++surface) {
    std::mt19937 rng(24 + surface);
    const std::vector<double> x = UniformX(100000);
    std::vector<double> z = Ar1Noise(x.size(), s, rho, rng), clean(x.size());
    std::uniform_real_distribution<double> slope(-0.05, 0.05);
    double height = 0.0, current = slope(rng);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (surface == 0) {
        if (i > 0 && std::floor(x[i] / 0.01) != std::floor(x[i - 1] / 0.01)) current = slope(rng);
        if (i > 0) height += current * (x[i] - x[i - 1]);
        clean[i] = height;
      } else {
        clean[i] = 1e-3 * std::sin(2 * M_PI * x[i] / 0.1);
      }
      z[i] += clean[i];
    }
    ChordSums sums;
    AddChordResiduals(x, z, sums);
    const FloorModel model = FitFloorModel(sums);
    EXPECT_EQ(model.weight, 1.0) << surface << " misfit " << model.misfit;
    std::vector<double> scratch;
    const double s2 = EstimateHeightNoise(x, z, scratch).variance_m2;
    const std::vector<double> scales{0.02, 0.05};
    MultiscaleVariance kernel(scales, Detrend::kLeastSquares);
    MultiscaleResult truth, measured;
    kernel.Compute(x, clean, truth);
    kernel.Compute(x, z, measured);
    for (std::size_t k = 0; k < scales.size(); ++k) {
      const int n = measured.samples[k];
      const double floor = Ar1FloorVariance(s, rho, n);
      EXPECT_NEAR(NoiseFloorVariance(s2, n, model), floor, 0.05 * floor) << surface << " " << n;
      const double corrected = measured.variance_m2[k] - NoiseFloorVariance(s2, n, model);
      EXPECT_NEAR(corrected, truth.variance_m2[k], 0.05 * floor + 0.01 * truth.variance_m2[k])
          << surface << " " << n;
    }
  }
}

TEST(NoiseFloorTest, FineRoughSurfaceFailsTheCheckAndKeepsTheThreePointFloor) {
  // A random walk (steps of 1.5 s per sample: a rough surface at the sample spacing) grows
  // the chords as L, not L^3: the check at lag 8 fails and the floor is s^2 (n - 2) / n.
  std::mt19937 rng(26);
  const std::vector<double> x = UniformX(50000);
  std::vector<double> z = Ar1Noise(x.size(), 1e-4, 0.3, rng);
  std::normal_distribution<double> step(0.0, 1.5e-4);
  double walk = 0.0;
  for (double& v : z) v += walk += step(rng);
  ChordSums sums;
  AddChordResiduals(x, z, sums);
  const FloorModel model = FitFloorModel(sums);
  EXPECT_GT(std::abs(model.misfit), kCheckNoWeight);
  EXPECT_EQ(model.weight, 0.0);
  EXPECT_DOUBLE_EQ(model.FloorFactor(24), 22.0 / 24.0);
  // Too few chords for a fit: the three-point floor too.
  ChordSums few;
  AddChordResiduals(std::span(x).first(50), std::span(z).first(50), few);
  EXPECT_EQ(FitFloorModel(few).weight, 0.0);
}

}  // namespace
}  // namespace roughscan::core
