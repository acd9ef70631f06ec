// MultiscaleVariance against the O(N·n) definition and the analytic checks of docs/design.md §5.
#include "core/measure/multiscale_variance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

namespace roughscan::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Exact expected windowed detrended variance of fBm (sample units, sigma = 1):
//   -(1 / (2n)) sum_ij P_ij |i-j|^(2H),  P = I - X (X^T X)^-1 X^T,  X = [1, i].
double ExactFbmVariance(int n, double hurst) {
  Eigen::MatrixXd x(n, 2);
  for (int i = 0; i < n; ++i) x.row(i) << 1.0, i;
  const Eigen::MatrixXd p =
      Eigen::MatrixXd::Identity(n, n) - x * (x.transpose() * x).inverse() * x.transpose();
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) sum += p(i, j) * std::pow(std::abs(i - j), 2 * hurst);
  return -sum / (2.0 * n);
}

std::vector<double> Positions(int size, double dx, std::mt19937_64& rng, double jitter) {
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<double> x(size);
  for (int i = 0; i < size; ++i) x[i] = 1.7 + i * dx + u(rng) * dx;
  return x;
}

void ExpectAgree(const MultiscaleResult& fast, const MultiscaleResult& ref) {
  ASSERT_EQ(fast.variance_m2.size(), ref.variance_m2.size());
  for (std::size_t k = 0; k < fast.variance_m2.size(); ++k) {
    EXPECT_EQ(fast.samples[k], ref.samples[k]) << "scale " << k;
    EXPECT_EQ(fast.windows[k], ref.windows[k]) << "scale " << k;
    if (std::isnan(ref.variance_m2[k])) {
      EXPECT_TRUE(std::isnan(fast.variance_m2[k])) << "scale " << k;
    } else {
      EXPECT_NEAR(fast.variance_m2[k], ref.variance_m2[k], 1e-9 * ref.variance_m2[k])
          << "scale " << k;
    }
  }
}

TEST(MultiscaleVarianceTest, AgreesWithDefinitionOnRandomProfiles) {
  std::mt19937_64 rng(20260101);
  std::normal_distribution<double> g(0.0, 1.0);
  const std::vector<double> scales{0.004, 0.010, 0.020, 0.031, 0.050, 0.100, 0.150, 0.300};
  MultiscaleVariance fast(scales, Detrend::kLeastSquares);
  for (int trial = 0; trial < 12; ++trial) {
    const int size = 200 + 97 * trial;
    const double dx = 0.001 * (0.8 + 0.05 * trial);
    std::vector<double> x = Positions(size, dx, rng, trial % 2 ? 0.3 : 0.0);
    std::vector<double> z(size);
    // Alternate white noise, a random walk and a walk on a steep trend (offset 0.3 m).
    double walk = 0.3;
    for (int i = 0; i < size; ++i) {
      walk += 0.001 * g(rng);
      z[i] = trial % 3 == 0 ? 0.002 * g(rng) : trial % 3 == 1 ? walk : walk + 0.5 * x[i];
    }
    MultiscaleResult a, b;
    fast.Compute(x, z, a);
    MultiscaleVarianceReference(x, z, scales, Detrend::kLeastSquares, b);
    ExpectAgree(a, b);
  }
}

TEST(MultiscaleVarianceTest, AgreesWithDefinitionWithNanGaps) {
  std::mt19937_64 rng(77);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<double> scales{0.005, 0.012, 0.025, 0.060, 0.120};
  MultiscaleVariance fast(scales, Detrend::kLeastSquares);
  int total_kept = 0, total_skipped = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const int size = 400 + 31 * trial;
    std::vector<double> x = Positions(size, 0.00085, rng, 0.2);
    std::vector<double> z(size);
    double walk = -0.02;
    for (int i = 0; i < size; ++i) z[i] = (walk += 0.0005 * g(rng));
    // Scattered missing samples (~8 %) plus one contiguous gap, sometimes a missing x.
    for (int i = 0; i < size; ++i)
      if (u(rng) < 0.08) z[i] = kNaN;
    const int gap = static_cast<int>(u(rng) * (size - 40));
    for (int i = gap; i < gap + 5 + 3 * trial; ++i) z[i] = kNaN;
    if (trial % 2) x[size / 3] = kNaN;
    MultiscaleResult a, b;
    fast.Compute(x, z, a);
    MultiscaleVarianceReference(x, z, scales, Detrend::kLeastSquares, b);
    ExpectAgree(a, b);
    for (std::size_t k = 0; k < scales.size(); ++k) {
      total_kept += a.windows[k];
      if (a.samples[k] > 0) total_skipped += size - a.samples[k] + 1 - a.windows[k];
    }
  }
  // The gaps must actually exercise both kept and skipped windows.
  EXPECT_GT(total_kept, 1000);
  EXPECT_GT(total_skipped, 100);
}

