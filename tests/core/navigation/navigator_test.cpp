#include "core/navigation/navigator.hpp"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

#include "tests/core/navigation/paint_map.hpp"

namespace roughscan::core {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A map painted cell by cell from a function of the world point (NaN leaves it unseen).
TraversabilityMap Paint(const std::function<double(double, double)>& f) {
  return test::PaintMap(-1, -4, 6, 4, f);
}

// A straight band of traversable ground of `width` through the origin at `bearing`.
double Band(double x, double y, double bearing, double width) {
  const double across = -std::sin(bearing) * x + std::cos(bearing) * y;
  return std::abs(across) < 0.5 * width ? 1.0 : 0.0;
}

TEST(NavigatorTest, HeadsDownTheMiddleOfAPathToTheLeft) {
  for (double bearing_deg : {-25.0, 0.0, 12.0, 30.0}) {
    const TraversabilityMap map =
        Paint([&](double x, double y) { return Band(x, y, bearing_deg * kDeg, 1.0); });
    Navigator nav({});
    const NavigationDecision d = nav.Decide(map, Pose2{0, 0, 0});
    ASSERT_EQ(d.kind, NavigationDecision::Kind::kDrive) << bearing_deg;
    EXPECT_NEAR(d.heading_change_rad / kDeg, bearing_deg, 3.0);
    EXPECT_NEAR(d.distance_m, 1.5, 1e-12);
    EXPECT_GT(d.patch_score, 0.85);
  }
}

TEST(NavigatorTest, HeadingIsRelativeToThePose) {
  // The same band seen from a robot already turned 20 degrees left: turn back right.
  const TraversabilityMap map = Paint([](double x, double y) { return Band(x, y, 0.0, 1.0); });
  const NavigationDecision d = Navigator({}).Decide(map, Pose2{0, 0, 20 * kDeg});
  ASSERT_EQ(d.kind, NavigationDecision::Kind::kDrive);
  EXPECT_NEAR(d.heading_change_rad / kDeg, -20.0, 3.0);
}

TEST(NavigatorTest, RejectsAGapNarrowerThanTheRobot) {
  // Traversable everywhere but a strip 0.4 m wide straight ahead (robot 0.4 + 2 x 0.1).
  const TraversabilityMap narrow =
      Paint([](double x, double y) { return (std::abs(y) < 0.2 && x > 0) ? 1.0 : 0.0; });
  const NavigationDecision d = Navigator({}).Decide(narrow, Pose2{0, 0, 0});
  EXPECT_EQ(d.kind, NavigationDecision::Kind::kRotate);
}

TEST(NavigatorTest, RotatesTowardTheMorePromisingSide) {
  // Nothing traversable ahead; some traversable ground far to the right (bearing -70).
  const TraversabilityMap map = Paint([](double x, double y) {
    const double bearing = std::atan2(y, x);
    return std::abs(bearing + 70 * kDeg) < 15 * kDeg ? 1.0 : 0.0;
  });
  const NavigationDecision d = Navigator({}).Decide(map, Pose2{0, 0, 0});
  ASSERT_EQ(d.kind, NavigationDecision::Kind::kRotate);
  EXPECT_NEAR(d.heading_change_rad / kDeg, -30.0, 1e-9);
  // Mirror it: rotate left.
  const TraversabilityMap mirrored = Paint([](double x, double y) {
    const double bearing = std::atan2(y, x);
    return std::abs(bearing - 70 * kDeg) < 15 * kDeg ? 1.0 : 0.0;
  });
  EXPECT_NEAR(Navigator({}).Decide(mirrored, Pose2{0, 0, 0}).heading_change_rad / kDeg, 30.0, 1e-9);
}

TEST(NavigatorTest, UntraversableGroundIsNoPromiseHoweverMuchIsSeen) {
  // Left: a wide field of ground believed untraversable or unknown (0.3); right: a narrow
  // band of traversable ground. Nothing qualifies ahead; the robot must turn right.
  const TraversabilityMap map = Paint([](double x, double y) {
    if (x <= 0) return std::nan("");
    const double bearing = std::atan2(y, x);
    if (bearing > 10 * kDeg) return 0.3;
    return std::abs(bearing + 50 * kDeg) < 5 * kDeg ? 1.0 : std::nan("");
  });
  const NavigationDecision d = Navigator({}).Decide(map, Pose2{0, 0, 0});
  ASSERT_EQ(d.kind, NavigationDecision::Kind::kRotate);
  EXPECT_NEAR(d.heading_change_rad / kDeg, -30.0, 1e-9);
  const auto [left, right] = Navigator({}).SidePromise(map, Pose2{0, 0, 0});
  EXPECT_EQ(left, 0.0);
  EXPECT_GT(right, 0.0);
}

TEST(NavigatorTest, ASearchKeepsItsDirection) {
  // Traversable ground on both sides, more of it on the right: a fresh decision turns
  // right, but a search that has just turned left goes on turning left.
  const TraversabilityMap map = Paint([](double x, double y) {
    const double bearing = std::atan2(y, x);
    if (std::abs(bearing - 60 * kDeg) < 5 * kDeg) return 1.0;
    if (std::abs(bearing + 60 * kDeg) < 20 * kDeg) return 1.0;
    return 0.0;
  });
  Navigator nav({});
  EXPECT_NEAR(nav.Decide(map, Pose2{0, 0, 0}).heading_change_rad / kDeg, -30.0, 1e-9);
  EXPECT_NEAR(nav.Decide(map, Pose2{0, 0, 0}, 30 * kDeg).heading_change_rad / kDeg, 30.0, 1e-9);
  // With nothing traversable left of it, the search reverses.
  const TraversabilityMap right_only = Paint([](double x, double y) {
    return std::abs(std::atan2(y, x) + 60 * kDeg) < 20 * kDeg ? 1.0 : 0.0;
  });
  EXPECT_NEAR(nav.Decide(right_only, Pose2{0, 0, 0}, 30 * kDeg).heading_change_rad / kDeg, -30.0,
              1e-9);
}

TEST(NavigatorTest, APathFollowerDoesNotGoBack) {
  // The robot drove along +x (travel heading 0) and has searched left up to heading 80
  // degrees. The only traversable ground is the band it came along, behind it.
  const TraversabilityMap behind =
      Paint([](double x, double y) { return (x < 1.8 && std::abs(y) < 0.5) ? 1.0 : 0.0; });
  Navigator nav({});
  const Pose2 pose{2, 0, 80 * kDeg};
  // Turned to 140 degrees, the band behind qualifies at +40 (heading 180) unless the
  // travel direction rules it out.
  const Pose2 turned{2, 0, 140 * kDeg};
  EXPECT_EQ(nav.Decide(behind, turned).kind, NavigationDecision::Kind::kDrive);
  EXPECT_EQ(nav.Decide(behind, turned, 30 * kDeg, 0.0).kind, NavigationDecision::Kind::kRotate);
  // Going on left would pass 90 degrees from the travel direction: jump to heading -30.
  const NavigationDecision d = nav.Decide(behind, pose, 30 * kDeg, 0.0);
  ASSERT_EQ(d.kind, NavigationDecision::Kind::kRotate);
  EXPECT_NEAR(d.heading_change_rad / kDeg, -110.0, 1e-9);
}

TEST(NavigatorTest, UnseenGroundDoesNotQualify) {
  const TraversabilityMap map = Paint([](double, double) { return std::nan(""); });
  const PatchScore s = Navigator({}).ScorePatch(map, Pose2{0, 0, 0}, 0.0);
  EXPECT_EQ(s.known_fraction, 0.0);
  EXPECT_FALSE(s.qualifies);
}

}  // namespace
}  // namespace roughscan::core
