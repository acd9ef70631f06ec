// Running average over the last K frames, per scale, skipping NaN.
#include "core/measure/running_average.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

TEST(RunningAverageTest, MeanOfTheLastKFramesPerScale) {
  RunningAverage avg(3, 2);
  std::vector<double> out(2);
  avg.Mean(out);
  EXPECT_TRUE(std::isnan(out[0]));
  const double nan = std::nan("");
  avg.Add(std::vector<double>{1.0, nan});
  avg.Add(std::vector<double>{2.0, 10.0});
  avg.Mean(out);
  EXPECT_DOUBLE_EQ(out[0], 1.5);
  EXPECT_DOUBLE_EQ(out[1], 10.0);
  avg.Add(std::vector<double>{3.0, 20.0});
  avg.Add(std::vector<double>{4.0, 30.0});  // pushes out the first frame
  avg.Mean(out);
  EXPECT_DOUBLE_EQ(out[0], 3.0);
  EXPECT_DOUBLE_EQ(out[1], 20.0);
  EXPECT_EQ(avg.count(), 3);
  avg.Reset();
  EXPECT_EQ(avg.count(), 0);
  EXPECT_THROW(RunningAverage(0, 2), std::invalid_argument);
}

}  // namespace
}  // namespace roughscan::core
