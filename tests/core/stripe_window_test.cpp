// Auto stripe windows from the calibration: they hold the stripe at every height within
// ±max_height_m on every row, and several planes get disjoint windows.
#include "core/stripe_window.hpp"

#include <gtest/gtest.h>

#include "core/triangulation.hpp"

namespace roughscan::core {
namespace {

TEST(StripeWindowTest, AutoWindowHoldsTheHeightRange) {
  const Calibration c = DefaultCalibration();
  const auto windows = AutoStripeWindows(c, 0.06);
  ASSERT_EQ(windows.size(), 1u);
  const cv::Rect w = windows[0];
  EXPECT_EQ(w.y, 0);
  EXPECT_EQ(w.height, 240);
  const Triangulator tri(c, 0, TriangulationMode::kExact);
  for (int row = 0; row < 240; row += 17)
    for (double h : {-0.06, -0.03, 0.0, 0.03, 0.06}) {
      const double u = tri.ColumnForHeight(row, h);
      EXPECT_GE(u, w.x + 1) << row << " " << h;
      EXPECT_LE(u, w.x + w.width - 2) << row << " " << h;
    }
  // And not much more: +-60 mm is about 100 px of the 320.
  EXPECT_LT(w.width, 130);
  // A smaller range gives a narrower window.
  EXPECT_LT(AutoStripeWindows(c, 0.02)[0].width, w.width / 2);
}

TEST(StripeWindowTest, SeveralPlanesGetDisjointWindows) {
  const Calibration c = DefaultCalibration(320, 240, 450, 3, 0.03);
  const auto windows = AutoStripeWindows(c, 0.06);
  ASSERT_EQ(windows.size(), 3u);
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) EXPECT_TRUE((windows[i] & windows[j]).empty()) << i << j;
  // Each window still holds its own plane's ground column on the middle row.
  for (int p = 0; p < 3; ++p) {
    const double u0 = Triangulator(c, p, TriangulationMode::kExact).GroundColumn(120);
    EXPECT_GT(u0, windows[p].x);
    EXPECT_LT(u0, windows[p].x + windows[p].width);
  }
}

TEST(StripeWindowTest, ParsesAndClipsExplicitWindows) {
  EXPECT_EQ(ParseStripeWindow("100,0,60,240", {320, 240}), cv::Rect(100, 0, 60, 240));
  EXPECT_EQ(ParseStripeWindow("300,10,60,500", {320, 240}), cv::Rect(300, 10, 20, 230));
  try {
    ParseStripeWindow("319,0,60,10", {320, 240});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(
        e.what(),
        "stripe window '319,0,60,10' leaves less than 3x1 pixels inside the 320x240 image");
  }
  EXPECT_THROW(ParseStripeWindow("1,2,3", {320, 240}), std::invalid_argument);
}

}  // namespace
}  // namespace roughscan::core