TEST(MultiscaleVarianceTest, PartSumsAreThePartsComputedAlone) {
  // One pass with parts gives, per part, the windows the part computed on its own gives
  // (uniform spacing, so each part has the whole profile's n), with and without gaps, for
  // least squares and a robust detrender; the whole-profile values do not change.
  std::mt19937_64 rng(77);
  std::normal_distribution<double> g(0.0, 3e-4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int size = 3001;
  std::vector<double> x(size), z(size);
  double walk = 0;
  for (int i = 0; i < size; ++i) {
    x[i] = 0.5 + 0.001 * i;
    walk += g(rng);
    z[i] = u(rng) < 0.05 ? kNaN : walk;
  }
  const std::vector<std::size_t> parts{0, 300, 300, 1000, 2999, 3001};  // one empty part
  const std::vector<double> scales{0.005, 0.02, 0.1};
  for (Detrend d : {Detrend::kLeastSquares, Detrend::kHuber}) {
    MultiscaleVariance kernel(scales, d);
    MultiscaleResult whole, plain, alone;
    kernel.Compute(x, z, whole, parts);
    kernel.Compute(x, z, plain);
    EXPECT_EQ(whole.variance_m2, plain.variance_m2);
    EXPECT_TRUE(plain.part_sum_m2.empty());
    ASSERT_EQ(whole.part_windows.size(), scales.size() * (parts.size() - 1));
    for (std::size_t p = 0; p + 1 < parts.size(); ++p) {
      const std::size_t lo = parts[p], hi = parts[p + 1];
      kernel.Compute(std::span(x).subspan(lo, hi - lo), std::span(z).subspan(lo, hi - lo), alone);
      for (std::size_t k = 0; k < scales.size(); ++k) {
        const std::size_t cell = k * (parts.size() - 1) + p;
        EXPECT_EQ(whole.part_windows[cell], alone.windows[k]) << "part " << p << " scale " << k;
        if (alone.windows[k] > 0) {
          EXPECT_NEAR(whole.part_sum_m2[cell] / whole.part_windows[cell], alone.variance_m2[k],
                      1e-9 * alone.variance_m2[k])
              << "part " << p << " scale " << k;
        }
      }
    }
  }
  MultiscaleVariance kernel(scales, Detrend::kLeastSquares);
  MultiscaleResult r;
  const std::vector<std::size_t> bad{0, 10, 5};
  EXPECT_THROW(kernel.Compute(x, z, r, bad), std::invalid_argument);
}

TEST(MultiscaleVarianceTest, StraightLineGivesZero) {
  const int size = 500;
  std::vector<double> x(size), z(size);
  for (int i = 0; i < size; ++i) {
    x[i] = 0.25 + 0.001 * i;
    z[i] = 0.3 - 0.2 * x[i];
  }
  MultiscaleVariance fast({0.003, 0.010, 0.100, 0.400}, Detrend::kLeastSquares);
  MultiscaleResult r;
  fast.Compute(x, z, r);
  for (std::size_t k = 0; k < r.variance_m2.size(); ++k) {
    EXPECT_EQ(r.windows[k], size - r.samples[k] + 1);
    EXPECT_LT(std::sqrt(r.variance_m2[k]), 1e-12) << "scale " << k;
  }
}

TEST(MultiscaleVarianceTest, WhiteNoiseGivesSigmaSquaredTimesNMinus2OverN) {
  std::mt19937_64 rng(5);
  const double s = 0.003;
  std::normal_distribution<double> g(0.0, s);
  const int size = 200000;
  std::vector<double> x(size), z(size);
  for (int i = 0; i < size; ++i) {
    x[i] = 0.001 * i;
    z[i] = g(rng);
  }
  const std::vector<int> ns{3, 10, 50};
  std::vector<double> scales;
  for (int n : ns) scales.push_back(0.001 * n);
  MultiscaleVariance fast(scales, Detrend::kLeastSquares);
  MultiscaleResult r;
  fast.Compute(x, z, r);
  for (std::size_t k = 0; k < ns.size(); ++k) {
    ASSERT_EQ(r.samples[k], ns[k]);
    const double expected = s * s * (ns[k] - 2.0) / ns[k];
    EXPECT_NEAR(r.variance_m2[k], expected, 0.015 * expected) << "n = " << ns[k];
  }
}

// The closed form for H = 1/2 and the large-n limit agree with the exact discrete sum
// (checks the truth the next tests rely on).
TEST(MultiscaleVarianceTest, FbmFormulaClosedFormsAgree) {
  for (int n : {3, 8, 25, 60}) {
    EXPECT_NEAR(ExactFbmVariance(n, 0.5), (n * n - 4.0) / (15.0 * n), 1e-9 * n);
  }
  for (double h : {0.3, 0.7}) {
    const int n = 1500;
    const double limit = std::pow(n, 2 * h) * (1 - h) / ((1 + 2 * h) * (1 + h) * (2 + h));
    EXPECT_NEAR(ExactFbmVariance(n, h), limit, 0.01 * limit) << "H = " << h;
  }
}

// A long random walk (fBm with H = 1/2): E v = sigma^2 (n^2 - 4) / (15 n) per step sigma.
TEST(MultiscaleVarianceTest, RandomWalkMatchesExactFbmVariance) {
  std::mt19937_64 rng(11);
  const double sigma = 0.0004, dx = 0.001;
  std::normal_distribution<double> g(0.0, sigma);
  const int size = 400000;
  std::vector<double> x(size), z(size);
  double walk = 0;
  for (int i = 0; i < size; ++i) {
    x[i] = dx * i;
    z[i] = (walk += g(rng));
  }
  const std::vector<int> ns{4, 20, 64};
  std::vector<double> scales;
  for (int n : ns) scales.push_back(dx * n);
  MultiscaleVariance fast(scales, Detrend::kLeastSquares);
  MultiscaleResult r;
  fast.Compute(x, z, r);
  for (std::size_t k = 0; k < ns.size(); ++k) {
    const int n = ns[k];
    const double expected = sigma * sigma * (n * n - 4.0) / (15.0 * n);
    EXPECT_NEAR(r.variance_m2[k], expected, 0.03 * expected) << "n = " << n;
  }
}

// fBm windows for H != 1/2 drawn exactly (Cholesky of the fBm covariance), each profile one
// window long: the mean v matches the exact discrete formula within Monte Carlo error.
TEST(MultiscaleVarianceTest, FractionalBrownianWindowsMatchExactFormula) {
  const int n = 16, draws = 20000;
  for (double h : {0.3, 0.8}) {
    Eigen::MatrixXd cov(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        cov(i, j) = 0.5 * (std::pow(i + 1, 2 * h) + std::pow(j + 1, 2 * h) -
                           std::pow(std::abs(i - j), 2 * h));
    const Eigen::MatrixXd l = cov.llt().matrixL();
    std::mt19937_64 rng(300 + static_cast<int>(10 * h));
    std::normal_distribution<double> g(0.0, 1.0);
    MultiscaleVariance fast({n * 1.0}, Detrend::kLeastSquares);
    std::vector<double> x(n), z(n);
    for (int i = 0; i < n; ++i) x[i] = i;
    Eigen::VectorXd e(n);
    double sum = 0, sum2 = 0;
    MultiscaleResult r;
    for (int d = 0; d < draws; ++d) {
      for (int i = 0; i < n; ++i) e[i] = g(rng);
      const Eigen::VectorXd path = l * e;
      for (int i = 0; i < n; ++i) z[i] = path[i];
      fast.Compute(x, z, r);
      ASSERT_EQ(r.windows[0], 1);
      sum += r.variance_m2[0];
      sum2 += r.variance_m2[0] * r.variance_m2[0];
    }
    const double mean = sum / draws;
    const double se = std::sqrt((sum2 / draws - mean * mean) / draws);
    const double expected = ExactFbmVariance(n, h);
    EXPECT_NEAR(mean, expected, 4 * se) << "H = " << h;
    EXPECT_LT(se, 0.02 * expected);
  }
}

// 80 % rule: n = 10 and missing samples 10, 11, 12 of 30. Windows starting at 3..10 hold
// all three (7 valid) and are skipped; the other 13 of the 21 starts hold >= 8 and count.
TEST(MultiscaleVarianceTest, SkipsWindowsWithFewerThanEightyPercentValid) {
  std::vector<double> x(30), z(30);
  for (int i = 0; i < 30; ++i) {
    x[i] = 0.001 * i;
    z[i] = (i % 2 ? 0.001 : -0.001);
  }
  z[10] = z[11] = z[12] = kNaN;
  MultiscaleVariance fast({0.010}, Detrend::kLeastSquares);
  MultiscaleResult r;
  fast.Compute(x, z, r);
  EXPECT_EQ(r.samples[0], 10);
  EXPECT_EQ(r.windows[0], 13);
  // With sample 9 missing too, start 2 (holding 9..11) drops to 7 valid: 12 remain.
  z[9] = kNaN;
  fast.Compute(x, z, r);
  EXPECT_EQ(r.windows[0], 12);
}

TEST(MultiscaleVarianceTest, OrderAndOffsetDoNotMatter) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 0.001);
  const int size = 300;
  std::vector<double> x(size), z(size), xr(size), zr(size);
  for (int i = 0; i < size; ++i) {
    x[i] = 0.001 * i;
    z[i] = g(rng);
  }
  for (int i = 0; i < size; ++i) {
    xr[i] = -x[size - 1 - i] + 5.0;
    zr[i] = z[size - 1 - i] + 100.0;
  }
  MultiscaleVariance fast({0.005, 0.050}, Detrend::kLeastSquares);
  MultiscaleResult a, b;
  fast.Compute(x, z, a);
  fast.Compute(xr, zr, b);
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(a.variance_m2[k], b.variance_m2[k], 1e-9 * a.variance_m2[k]);
}

