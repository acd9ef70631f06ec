// Change points of a running-averaged curve: synthetic piecewise-constant variances with
// known edges, averaged over K frames exactly as the pipeline does, with and without noise.
#include "core/classify/change_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Trailing K-frame mean over the finite values (the first frames average fewer).
std::vector<double> TrailingMean(const std::vector<double>& s, int k) {
  std::vector<double> out(s.size(), kNaN);
  std::vector<double> kept;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s[i])) continue;
    kept.push_back(s[i]);
    const std::size_t n = std::min<std::size_t>(k, kept.size());
    double sum = 0;
    for (std::size_t j = kept.size() - n; j < kept.size(); ++j) sum += kept[j];
    out[i] = sum / n;
  }
  return out;
}

// A lawn (variance 4e-5) with a dirt path (1e-5) on frames [first, last); 1 cm per frame.
struct Crossing {
  std::vector<double> distance_m, variance;
};
Crossing MakeCrossing(int frames, int first, int last, double noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  Crossing c;
  for (int i = 0; i < frames; ++i) {
    c.distance_m.push_back(0.01 * i);
    const double level = (i >= first && i < last) ? 1e-5 : 4e-5;
    c.variance.push_back(level * std::exp(g(rng)));
  }
  return c;
}

TEST(ChangePointTest, FindsExactEdgesOfANoiselessAveragedStep) {
  // Edges between frames 49|50 and 79|80: at 0.495 m and 0.795 m. A threshold at the
  // midpoint of the averaged curve would lag by (K-1)/2 = 9.5 frames; the model does not.
  const Crossing c = MakeCrossing(130, 50, 80, 0.0, 1);
  const auto avg = TrailingMean(c.variance, 20);
  const ChangePointResult r =
      LocateChangePoints(c.distance_m, avg, {.edges = 2, .running_average_frames = 20});
  ASSERT_TRUE(r.found);
  ASSERT_EQ(r.edge_m.size(), 2u);
  EXPECT_NEAR(r.edge_m[0], 0.495, 1e-9);
  EXPECT_NEAR(r.edge_m[1], 0.795, 1e-9);
  EXPECT_EQ(r.edge_index[0], 50);
  EXPECT_EQ(r.edge_index[1], 80);
  ASSERT_EQ(r.level.size(), 3u);
  EXPECT_NEAR(r.level[0], 4e-5, 1e-12);
  EXPECT_NEAR(r.level[1], 1e-5, 1e-12);
  EXPECT_NEAR(r.level[2], 4e-5, 1e-12);
  EXPECT_NEAR(r.residual, 0.0, 1e-18);
}

TEST(ChangePointTest, LogFitOfPerFrameValuesLocatesNoisyEdgesWithinTwoFrames) {
  // 50 % log-normal scatter per frame (grass-like) on a 4:1 contrast: the log step fit of
  // the per-frame values puts both edges within 2 cm in at least 95 % of the seeds, and
  // does better in total than fitting the averaged model to the 20-frame curve (the
  // averaging correlates the noise, which ordinary least squares on the curve ignores).
  int within = 0;
  double error_per_frame = 0.0, error_averaged = 0.0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    const Crossing c = MakeCrossing(140, 55, 85, 0.5, 100 + t);
    const ChangePointResult r =
        LocateChangePoints(c.distance_m, c.variance, {.edges = 2, .log_values = true});
    ASSERT_TRUE(r.found);
    const double e0 = std::abs(r.edge_m[0] - 0.545), e1 = std::abs(r.edge_m[1] - 0.845);
    within += e0 <= 0.02 + 1e-9 && e1 <= 0.02 + 1e-9;
    error_per_frame += e0 + e1;
    const ChangePointResult a = LocateChangePoints(c.distance_m, TrailingMean(c.variance, 20),
                                                   {.edges = 2, .running_average_frames = 20});
    error_averaged += std::abs(a.edge_m[0] - 0.545) + std::abs(a.edge_m[1] - 0.845);
  }
  EXPECT_GE(within, 38) << within << " of " << trials;
  EXPECT_LT(error_per_frame, error_averaged);
}

