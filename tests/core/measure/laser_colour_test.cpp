#include "core/measure/laser_colour.hpp"

#include <gtest/gtest.h>

#include "core/measure/exposure_control.hpp"

namespace roughscan::core {
namespace {

constexpr std::array<bool, 3> kRgb{true, true, true};

// Sunlit mulch under a low sun, as the simulator renders it (issue 22): dark shadow at
// (R, G, B) = (20, 16, 11) DN, one brown chip face per row clipped in red, (255, 200, 150),
// 12 px wide, at a column that moves from row to row.
cv::Mat LowSunChips(int rows, int cols) {
  cv::Mat bgr(rows, cols, CV_8UC3, cv::Scalar(11, 16, 20));
  for (int r = 0; r < rows; ++r)
    bgr(cv::Rect((29 * r) % (cols - 12), r, 12, 1)).setTo(cv::Scalar(150, 200, 255));
  return bgr;
}

TEST(LaserColourTest, SignalIsRedAboveTheBrightestOtherMeteredChannel) {
  const cv::Vec3b px[3] = {{10, 40, 200}, {200, 40, 10}, {150, 200, 255}};  // BGR
  std::vector<double> s;
  LaserColourRow(px, 3, kRgb, s);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0], 160.0);                         // 200 - max(40, 10)
  EXPECT_EQ(s[1], 0.0);                           // blue pixel
  EXPECT_EQ(s[2], 55.0);                          // brown chip: 255 - 200
  LaserColourRow(px, 3, {true, false, true}, s);  // green not metered
  EXPECT_EQ(s[0], 190.0);
  EXPECT_TRUE(LaserColourMetered(kRgb));
  EXPECT_FALSE(LaserColourMetered({true, false, false}));  // behind a band-pass filter
  EXPECT_FALSE(LaserColourMetered({false, true, true}));
  // Laser-red: R - max(G, B) >= 0.4 R. The chip (55 / 255 = 0.22) is not; the stripe is.
  EXPECT_TRUE(LaserRed(px[0], kRgb));
  EXPECT_FALSE(LaserRed(px[2], kRgb));
  EXPECT_FALSE(LaserRed(cv::Vec3b(0, 0, 0), kRgb));
}

TEST(LaserColourTest, MeterTakesNoSunlitChipForTheStripe) {
  // Chips alone (a dimmed laser shows no stripe): by brightness every row has a "stripe"
  // clipped at full scale, which made the exposure loop dim the laser to its floor.
  const cv::Mat chips = LowSunChips(60, 160);
  ExposureMeasurement red_only;
  MeterStripe(chips, {true, false, false}, red_only);
  EXPECT_EQ(red_only.stripe_rows, 1.0);
  EXPECT_EQ(red_only.stripe_saturated_rows, 1.0);
  ExposureMeasurement m;
  MeterStripe(chips, kRgb, m);
  EXPECT_EQ(m.stripe_rows, 0.0);
  // The laser on: a stripe 3 px wide at column 80, (180, 30, 20), dimmer than the chips.
  cv::Mat lit = chips.clone();
  for (int r = 0; r < lit.rows; ++r) lit(cv::Rect(80, r, 3, 1)).setTo(cv::Scalar(20, 30, 180));
  ExposureMeasurement s;
  MeterStripe(lit, kRgb, s);
  EXPECT_EQ(s.stripe_rows, 1.0);
  EXPECT_EQ(s.stripe_saturated_rows, 0.0);  // the stripe's peak, not the clipped chip
  EXPECT_NEAR(s.stripe_peak_level, 180.0 / 255.0, 1e-12);
  EXPECT_NEAR(s.stripe_width_px, 3.0, 1e-12);
  EXPECT_NEAR(s.background_level, 20.0 / 255.0, 1e-12);  // the brightness median
}

}  // namespace
}  // namespace roughscan::core