TEST(MultiscaleVarianceTest, LongRandomWalkAgreesWithDefinition) {
  // Many blocks of window starts (each block's prefix sums relative to its own line), on the
  // profile that strains their cancellation most: a random walk far from the origin, the
  // default scales, one block with a missing sample (the path that reads w) among blocks
  // without (m = n).
  std::mt19937_64 rng(20261225);
  std::normal_distribution<double> g(0.0, 1e-4);
  const int size = 60000;
  std::vector<double> x(size), z(size);
  double walk = 0.7;
  for (int i = 0; i < size; ++i) {
    x[i] = 12.0 + 0.001 * i;
    z[i] = (walk += g(rng));
  }
  z[31000] = kNaN;
  const std::vector<double> scales{0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.14, 0.18};
  MultiscaleVariance fast(scales, Detrend::kLeastSquares);
  MultiscaleResult a, b;
  fast.Compute(x, z, a);
  MultiscaleVarianceReference(x, z, scales, Detrend::kLeastSquares, b);
  ExpectAgree(a, b);
}

// The median of the finite |x[i] - x[i-1]| by sorting them all (the test's own).
double SortedMedianSpacing(const std::vector<double>& x) {
  std::vector<double> d;
  for (std::size_t i = 1; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(x[i - 1])) d.push_back(std::abs(x[i] - x[i - 1]));
  std::sort(d.begin(), d.end());
  const std::size_t h = d.size() / 2;
  return d.size() % 2 ? d[h] : 0.5 * (d[h] + d[h - 1]);
}

