#include "core/navigation/path_follower.hpp"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

#include "tests/core/navigation/paint_map.hpp"

namespace roughscan::core {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// A map painted cell by cell from a function of the world point (NaN leaves it unseen).
TraversabilityMap Paint(const std::function<double(double, double)>& f) {
  return test::PaintMap(-4, -4, 8, 8, f);
}

// A left bend: the annulus of centre-line radius r and `width` about (0, r), so that the
// robot at the origin heading +x stands on its centre line; untraversable elsewhere.
double Bend(double x, double y, double r, double width) {
  return std::abs(std::hypot(x, y - r) - r) < 0.5 * width ? 1.0 : 0.0;
}

TEST(PathFollowerTest, TracesTheCentreOfABend) {
  // Every traced point lies on the true centre line (circle of radius r) within a cell.
  for (double r : {1.0, 2.0, 5.0}) {
    const TraversabilityMap map = Paint([&](double x, double y) { return Bend(x, y, r, 0.8); });
    const CentreLine line = TraceCentreLine(map, Pose2{0, 0, 0}, {});
    ASSERT_GT(line.points.size(), 15u) << r;
    for (const Eigen::Vector2d& p : line.points)
      EXPECT_NEAR(std::hypot(p.x(), p.y() - r), r, 0.06) << "r " << r << " at " << p.transpose();
    // The traced bend radius sets the lookahead (0.4-1 m): a 1 m bend reads 0.75-1.3 m,
    // wider ones at least 1 m (their sagitta is near the half-cell jitter of the centres).
    if (r == 1.0)
      EXPECT_NEAR(line.bend_radius_m, 1.0, 0.3);
    else
      EXPECT_GT(line.bend_radius_m, 1.0) << r;
    EXPECT_GT(line.end_bearing_rad, 0.0);  // it bends left
  }
}

// Closed loop: unicycle kinematics at 10 Hz under the pursuit command, re-traced each
// step; returns the largest distance from the true centre line over `seconds`, and the
// angle travelled around the bend's centre.
struct LoopResult {
  double max_cross_track_m = 0.0;
  double swept_rad = 0.0;
  bool always_ok = true;
};
LoopResult FollowBend(double r, double width, Pose2 pose, double seconds) {
  const TraversabilityMap map = Paint([&](double x, double y) { return Bend(x, y, r, width); });
  const PathFollowerOptions options;
  LoopResult result;
  const double dt = 0.1;
  double previous_angle = std::atan2(pose.y_m - r, pose.x_m);
  for (double t = 0; t < seconds; t += dt) {
    const PursuitCommand cmd = PurePursuit(TraceCentreLine(map, pose, options), pose, 0.2, options);
    result.always_ok &= cmd.ok;
    if (!cmd.ok) break;
    EXPECT_LE(std::abs(cmd.turn_rad_s), options.max_turn_rate_rad_s + 1e-9);
    const double mid = pose.heading_rad + 0.5 * cmd.turn_rad_s * dt;
    pose.x_m += cmd.forward_m_s * dt * std::cos(mid);
    pose.y_m += cmd.forward_m_s * dt * std::sin(mid);
    pose.heading_rad += cmd.turn_rad_s * dt;
    result.max_cross_track_m =
        std::max(result.max_cross_track_m, std::abs(std::hypot(pose.x_m, pose.y_m - r) - r));
    const double angle = std::atan2(pose.y_m - r, pose.x_m);
    result.swept_rad += std::remainder(angle - previous_angle, 2 * kPiD);
    previous_angle = angle;
  }
  return result;
}

TEST(PathFollowerTest, KeepsTheRobotInsideATightBend) {
  // Radius 1 m on a 0.8 m path: the 0.4 m robot's centre may stray 0.2 m before a wheel
  // leaves; 20 s at 0.2 m/s is more than half the circle.
  for (double width : {0.8, 1.2}) {
    const LoopResult res = FollowBend(1.0, width, Pose2{0, 0, 0}, 20.0);
    EXPECT_TRUE(res.always_ok) << width;
    EXPECT_LT(res.max_cross_track_m, 0.1) << width;
    EXPECT_GT(res.swept_rad, 0.5 * kPiD) << width;  // it went round, not stalled
  }
}

TEST(PathFollowerTest, ReturnsToTheCentreFromAnOffsetStart) {
  // Started 0.25 m off the centre line (inside a 1.2 m path) and 15 degrees off the
  // tangent on a 2 m bend: within the path throughout, and back near the centre.
  const LoopResult res = FollowBend(2.0, 1.2, Pose2{0, 0.25, -15 * kPiD / 180}, 20.0);
  EXPECT_TRUE(res.always_ok);
  EXPECT_LT(res.max_cross_track_m, 0.6 - 0.2);
  EXPECT_GT(res.swept_rad, 0.5);
}

TEST(PathFollowerTest, NoBandAheadStopsWithAReason) {
  // All seen and untraversable: blocked; nothing seen: unseen. Both refuse to drive.
  for (double fill : {0.0, std::nan("")}) {
    const TraversabilityMap map = Paint([&](double, double) { return fill; });
    const CentreLine line = TraceCentreLine(map, Pose2{0, 0, 0}, {});
    EXPECT_TRUE(line.points.empty());
    EXPECT_EQ(line.end, std::isnan(fill) ? TraceEnd::kUnseen : TraceEnd::kBlocked);
    const PursuitCommand cmd = PurePursuit(line, Pose2{0, 0, 0}, 0.2, {});
    EXPECT_FALSE(cmd.ok);
    EXPECT_EQ(cmd.forward_m_s, 0.0);
    EXPECT_EQ(cmd.turn_rad_s, 0.0);
    EXPECT_NE(cmd.reason.find("no traversable region ahead"), std::string::npos) << cmd.reason;
    EXPECT_NE(cmd.reason.find(std::isnan(fill) ? "unseen" : "blocked"), std::string::npos)
        << cmd.reason;
  }
}

// The follower's survey looks where the line it traced goes (ViewTowardTheLine with the
// defaults of navigation.follow: lookahead_min_m 0.4, bend_bearing_deg 15). A bend of
// centre-line radius r seen up to x = s ends at the angle asin(s / r) around its centre,
// which is the direction of the line there: 53 deg for r = 1, s = 0.8; 24 deg for r = 2,
// s = 0.8; 9 deg for r = 5, s = 0.8.
TEST(PathFollowerTest, TheSurveyLooksTowardTheBendTheTracedLineEndsIn) {
  const double bend_rad = 15.0 * kPiD / 180.0;
  const PathFollowerOptions options;
  const auto view_of_bend = [&](double r, double seen_to_x, double side) {
    const TraversabilityMap map = Paint([&](double x, double y) {
      return x < seen_to_x ? Bend(x, side * y, r, 0.8) : std::nan("");
    });
    const CentreLine line = TraceCentreLine(map, Pose2{0, 0, 0}, options);
    // (The trace ends at the edge of what was seen, as narrow or blocked: its last
    // cross-section is cut by the unseen cells.)
    const double expected = side * std::asin(seen_to_x / r);
    EXPECT_NEAR(line.end_bearing_rad, expected, 12.0 * kPiD / 180.0) << "r " << r;
    return ViewTowardTheLine(line, options.lookahead_min_m, bend_rad);
  };
  EXPECT_EQ(view_of_bend(1.0, 0.8, +1.0), FollowView::kLeft);
  EXPECT_EQ(view_of_bend(1.0, 0.8, -1.0), FollowView::kRight);
  EXPECT_EQ(view_of_bend(2.0, 0.8, +1.0), FollowView::kLeft);
  EXPECT_EQ(view_of_bend(2.0, 0.8, -1.0), FollowView::kRight);
  EXPECT_EQ(view_of_bend(5.0, 0.8, +1.0), FollowView::kPlain);  // gentle: straight ahead
  EXPECT_EQ(view_of_bend(5.0, 0.8, -1.0), FollowView::kPlain);
  // A straight band along the robot's heading (40 deg here): the plain view.
  const double heading = 40.0 * kPiD / 180.0;
  const TraversabilityMap straight = Paint([&](double x, double y) {
    const double across = -std::sin(heading) * x + std::cos(heading) * y;
    return std::hypot(x, y) < 1.5 ? (std::abs(across) < 0.4 ? 1.0 : 0.0) : std::nan("");
  });
  EXPECT_EQ(ViewTowardTheLine(TraceCentreLine(straight, Pose2{0, 0, heading}, options),
                              options.lookahead_min_m, bend_rad),
            FollowView::kPlain);
  // Nothing traversable seen ahead (the line left the view): the wide survey.
  const TraversabilityMap unseen = Paint([](double, double) { return std::nan(""); });
  EXPECT_EQ(ViewTowardTheLine(TraceCentreLine(unseen, Pose2{0, 0, 0}, options),
                              options.lookahead_min_m, bend_rad),
            FollowView::kWide);
}

TEST(PathFollowerTest, ABandTooNarrowForTheRobotEndsTheTrace) {
  // A straight band 0.3 m wide (the robot is 0.4 m): narrow, no command.
  const TraversabilityMap map =
      Paint([](double, double y) { return std::abs(y) < 0.15 ? 1.0 : 0.0; });
  const CentreLine line = TraceCentreLine(map, Pose2{0, 0, 0}, {});
  EXPECT_EQ(line.end, TraceEnd::kNarrow);
  EXPECT_FALSE(PurePursuit(line, Pose2{0, 0, 0}, 0.2, {}).ok);
}

TEST(PathFollowerTest, ADeadEndEndsTheTraceWhereTheBandEnds) {
  // A straight band that ends at x = 1.5 m: the trace ends there (blocked), and the
  // command still drives toward it.
  const TraversabilityMap map =
      Paint([](double x, double y) { return std::abs(y) < 0.5 && x < 1.5 ? 1.0 : 0.0; });
  const CentreLine line = TraceCentreLine(map, Pose2{0, 0, 0}, {});
  EXPECT_EQ(line.end, TraceEnd::kBlocked);
  EXPECT_NEAR(line.reach_m, 1.5, 0.11);
  const PursuitCommand cmd = PurePursuit(line, Pose2{0, 0, 0}, 0.2, {});
  ASSERT_TRUE(cmd.ok);
  EXPECT_NEAR(cmd.turn_rad_s, 0.0, 0.01);  // the band is centred to half a cell
  EXPECT_NEAR(cmd.forward_m_s, 0.2, 1e-12);
}

TEST(PathFollowerTest, PursuitCurvatureIsTheInverseRadiusOnACircle) {
  // Robot on a circle of radius 2 m, tangent to it: kappa = 1 / 2 for any lookahead.
  const TraversabilityMap map = Paint([](double x, double y) { return Bend(x, y, 2.0, 1.0); });
  PathFollowerOptions options;
  options.lookahead_min_m = options.lookahead_max_m = 0.8;
  const PursuitCommand cmd =
      PurePursuit(TraceCentreLine(map, Pose2{0, 0, 0}, options), Pose2{0, 0, 0}, 0.2, options);
  ASSERT_TRUE(cmd.ok);
  EXPECT_NEAR(cmd.curvature_per_m, 0.5, 0.06);
}

TEST(PathFollowerTest, BadOptionsNameTheField) {
  PathFollowerOptions o;
  o.lookahead_max_m = 0.1;
  try {
    o.Validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lookahead_max_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roughscan::core
