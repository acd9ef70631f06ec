// The occlusion correction's pieces: rows without a height counted over the measured
// frames' profiles, and the factor 1 + gain f (docs/roughness.md, "Occlusion correction").
#include "core/measure/occlusion_correction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace roughscan::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(OcclusionCorrectionTest, CountsTheMissingRowsOfMeasuredFramesOnly) {
  MissingRows count;
  EXPECT_TRUE(std::isnan(count.Fraction()));  // nothing counted yet
  FrameResult frame;
  frame.has_measurement = true;
  frame.profiles.resize(2);
  frame.profiles[0].height_m = {0.0, kNaN, 0.001, kNaN};
  frame.profiles[1].height_m = {0.0, 0.002, 0.001, std::numeric_limits<double>::infinity()};
  CountMissingRows(frame, count);
  EXPECT_EQ(count.rows, 8);
  EXPECT_EQ(count.missing, 3);  // two NaN and one infinite height
  // Not counted: a frame without a measurement, and one that opened a differencing chain.
  FrameResult none = frame;
  none.has_measurement = false;
  CountMissingRows(none, count);
  FrameResult first = frame;
  first.first_of_chain = true;
  CountMissingRows(first, count);
  EXPECT_EQ(count.rows, 8);
  EXPECT_DOUBLE_EQ(count.Fraction(), 3.0 / 8.0);
}

TEST(OcclusionCorrectionTest, FactorIsOnePlusGainTimesTheFraction) {
  EXPECT_DOUBLE_EQ(OcclusionFactor(0.25, 2.0), 1.5);
  EXPECT_DOUBLE_EQ(OcclusionFactor(0.25, 0.0), 1.0);  // off
  EXPECT_DOUBLE_EQ(OcclusionFactor(kNaN, 2.0), 1.0);  // no row counted: no correction
  EXPECT_DOUBLE_EQ(OcclusionFactor(0.0, 2.0), 1.0);   // nothing missing
}

}  // namespace
}  // namespace roughscan::core