TEST(MultiscaleVarianceTest, MedianSpacingIsTheSortedMedianOnRegularAndIrregularGrids) {
  // Regular grids take the ranking path (few distinct spacings: the step up to rounding),
  // irregular ones the sort; both must give the sorted median to the bit, for odd and even
  // counts, with missing x, descending x and a grid whose two steps hold half the samples each
  // (the median between them).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<double>> grids;
  for (int size : {9000, 9001, 200000}) {
    std::vector<double> regular(size), offset(size), jittered(size), two_steps(size);
    double t = 0.0;
    for (int i = 0; i < size; ++i) {
      regular[i] = i * 0.001;
      offset[i] = 1234.5 + i * 0.0007;  // coarse ulps: several distinct spacings
      jittered[i] = i * 0.001 + 0.0003 * u(rng);
      t += i < size / 2 ? 0.001 : 0.002;  // half at each step, the middle pair straddles
      two_steps[i] = t;
    }
    std::vector<double> gaps = regular, descending(regular.rbegin(), regular.rend());
    for (int i = 0; i < size; i += 97) gaps[i] = kNaN;
    for (auto* g : {&regular, &offset, &jittered, &two_steps, &gaps, &descending})
      grids.push_back(*g);
  }
  std::vector<double> scratch;
  for (std::size_t k = 0; k < grids.size(); ++k)
    EXPECT_EQ(MedianSpacing(grids[k], scratch), SortedMedianSpacing(grids[k])) << "grid " << k;
}

