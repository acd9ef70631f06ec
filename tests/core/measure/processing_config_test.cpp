#include "core/measure/processing_config.hpp"

#include <gtest/gtest.h>

#include "tests/core/base/choice_round_trip.hpp"

namespace roughscan::core {
namespace {

// Every processing choice's table round-trips, with the spellings scenario files and
// reports use (docs/scenarios.md).
TEST(ProcessingConfigTest, ChoiceTablesRoundTripWithTheScenarioSpellings) {
  testing::ExpectChoiceTableRoundTrips<Detrend>();
  testing::ExpectChoiceTableRoundTrips<WindowVariance>();
  testing::ExpectChoiceTableRoundTrips<Extraction>();
  testing::ExpectChoiceTableRoundTrips<TriangulationMode>();
  testing::ExpectChoiceTableRoundTrips<StripeSignal>();
  testing::ExpectChoiceTableRoundTrips<MotionChannel>();
  testing::ExpectChoiceTableRoundTrips<Despike>();
  EXPECT_EQ(ChoiceList<Detrend>(), "ls|huber|tukey|theil-sen");
  EXPECT_EQ(ChoiceList<WindowVariance>(), "mean-square|mad");
  EXPECT_EQ(ChoiceList<Extraction>(), "max|parabola|gaussian|centroid|flanks|cog|steger|apex");
  EXPECT_EQ(ChoiceList<TriangulationMode>(), "exact|linear");
  EXPECT_EQ(ChoiceList<StripeSignal>(), "red|red-green");
  EXPECT_EQ(ChoiceList<MotionChannel>(), "auto|green|red");
  EXPECT_EQ(ChoiceList<Despike>(), "none|hampel");
}

TEST(ProcessingConfigTest, DefaultsAreThePapersMethod) {
  const ProcessingConfig pc;
  EXPECT_EQ(ChoiceName(pc.detrend), "ls");
  EXPECT_EQ(ChoiceName(pc.window_variance), "mean-square");
  EXPECT_EQ(ChoiceName(pc.extraction), "max");
  EXPECT_EQ(ChoiceName(pc.triangulation), "exact");
  EXPECT_EQ(ChoiceName(pc.stripe_signal), "red");
  EXPECT_EQ(ChoiceName(pc.motion_channel), "auto");
  EXPECT_EQ(ChoiceName(pc.despike), "none");
}

}  // namespace
}  // namespace roughscan::core
