// The closed loop's robust frame average (core/navigation/ground_roughness.hpp) against the
// plain mean computed here, on seeded frame variances drawn as the simulator's dirt and gravel
// frames scatter (development seeds 101, 102 in sun: dirt frames 0.7-2.0 mm at 100 mm, about
// 1.1 mm median) with frames of false stripe centres (4-13 mm) mixed in.
#include "core/navigation/ground_roughness.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/measure/running_average.hpp"

namespace roughscan::core {
namespace {

constexpr double kThresholdM = 0.004;  // navigation.roughness_threshold_m

// Variances of `n` frames whose std is log-normal around `median_std_m` (log sd 0.25, the
// development seeds' dirt frames).
std::vector<double> Frames(int n, double median_std_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> log_std(std::log(median_std_m), 0.25);
  std::vector<double> v;
  for (int i = 0; i < n; ++i) {
    const double s = std::exp(log_std(rng));
    v.push_back(s * s);
  }
  return v;
}

double MeanStd(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return std::sqrt(sum / v.size());
}

TEST(RobustFrameAverageTest, WithoutOutliersItIsThePipelinesRunningAverage) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<double> v = Frames(35, 0.0011, seed);
    RobustFrameAverage robust(20);
    RunningAverage plain(20, 1);
    for (double x : v) {
      robust.Add(x);
      plain.Add(std::vector<double>{x});
    }
    std::vector<double> mean(1);
    plain.Mean(mean);
    EXPECT_EQ(robust.count(), 20);
    EXPECT_EQ(robust.Rejected(), 0) << seed;
    EXPECT_NEAR(robust.StdM(), std::sqrt(mean[0]), 1e-15);
    EXPECT_NEAR(robust.PlainStdM(), std::sqrt(mean[0]), 1e-15);
  }
}

TEST(RobustFrameAverageTest, DirtWithFramesOfFalseCentresStaysTraversable) {
  // 20 dirt frames, four of them false-centre frames (13.2, 8.6, 7.2 and 4.7 mm: the ones of
  // development seed 101's first two drives in sun, frames 341, 28, 34, 347): the plain mean
  // reads rough, the robust one the dirt.
  std::vector<double> v = Frames(20, 0.0011, 7);
  const std::vector<double> clean = v;
  const int at[4] = {2, 8, 14, 17};
  const double false_std_m[4] = {0.0132, 0.0086, 0.0072, 0.0047};
  for (int i = 0; i < 4; ++i) v[at[i]] = false_std_m[i] * false_std_m[i];
  RobustFrameAverage robust(20);
  for (double x : v) robust.Add(x);
  EXPECT_GT(robust.PlainStdM(), kThresholdM);
  EXPECT_EQ(robust.Rejected(), 4);
  std::vector<double> without;
  for (int i = 0; i < 20; ++i)
    if (i != at[0] && i != at[1] && i != at[2] && i != at[3]) without.push_back(clean[i]);
  EXPECT_NEAR(robust.StdM(), MeanStd(without), 1e-15);
  EXPECT_LT(robust.StdM(), 0.5 * kThresholdM);
  EXPECT_NEAR(robust.StdM(), MeanStd(clean), 0.15 * MeanStd(clean));
}

TEST(RobustFrameAverageTest, GravelStaysRoughAndAMostlyRoughWindowIsRough) {
  // Gravel frames (6 mm median, the same log scatter) read rough with or without outliers.
  RobustFrameAverage robust(20);
  for (double x : Frames(20, 0.006, 11)) robust.Add(x);
  EXPECT_GT(robust.StdM(), kThresholdM);
  EXPECT_NEAR(robust.StdM(), robust.PlainStdM(), 0.05 * robust.PlainStdM());
  // The stripe runs from dirt onto gravel: once 11 of the 20 frames are gravel, the window
  // is rough (the median is the majority's; the dirt frames are then the outliers).
  robust.Reset();
  EXPECT_EQ(robust.count(), 0);
  EXPECT_TRUE(std::isnan(robust.StdM()));
  for (double x : Frames(9, 0.0011, 12)) robust.Add(x);
  for (double x : Frames(11, 0.006, 13)) robust.Add(x);
  EXPECT_GT(robust.StdM(), kThresholdM);
}

TEST(RobustFrameAverageTest, TheWindowForgetsAnOutlierAfterKFrames) {
  RobustFrameAverage robust(5);
  robust.Add(1e-4);  // one false-centre frame among identical ones
  for (int i = 0; i < 4; ++i) robust.Add(1e-6);
  EXPECT_EQ(robust.Rejected(), 1);
  EXPECT_NEAR(robust.StdM(), 1e-3, 1e-15);
  robust.Add(2e-6);  // pushes the outlier out; 2e-6 is within e^0.75 of the median
  EXPECT_EQ(robust.Rejected(), 0);
  EXPECT_NEAR(robust.StdM(), std::sqrt(6e-6 / 5), 1e-15);
  robust.Add(std::nan(""));
  EXPECT_EQ(robust.count(), 5);
  EXPECT_THROW(RobustFrameAverage(0), std::invalid_argument);
}

}  // namespace
}  // namespace roughscan::core