TEST(MultiscaleVarianceTest, ScalesThatDoNotFitAreNan) {
  std::vector<double> x(50), z(50, 0.0);
  for (int i = 0; i < 50; ++i) x[i] = 0.001 * i;
  MultiscaleVariance fast({0.002, 0.010, 0.080}, Detrend::kLeastSquares);
  MultiscaleResult r;
  fast.Compute(x, z, r);
  EXPECT_EQ(r.samples[0], 0);  // n = 2 < 3
  EXPECT_TRUE(std::isnan(r.variance_m2[0]));
  EXPECT_EQ(r.samples[1], 10);
  EXPECT_EQ(r.windows[1], 41);
  EXPECT_EQ(r.samples[2], 0);  // n = 80 > 50
  EXPECT_EQ(r.windows[2], 0);
  EXPECT_NEAR(r.dx_m, 0.001, 1e-12);
}

TEST(MultiscaleVarianceTest, RejectsMismatchedLengthsAndBadScales) {
  MultiscaleVariance fast({0.01}, Detrend::kLeastSquares);
  std::vector<double> x(10), z(9);
  MultiscaleResult r;
  try {
    fast.Compute(x, z, r);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("x has 10 samples but z has 9"), std::string::npos);
  }
  EXPECT_THROW(MultiscaleVariance({-0.01}, Detrend::kLeastSquares), std::invalid_argument);
}

// The robust detrenders go window by window; on clean Gaussian data they agree with the
// reference definition exactly and with least squares closely.
TEST(MultiscaleVarianceTest, RobustDetrendersMatchDefinitionAndLeastSquaresOnCleanNoise) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 0.002);
  const int size = 3000;
  std::vector<double> x(size), z(size);
  for (int i = 0; i < size; ++i) {
    x[i] = 0.001 * i;
    z[i] = g(rng) + 0.1 * x[i];
  }
  z[100] = kNaN;
  const std::vector<double> scales{0.010, 0.040};
  MultiscaleResult ls;
  MultiscaleVariance(scales, Detrend::kLeastSquares).Compute(x, z, ls);
  for (Detrend d : {Detrend::kHuber, Detrend::kTukey, Detrend::kTheilSen}) {
    MultiscaleResult a, b;
    MultiscaleVariance(scales, d).Compute(x, z, a);
    MultiscaleVarianceReference(x, z, scales, d, b);
    ExpectAgree(a, b);
    for (std::size_t k = 0; k < scales.size(); ++k) {
      // LS minimises the residual sum, so any other line gives at least its variance.
      EXPECT_GE(a.variance_m2[k], ls.variance_m2[k] * (1 - 1e-12));
      EXPECT_LT(a.variance_m2[k], 1.15 * ls.variance_m2[k]) << ChoiceName(d);
    }
  }
}

}  // namespace
}  // namespace roughscan::core

