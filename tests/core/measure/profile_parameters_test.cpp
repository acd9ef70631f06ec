// core/measure/profile_parameters.hpp against analytic cases: a cosine (Ra = 2A/pi,
// Rq = A/sqrt 2, Rsk = 0, Rku = 3/2, Rz = 2A, rho(tau) = cos(2 pi tau / lambda)), Gaussian
// white noise (Rsk 0, Rku 3, Rq sigma) and spectrally synthesised fBm of known Hurst
// exponent H (PSD slope -(2H + 1), multiscale sigma slope H).
#include "core/measure/profile_parameters.hpp"

#include "core/measure/noise_floor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/measure/multiscale_variance.hpp"

namespace roughscan::core {
namespace {

constexpr double kPi = std::numbers::pi;

// z = A cos(2 pi x / lambda) on [0, periods * lambda), n samples.
void Cosine(double amplitude, double lambda, int periods, int n, std::vector<double>& x,
            std::vector<double>& z) {
  x.resize(n), z.resize(n);
  for (int i = 0; i < n; ++i) {
    x[i] = periods * lambda * i / n;
    z[i] = amplitude * std::cos(2.0 * kPi * x[i] / lambda);
  }
}

// fBm profile of Hurst exponent h by spectral synthesis: amplitude ~ f^-(h + 1/2) (so the
// PSD ~ f^-(2h + 1)), random phases, n samples at spacing dx.
std::vector<double> Fbm(double h, int n, double dx, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> z(n, 0.0);
  for (int j = 1; j < n / 2; ++j) {
    const double f = j / (n * dx);
    const double a = gauss(rng) * std::pow(f, -(h + 0.5)), p = phase(rng);
    for (int i = 0; i < n; ++i) z[i] += a * std::cos(2.0 * kPi * j * i / n + p);
  }
  return z;
}

TEST(ProfileParametersTest, CosineMatchesAnalyticValues) {
  const double amplitude = 0.002, lambda = 0.05;
  std::vector<double> x, z;
  Cosine(amplitude, lambda, 50, 25000, x, z);
  const ProfileParameters p = ComputeProfileParameters(x, z);
  EXPECT_EQ(p.samples, 25000);
  EXPECT_NEAR(p.ra_m, 2.0 * amplitude / kPi, 1e-3 * amplitude);
  EXPECT_NEAR(p.rq_m, amplitude / std::sqrt(2.0), 1e-3 * amplitude);
  EXPECT_NEAR(p.rsk, 0.0, 1e-3);
  EXPECT_NEAR(p.rku, 1.5, 1e-3);
  // Five sampling lengths of ten periods each: peak to valley 2A in each.
  EXPECT_NEAR(p.rz_m, 2.0 * amplitude, 1e-3 * amplitude);
  // rho(tau) = cos(2 pi tau / lambda) falls to 0.2 at tau = lambda acos(0.2) / (2 pi) (the
  // finite profile's estimate is off by about 1 / (2 pi periods) in rho: 50 periods).
  EXPECT_NEAR(p.correlation_length_m, lambda * std::acos(0.2) / (2.0 * kPi), 2e-3 * lambda);
}

TEST(ProfileParametersTest, RemovesTheMeanLineAndIgnoresMissingSamples) {
  const double amplitude = 0.001, lambda = 0.04;
  std::vector<double> x, z;
  Cosine(amplitude, lambda, 10, 4000, x, z);
  // A tilt and an offset are the mean line; reversed order and NaN samples change nothing.
  for (std::size_t i = 0; i < x.size(); ++i) z[i] += 0.3 + 0.1 * x[i];
  std::reverse(x.begin(), x.end()), std::reverse(z.begin(), z.end());
  for (std::size_t i = 0; i < x.size(); i += 97) z[i] = std::numeric_limits<double>::quiet_NaN();
  const ProfileParameters p = ComputeProfileParameters(x, z);
  EXPECT_EQ(p.samples, 4000 - 42);
  EXPECT_NEAR(p.rq_m, amplitude / std::sqrt(2.0), 2e-3 * amplitude);
  EXPECT_NEAR(p.ra_m, 2.0 * amplitude / kPi, 2e-3 * amplitude);
}

TEST(ProfileParametersTest, GaussianHasSkewZeroAndKurtosisThree) {
  // Seed 11 pinned; N = 40000: the standard errors are sqrt(6/N) = 0.012, sqrt(24/N) = 0.024.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 0.003);
  const int n = 40000;
  std::vector<double> x(n), z(n);
  for (int i = 0; i < n; ++i) x[i] = 1e-3 * i, z[i] = gauss(rng);
  const ProfileParameters p = ComputeProfileParameters(x, z);
  EXPECT_NEAR(p.rsk, 0.0, 0.04);
  EXPECT_NEAR(p.rku, 3.0, 0.08);
  EXPECT_NEAR(p.rq_m, 0.003, 0.003 * 0.02);
  EXPECT_NEAR(p.ra_m, 0.003 * std::sqrt(2.0 / kPi), 0.003 * 0.02);
  // White noise: flat PSD, correlation gone within one sample.
  EXPECT_NEAR(p.psd_slope, 0.0, 0.1);
  EXPECT_LT(p.correlation_length_m, 1e-3);
}

TEST(ProfileParametersTest, FbmPsdSlopeAndScalingExponentGiveHurst) {
  // Twenty fBm profiles of H = 0.7 (seed 5), 2048 samples at 1 mm: the PSD slope is
  // -(2H + 1) = -2.4 and the multiscale sigma grows as w^H.
  const double h = 0.7, dx = 1e-3;
  const int n = 2048;
  std::mt19937_64 rng(5);
  const std::vector<double> scales_m{0.016, 0.032, 0.064, 0.128};
  MultiscaleVariance kernel(scales_m, Detrend::kLeastSquares);
  MultiscaleResult result;
  std::vector<std::vector<double>> frames;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = dx * i;
  double psd_slope_sum = 0.0;
  for (int f = 0; f < 20; ++f) {
    const std::vector<double> z = Fbm(h, n, dx, rng);
    psd_slope_sum += ComputeProfileParameters(x, z).psd_slope;
    kernel.Compute(x, z, result);
    frames.push_back(result.variance_m2);
  }
  EXPECT_NEAR(psd_slope_sum / 20.0, -(2.0 * h + 1.0), 0.15);
  const ScalingExponent e = FitScalingExponent(scales_m, frames);
  std::printf("fBm H = %.2f: sigma slope %.4f [%.4f, %.4f], PSD slope %.3f\n", h, e.slope, e.ci_low,
              e.ci_high, psd_slope_sum / 20.0);
  EXPECT_EQ(e.scales, 4);
  EXPECT_EQ(e.blocks, 10);
  EXPECT_NEAR(e.slope, h, 0.05);
  EXPECT_LT(e.ci_low, h);
  EXPECT_GT(e.ci_high, h);
  EXPECT_LT(e.ci_high - e.ci_low, 0.15);
}

TEST(ProfileParametersTest, OneProfileGetsAnIntervalFromItsBlocksThatCoversTheTruth) {
  // Brownian profiles (cumulative sums of N(0, 10 um) steps: H = 0.5 exactly), 200 000
  // samples at 1 mm, one profile at a time as `analyze` has it: the interval comes from the
  // profile's ten blocks (SummariseProfile) and, over 40 seeds, covers the expected slope
  // (below) in about 95 % of them (asserted >= 85 %: 34 of 40; a binomial 0.95 falls below
  // that with p < 1 %).
  const std::vector<double> scales_m{0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.14, 0.18};
  MultiscaleVariance kernel(scales_m, Detrend::kLeastSquares);
  const int n = 200000;
  std::vector<double> x(n), z(n);
  for (int i = 0; i < n; ++i) x[i] = 1e-3 * i;
  // The truth: the slope of the expected window std of a discrete random walk, E[r'r / n] =
  // tr((I - P) C) / n with C_ij = min(i, j) (unit steps) and P the projection on {1, t}
  // (the least-squares line); it tends to 0.5 for wide windows and is 0.5 plus a little at
  // windows of 10-180 samples.
  std::vector<double> expected_std;
  for (double w : scales_m) {
    const int m = static_cast<int>(std::lround(w / 1e-3));
    const double t_mean = (m + 1) / 2.0;
    double t_norm = 0.0;
    for (int i = 1; i <= m; ++i) t_norm += (i - t_mean) * (i - t_mean);
    double trace = 0.0, ones = 0.0, line = 0.0;  // tr C, q1' C q1, q2' C q2
    for (int i = 1; i <= m; ++i)
      for (int j = 1; j <= m; ++j) {
        const double c = std::min(i, j);
        if (i == j) trace += c;
        ones += c / m;
        line += c * (i - t_mean) * (j - t_mean) / t_norm;
      }
    expected_std.push_back(std::sqrt((trace - ones - line) / m));
  }
  const double truth = LogLogSlope(scales_m, expected_std);
  EXPECT_NEAR(truth, 0.5, 0.02);
  int covered = 0, seeds = 40;
  double width_sum = 0.0, slope_sum = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937_64 rng(1000 + seed);
    std::normal_distribution<double> step(0.0, 1e-5);
    double h = 0.0;
    for (int i = 0; i < n; ++i) z[i] = (h += step(rng));
    const ProfileSummary summary = SummariseProfile(kernel, x, z);
    const ScalingExponent e = FitProfileScalingExponent(
        scales_m, summary.multiscale.variance_m2, summary.block_variance_m2);
    ASSERT_EQ(e.blocks, kProfileBlocks) << "seed " << seed;
    ASSERT_TRUE(std::isfinite(e.ci_low) && std::isfinite(e.ci_high)) << "seed " << seed;
    EXPECT_LT(e.ci_low, e.slope);
    EXPECT_GT(e.ci_high, e.slope);
    EXPECT_NEAR(e.slope, truth, 0.03) << "seed " << seed;
    covered += e.ci_low <= truth && truth <= e.ci_high;
    width_sum += e.ci_high - e.ci_low;
    slope_sum += e.slope;
  }
  std::printf("Brownian, one profile of %d samples: interval covers the expected slope %.4f in "
              "%d of %d seeds, mean width %.4f, mean slope %.4f\n",
              n, truth, covered, seeds, width_sum / seeds, slope_sum / seeds);
  EXPECT_GE(covered, 34);
  EXPECT_LT(width_sum / seeds, 0.1);
  // A profile too short for two blocks with a slope has no interval, only the slope.
  const ScalingExponent none = FitProfileScalingExponent(
      scales_m, std::vector<double>(scales_m.size(), 1e-8), {});
  EXPECT_EQ(none.blocks, 0);
  EXPECT_TRUE(std::isnan(none.ci_low) && std::isnan(none.ci_high));
}

TEST(ProfileParametersTest, ScalingExponentOfAPowerLawIsItsExponent) {
  // v(w) = c w^(2 * 0.45) exactly in every frame: slope 0.45, zero-width interval.
  const std::vector<double> scales_m{0.01, 0.02, 0.05, 0.1};
  std::vector<std::vector<double>> frames;
  for (int f = 0; f < 8; ++f) {
    std::vector<double> v;
    for (double w : scales_m) v.push_back((1.0 + f) * 1e-6 * std::pow(w, 0.9));
    frames.push_back(v);
  }
  const ScalingExponent e = FitScalingExponent(scales_m, frames);
  EXPECT_NEAR(e.slope, 0.45, 1e-12);
  EXPECT_EQ(e.blocks, 4);
  EXPECT_NEAR(e.ci_low, 0.45, 1e-9);
  EXPECT_NEAR(e.ci_high, 0.45, 1e-9);
}

TEST(ProfileParametersTest, TooFewSamplesGiveNaNAndLengthsMustMatch) {
  const std::vector<double> x{0.0, 1.0, 2.0}, z{0.0, 1.0, 0.0};
  const ProfileParameters p = ComputeProfileParameters(x, z);
  EXPECT_EQ(p.samples, 0);
  EXPECT_TRUE(std::isnan(p.ra_m));
  EXPECT_TRUE(std::isnan(p.psd_slope));
  const std::vector<double> short_z{0.0};
  try {
    ComputeProfileParameters(x, short_z);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ComputeProfileParameters: x_m has 3 samples, z_m 1");
  }
  EXPECT_TRUE(std::isnan(FitScalingExponent(std::vector<double>{0.01}, {{1e-6}}).slope));
}

}  // namespace
}  // namespace roughscan::core
