// The Hampel spike test on stripe profiles: against hand-computed medians and MADs.
#include "core/measure/profile_despiker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace roughscan::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(ProfileDespikerTest, ReplacesAnIsolatedSpikeOnASmoothRampByTheNeighbourMedian) {
  // A ramp of 0.1 mm per row with one row 20 mm off: the neighbours' median is the ramp
  // value at that row (rows i-3..i+3 without i are symmetric about it).
  std::vector<double> z(40);
  for (int i = 0; i < 40; ++i) z[i] = 1e-4 * i;
  z[17] += 0.020;
  std::vector<double> scratch;
  EXPECT_EQ(DespikeProfile(z, {}, scratch), 1);
  EXPECT_NEAR(z[17], 1e-4 * 17, 1e-12);
  for (int i = 0; i < 40; ++i) {
    if (i != 17) {
      EXPECT_DOUBLE_EQ(z[i], 1e-4 * i) << "row " << i;
    }
  }
}

TEST(ProfileDespikerTest, KeepsStepsAndDeviationsBelowThreeFloors) {
  // A 10 mm step between two flat rocks persists over more than k rows: the median follows
  // it and nothing is replaced. A 3 mm bump (below t * floor = 3.6 mm) stays too.
  std::vector<double> z(30, 0.0);
  for (int i = 15; i < 30; ++i) z[i] = 0.010;
  z[5] = 0.003;
  const std::vector<double> before = z;
  std::vector<double> scratch;
  EXPECT_EQ(DespikeProfile(z, {}, scratch), 0);
  EXPECT_EQ(z, before);
}

// Reference rule for one row, written directly from the header's definition with full
// sorts: true when row i of `z` is a spike (and `median` is what replaces it).
bool ReferenceSpike(const std::vector<double>& z, int i, double& median) {
  std::vector<double> nb;
  for (int j = i - 3; j <= i + 3; ++j)
    if (j >= 0 && j < static_cast<int>(z.size()) && j != i) nb.push_back(z[j]);
  std::sort(nb.begin(), nb.end());
  const auto med = [](const std::vector<double>& v) {
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  median = med(nb);
  std::vector<double> dev;
  for (double v : nb) dev.push_back(std::abs(v - median));
  std::sort(dev.begin(), dev.end());
  return std::abs(z[i] - median) > 3.0 * std::max(1.4826 * med(dev), 0.0012);
}

TEST(ProfileDespikerTest, OnRandomHeightsFollowsTheRuleAndReplacesFewRows) {
  // Occlusion-like profile: every row uniform in +-20 mm. The neighbourhood's robust sigma
  // is ~12 mm, so a row must lie ~36 mm from the median to qualify; the six-sample MAD is
  // itself noisy, so some rows do (about 8 % for this seed), far from the tens of per
  // cent weak-row rejection removes on grass. Each decision matches the reference rule.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.020, 0.020);
  std::vector<double> z(240);
  for (double& v : z) v = u(rng);
  const std::vector<double> before = z;
  std::vector<double> scratch;
  const int replaced = DespikeProfile(z, {}, scratch);
  EXPECT_LE(replaced, 24) << "at most 10 % of 240 rows";
  int expected = 0;
  for (int i = 0; i < static_cast<int>(z.size()); ++i) {
    double median = 0;
    const bool spike = ReferenceSpike(before, i, median);
    expected += spike;
    EXPECT_DOUBLE_EQ(z[i], spike ? median : before[i]) << "row " << i;
  }
  EXPECT_EQ(replaced, expected);
}

TEST(ProfileDespikerTest, MissingSamplesStayMissingAndThinNeighbourhoodsAreNotJudged) {
  // NaN rows are neither tested nor used; a row with fewer than k finite neighbours is
  // left alone even when it is far from them.
  std::vector<double> z = {0.0, kNaN, kNaN, kNaN, 0.05, kNaN, kNaN, kNaN, 0.0, 0.0};
  std::vector<double> scratch;
  EXPECT_EQ(DespikeProfile(z, {}, scratch), 0);
  EXPECT_TRUE(std::isnan(z[1]));
  EXPECT_DOUBLE_EQ(z[4], 0.05);
  // With neighbours on both sides it is judged: rows 2..6 finite around a 50 mm spike.
  std::vector<double> w = {0.0, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0};
  EXPECT_EQ(DespikeProfile(w, {}, scratch), 1);
  EXPECT_DOUBLE_EQ(w[4], 0.0);
}

TEST(ProfileDespikerTest, UsesTheMeasuredHeightsForEveryDecision) {
  // Two adjacent spikes of 30 mm on flat ground: each one's neighbourhood (k = 3) holds the
  // other spike and five flat rows, so the median is 0 and the MAD 0: both are replaced,
  // and the replacement of the first does not change the test of the second.
  std::vector<double> z(20, 0.0);
  z[9] = z[10] = 0.030;
  std::vector<double> scratch;
  EXPECT_EQ(DespikeProfile(z, {}, scratch), 2);
  EXPECT_DOUBLE_EQ(z[9], 0.0);
  EXPECT_DOUBLE_EQ(z[10], 0.0);
}

TEST(ProfileDespikerTest, RejectsBadOptionsNamingThem) {
  std::vector<double> z(10, 0.0), scratch;
  try {
    DespikeProfile(z, {.half_width_rows = 0}, scratch);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("half_width_rows must be >= 1, got 0"), std::string::npos);
  }
  EXPECT_THROW(DespikeProfile(z, {.threshold = 0.0}, scratch), std::invalid_argument);
  EXPECT_THROW(DespikeProfile(z, {.floor_m = -1.0}, scratch), std::invalid_argument);
}

}  // namespace
}  // namespace roughscan::core