namespace roughscan::core {
namespace {

// Phi^-1(p) by bisection on the normal CDF 0.5 erfc(-x / sqrt 2) (test truth, no library
// quantile).
double NormalQuantile(double p) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The robust window variance (beyond docs/design.md §5): white Gaussian noise of variance s^2,
// with and without 5 % of the samples replaced by gross outliers (+-30 s, random sign).
// Clean: the residuals of a fitted line have variance s^2 (n - 2) / n (docs/design.md §5), which
// (1.4826 MAD)^2 estimates. With the outliers (and a robust line, so they do not tilt it),
// the MAD becomes the q-quantile of |r| over the inliers with q = 0.5 / (1 - 0.05), so the
// expected estimate is s^2 (n - 2) / n (Phi^-1((1 + q) / 2) / Phi^-1(3/4))^2, 1.13 times
// the clean one, while the mean square grows by about 0.05 * 900 = 45 s^2.
TEST(MultiscaleVarianceTest, MadWindowVarianceIgnoresAMinorityOfOutliers) {
  std::mt19937_64 rng(41);
  const double s = 0.002;
  std::normal_distribution<double> g(0.0, s);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int size = 4000;
  std::vector<double> x(size), clean(size), dirty(size);
  for (int i = 0; i < size; ++i) {
    x[i] = 0.001 * i;
    clean[i] = 0.01 + 0.2 * x[i] + g(rng);  // a tilted line plus noise
    dirty[i] = u(rng) < 0.05 ? clean[i] + (u(rng) < 0.5 ? -30 : 30) * s : clean[i];
  }
  const std::vector<double> scales{0.040, 0.100};  // n = 40, 100
  const double q = 0.5 / 0.95;
  const double inflation = std::pow(NormalQuantile(0.5 * (1 + q)) / NormalQuantile(0.75), 2);
  ASSERT_NEAR(inflation, 1.13, 0.01);
  MultiscaleResult r;
  MultiscaleVariance mad_ls(scales, Detrend::kLeastSquares, WindowVariance::kMad);
  mad_ls.Compute(x, clean, r);
  const auto residual_variance = [&](int n) { return s * s * (n - 2.0) / n; };
  for (std::size_t k = 0; k < scales.size(); ++k) {
    const double expected = residual_variance(r.samples[k]);
    EXPECT_NEAR(r.variance_m2[k], expected, 0.06 * expected) << "clean, scale " << k;
  }
  MultiscaleVariance mad_huber(scales, Detrend::kHuber, WindowVariance::kMad);
  mad_huber.Compute(x, dirty, r);
  for (std::size_t k = 0; k < scales.size(); ++k) {
    const double expected = inflation * residual_variance(r.samples[k]);
    EXPECT_NEAR(r.variance_m2[k], expected, 0.06 * expected) << "outliers, scale " << k;
  }
  MultiscaleVariance mean_square(scales, Detrend::kHuber);
  mean_square.Compute(x, dirty, r);
  for (std::size_t k = 0; k < scales.size(); ++k)
    EXPECT_GT(r.variance_m2[k], 20 * s * s) << "mean square, scale " << k;
  // The fast kernel and the reference agree on the robust variance too (both per window).
  MultiscaleResult ref;
  MultiscaleVarianceReference(x, dirty, scales, Detrend::kHuber, ref, WindowVariance::kMad);
  mad_huber.Compute(x, dirty, r);
  ExpectAgree(r, ref);
  EXPECT_EQ(ParseChoice<WindowVariance>("mad"), WindowVariance::kMad);
  EXPECT_EQ(ParseChoice<WindowVariance>("mean-square"), WindowVariance::kMeanSquare);
  try {
    ParseChoiceOrThrow<WindowVariance>("trimmed", "window_variance");
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'trimmed'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roughscan::core
