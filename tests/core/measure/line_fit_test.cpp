// Line fits: exact on clean lines, robust fits ignore gross outliers, least squares does not.
#include "core/measure/line_fit.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

constexpr Detrend kAll[] = {Detrend::kLeastSquares, Detrend::kHuber, Detrend::kTukey,
                            Detrend::kTheilSen};
constexpr Detrend kRobust[] = {Detrend::kHuber, Detrend::kTukey, Detrend::kTheilSen};

TEST(LineFitTest, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(ParseChoice<Detrend>("ls"), Detrend::kLeastSquares);
  EXPECT_EQ(ParseChoice<Detrend>("huber"), Detrend::kHuber);
  EXPECT_EQ(ParseChoice<Detrend>("tukey"), Detrend::kTukey);
  EXPECT_EQ(ParseChoice<Detrend>("theil-sen"), Detrend::kTheilSen);
  for (Detrend d : kAll) EXPECT_EQ(ParseChoice<Detrend>(ChoiceName(d)), d);
  try {
    ParseChoiceOrThrow<Detrend>("median", "detrend");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "detrend must be one of {ls,huber,tukey,theil-sen}, got 'median'");
  }
}

TEST(LineFitTest, EveryMethodRecoversACleanLine) {
  std::vector<double> x, z, scratch;
  for (int i = 0; i < 40; ++i) {
    x.push_back(0.3 + 0.001 * i);
    z.push_back(0.02 - 0.4 * x.back());
  }
  for (Detrend d : kAll) {
    const LineFit f = FitLine(x, z, d, scratch);
    ASSERT_TRUE(f.ok);
    EXPECT_NEAR(f.b, -0.4, 1e-9) << ChoiceName(d);
    EXPECT_NEAR(f.a, 0.02, 1e-9) << ChoiceName(d);
  }
}

// A line z = 0.01 + 0.05 x with 4 of 60 samples thrown 20 mm off (an occluded stripe row
// that lands elsewhere): robust fits detrend the inliers to ~0, least squares does not.
TEST(LineFitTest, RobustFitsIgnoreGrossOutliers) {
  std::vector<double> x, z, scratch;
  for (int i = 0; i < 60; ++i) {
    x.push_back(0.001 * i);
    z.push_back(0.01 + 0.05 * x.back());
  }
  for (int i : {3, 17, 41, 55}) z[i] += (i % 2 ? 0.02 : 0.015);
  const auto inlier_rms = [&](const LineFit& f) {
    double s = 0;
    int m = 0;
    for (int i = 0; i < 60; ++i) {
      if (i == 3 || i == 17 || i == 41 || i == 55) continue;
      const double r = z[i] - f.a - f.b * x[i];
      s += r * r;
      ++m;
    }
    return std::sqrt(s / m);
  };
  const LineFit ls = FitLine(x, z, Detrend::kLeastSquares, scratch);
  EXPECT_GT(inlier_rms(ls), 5e-4);  // pulled by the outliers
  for (Detrend d : kRobust) {
    const LineFit f = FitLine(x, z, d, scratch);
    ASSERT_TRUE(f.ok);
    EXPECT_LT(inlier_rms(f), 1e-7) << ChoiceName(d);
    EXPECT_NEAR(f.b, 0.05, 1e-5) << ChoiceName(d);
  }
}

// With Gaussian noise and 10 % outliers the robust slopes stay near the truth.
TEST(LineFitTest, RobustSlopesUnderNoiseAndOutliers) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 0.0005);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x, z, scratch;
  for (int i = 0; i < 200; ++i) {
    x.push_back(0.001 * i);
    double v = -0.002 + 0.1 * x.back() + g(rng);
    if (u(rng) < 0.1) v += 0.03 + 0.02 * u(rng);  // one-sided gross errors
    z.push_back(v);
  }
  const LineFit ls = FitLine(x, z, Detrend::kLeastSquares, scratch);
  EXPECT_GT(std::abs(ls.a + 0.002), 0.002);
  for (Detrend d : kRobust) {
    const LineFit f = FitLine(x, z, d, scratch);
    EXPECT_NEAR(f.b, 0.1, 0.003) << ChoiceName(d);
    EXPECT_NEAR(f.a, -0.002, 0.0005) << ChoiceName(d);
  }
}

TEST(LineFitTest, SkipsNanAndReportsDegenerateInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> scratch;
  std::vector<double> x{0.0, 1.0, 2.0, 3.0}, z{1.0, nan, 5.0, 7.0};
  for (Detrend d : kAll) {
    const LineFit f = FitLine(x, z, d, scratch);
    ASSERT_TRUE(f.ok);
    EXPECT_NEAR(f.b, 2.0, 1e-12);
    EXPECT_NEAR(f.a, 1.0, 1e-12);
  }
  std::vector<double> same_x{2.0, 2.0, 2.0}, zz{1.0, 2.0, 3.0};
  for (Detrend d : kAll) EXPECT_FALSE(FitLine(same_x, zz, d, scratch).ok) << ChoiceName(d);
  EXPECT_FALSE(
      FitLine(std::vector<double>{1.0}, std::vector<double>{1.0}, Detrend::kHuber, scratch).ok);
}

}  // namespace
}  // namespace roughscan::core