TEST(ChangePointTest, AveragedFitOfAnOccludedEntryStaysNearThePathEdge) {
  // Entering a path from a lawn, the blades between camera and stripe keep hiding part of
  // the path for a while. The shape measured on the simulated crossing (seed 1,
  // docs/experiments.md): at the true edge (frame 50, 0.495 m) the per-frame std drops at
  // once from lawn level (33 mm) to about 22 mm, then ramps down to path level (3 mm)
  // over the next 11 frames; leaving the path (frame 80, 0.795 m) it steps back up at
  // once. 20 % log-normal scatter. The averaged model on the 20-frame variance curve keeps
  // both edges within the +-5 cm of the experiment (the first frames of the ramp carry
  // most of the drop in variance); the log fit of the per-frame values puts the first
  // edge late by more than that on average (on the log scale the ramp's middle weighs as
  // much as its start).
  int averaged_within = 0;
  double per_frame_error = 0.0;
  const int trials = 30;
  for (int t = 0; t < trials; ++t) {
    std::mt19937_64 rng(500 + t);
    std::normal_distribution<double> g(0.0, 0.2);
    std::vector<double> d, v;
    for (int i = 0; i < 130; ++i) {
      double std_m = 0.033;
      if (i >= 50 && i < 80) std_m = i >= 61 ? 0.003 : 0.022 - 0.0013 * (i - 50);
      d.push_back(0.01 * i);
      v.push_back(std_m * std_m * std::exp(g(rng)));
    }
    const ChangePointResult a =
        LocateChangePoints(d, TrailingMean(v, 20), {.edges = 2, .running_average_frames = 20});
    const ChangePointResult p = LocateChangePoints(d, v, {.edges = 2, .log_values = true});
    ASSERT_TRUE(a.found && p.found);
    averaged_within += std::abs(a.edge_m[0] - 0.495) <= 0.05 + 1e-9 &&
                       std::abs(a.edge_m[1] - 0.795) <= 0.05 + 1e-9;
    per_frame_error += p.edge_m[0] - 0.495;
  }
  EXPECT_GE(averaged_within, 29) << averaged_within << " of " << trials;
  EXPECT_GT(per_frame_error / trials, 0.05);  // a late first edge on average
}

TEST(ChangePointTest, SkipsUnmeasuredFramesLikeTheRunningAverage) {
  // Every 7th frame has no measurement: the average skips it, and so must the model.
  Crossing c = MakeCrossing(130, 40, 75, 0.0, 2);
  for (std::size_t i = 3; i < c.variance.size(); i += 7) c.variance[i] = kNaN;
  const auto avg = TrailingMean(c.variance, 10);
  const ChangePointResult r =
      LocateChangePoints(c.distance_m, avg, {.edges = 2, .running_average_frames = 10});
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.edge_m[0], 0.395, 1e-9);
  EXPECT_NEAR(r.edge_m[1], 0.745, 1e-9);
}

TEST(ChangePointTest, OneEdgeAndTooShortInput) {
  Crossing c = MakeCrossing(60, 25, 60, 0.0, 3);
  const auto avg = TrailingMean(c.variance, 5);
  const ChangePointResult r =
      LocateChangePoints(c.distance_m, avg, {.edges = 1, .running_average_frames = 5});
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.edge_m[0], 0.245, 1e-9);
  const std::vector<double> few{1, 2, 3}, fv{1e-5, 2e-5, 3e-5};
  EXPECT_FALSE(LocateChangePoints(few, fv, {.edges = 2}).found);
  EXPECT_THROW(LocateChangePoints(few, std::vector<double>{1.0}, {}), std::invalid_argument);
  EXPECT_THROW(LocateChangePoints(few, fv, {.edges = 3}), std::invalid_argument);
  EXPECT_THROW(LocateChangePoints(few, fv, {.running_average_frames = 20, .log_values = true}),
               std::invalid_argument);
}

TEST(ChangePointTest, LabelEdgesAreHalfWayBetweenFramesOfDifferentClass) {
  const std::vector<double> d{0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  const std::vector<int> label{3, 3, -1, 2, 2, 3};
  const auto e = LabelEdges(d, label);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0], 0.2, 1e-12);  // between 0.1 (3) and 0.3 (2), the unlabelled frame skipped
  EXPECT_NEAR(e[1], 0.45, 1e-12);
}

}  // namespace
}  // namespace roughscan::core
