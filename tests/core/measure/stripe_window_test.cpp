// Auto stripe windows from the calibration: they hold the stripe at every height within
// ±max_height_m on every row, and several planes get disjoint windows.
#include "core/measure/stripe_window.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "core/measure/triangulation.hpp"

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

// The height band a plane's window holds on `row`: the heights whose stripe column lies
// inside the window, searched in 0.5 mm steps outward from the ground.
std::pair<double, double> HeightBand(const Calibration& c, int plane, const cv::Rect& w, int row) {
  const Triangulator tri(c, plane, TriangulationMode::kExact);
  const auto inside = [&](double h) {
    const double u = tri.ColumnForHeight(row, h);
    return std::isfinite(u) && u >= w.x && u <= w.x + w.width - 1;
  };
  double lo = 0.0, hi = 0.0;
  while (lo > -0.2 && inside(lo - 0.0005)) lo -= 0.0005;
  while (hi < 0.2 && inside(hi + 0.0005)) hi += 0.0005;
  return {lo, hi};
}

TEST(StripeWindowTest, DefaultSpacingLeavesEachOfThreePlanesAUsefulHeightBand) {
  // 30 mm spacing leaves each plane about +-7..12 mm, less than the relief of the shipped
  // surfaces; the default 80 mm spacing leaves at least +-20 mm on every row.
  const Calibration tight = DefaultCalibration(320, 240, 450, 3, 0.03);
  const Calibration def = DefaultCalibration(320, 240, 450, 3);
  const auto tight_w = AutoStripeWindows(tight, 0.06);
  const auto def_w = AutoStripeWindows(def, 0.06);
  for (int p = 0; p < 3; ++p)
    for (int row : {0, 120, 239}) {
      const auto [lo, hi] = HeightBand(def, p, def_w[p], row);
      EXPECT_LE(lo, -0.020) << "plane " << p << " row " << row;
      EXPECT_GE(hi, 0.020) << "plane " << p << " row " << row;
      const auto [tlo, thi] = HeightBand(tight, p, tight_w[p], row);
      EXPECT_LT(std::min(-tlo, thi), 0.015) << "plane " << p << " row " << row;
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

// Two planes whose stripes cannot be told apart are refused with a line naming both planes:
// the same plane twice (coincide), and a plane turned about the vertical so that its
// ground line crosses the other's inside the image (cross). Parallel planes 80 mm apart
// and a plane nearer the camera (laser_ahead_m) pass.
TEST(StripeWindowTest, PlanesThatCoincideOrCrossInTheImageAreRefused) {
  Calibration same = DefaultCalibration();
  same.lasers.push_back(same.lasers[0]);
  try {
    AutoStripeWindows(same, 0.06);
    ADD_FAILURE() << "coinciding planes accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind("laser planes 0 and 1 coincide inside the image (row 0", 0), 0u)
        << e.what();
  }
  // Plane 1: x = 0.27 + 0.1 y in the robot frame (turned 5.7 degrees), which meets plane
  // 0 (x = 0.27) on y = 0, the middle image row.
  Calibration crossing = DefaultCalibration();
  const Eigen::Isometry3d camera_from_robot = crossing.robot_from_camera.inverse();
  LaserPlane turned = crossing.lasers[0];
  const Eigen::Vector3d n_robot = Eigen::Vector3d(1, -0.1, 0).normalized();
  turned.normal_camera = camera_from_robot.linear() * n_robot;
  turned.offset_m = 0.27 * n_robot.x() - n_robot.dot(crossing.robot_from_camera.translation());
  crossing.lasers.push_back(turned);
  try {
    CheckPlanesApart(crossing);
    ADD_FAILURE() << "crossing planes accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.rfind("laser planes 0 and 1 c", 0) == 0) << what;
    EXPECT_NE(what.find("inside the image (row 1"), std::string::npos) << what;  // rows 1xx
  }
  EXPECT_NO_THROW(CheckPlanesApart(DefaultCalibration(320, 240, 450, 2, 0.08)));
  EXPECT_NO_THROW(AutoStripeWindows(DefaultCalibration(320, 240, 450, 2, 0.08, 0.17), 0.06));
}

}  // namespace
}  // namespace roughscan::core
