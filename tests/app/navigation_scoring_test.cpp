// app::PathScorer, the truth side of a navigation run: scripted true poses over a small
// simulator world (a straight 1 m dirt band along x on gravel) against distances and
// cross-track errors worked out by hand, and each truth-based stop rule.
#include "app/navigation_scoring.hpp"

#include <cmath>
#include <optional>

#include <gtest/gtest.h>

namespace roughscan::app {
namespace {

// A head that is never asked for frames (the scorer only stops the loop).
class IdleHead : public core::SensorHead {
 public:
  bool Capture(core::Frame&) override { return false; }
  core::Status SetLaser(bool) override { return core::Status::Ok(); }
  core::Status SetPanTilt(double, double) override { return core::Status::Ok(); }
  const core::Calibration& calibration() const override { return calibration_; }

 private:
  core::Calibration calibration_;
};

// A platform whose odometry is the scripted pose (the scorer's pose without a simulator).
class ScriptedPlatform : public core::Platform {
 public:
  core::Status SetVelocity(double, double) override { return core::Status::Ok(); }
  std::optional<core::Pose2> Odometry() const override { return pose; }
  core::Pose2 pose;
};

// 8 m x 6 m of gravel with a dirt band |y| < 0.5 m (a path of zero amplitude), 2 cm cells.
Scenario BandScenario() {
  Scenario s;
  s.terrain.size_m = {8.0, 6.0};
  s.terrain.resolution_m = 0.02;
  s.terrain.base.type = sim::TerrainSurface::kGravel;
  sim::RegionConfig band;
  band.type = sim::RegionShape::kPath;
  band.surface = sim::RegionSurface::kDirt;
  band.width_m = 1.0;
  band.amplitude_m = 0.0;
  s.terrain.regions = {band};
  s.navigation.enabled = true;
  return s;
}

class PathScorerTest : public ::testing::Test {
 protected:
  PathScorerTest()
      : scenario_(BandScenario()),
        world_(sim::World::Build(scenario_.terrain, 1)),
        loop_(head_, nullptr, 100000),
        scorer_(scenario_, loop_, platform_, nullptr, world_.get()) {}

  // One drive frame at (x, y).
  void DriveFrame(double x, double y) {
    platform_.pose.x_m = x;
    platform_.pose.y_m = y;
    core::Frame frame;
    core::FrameResult result;
    scorer_.OnFrame(frame, &result, core::FrameTiming{});
  }

  Scenario scenario_;
  std::shared_ptr<const sim::World> world_;
  IdleHead head_;
  ScriptedPlatform platform_;
  core::FrameLoop loop_;
  PathScorer scorer_;
};

TEST_F(PathScorerTest, StraightDriveOffTheCentreScoresItsOffsetAndStopsAtTheEnd) {
  // The end: 8 m - lookahead 1.5 m - half a patch depth 0.15 m.
  EXPECT_DOUBLE_EQ(PathScorer::PathEndX(scenario_), 6.35);
  for (int i = 0; i <= 60; ++i) DriveFrame(0.5 + 0.1 * i, 0.2);  // x 0.5 .. 6.5
  EXPECT_NEAR(scorer_.driven_m(), 6.0, 1e-9);
  EXPECT_NEAR(scorer_.followed_m(), 6.0, 1e-9);
  EXPECT_DOUBLE_EQ(scorer_.on_path_fraction(), 1.0);
  // The band's centre is y = 0: the cross-track error is the offset, to the 1 cm scan
  // step and the 2 cm class cells.
  EXPECT_NEAR(scorer_.cross_track_mean_m(), 0.2, 0.02);
  EXPECT_NEAR(scorer_.cross_track_max_m(), 0.2, 0.02);
  EXPECT_TRUE(scorer_.reached_end());
  EXPECT_EQ(scorer_.stop_rule(), "path_end");
  EXPECT_TRUE(loop_.ended());
  EXPECT_EQ(scorer_.trajectory().size(), 61u);
}

TEST_F(PathScorerTest, LeavingThePathEndsTheFollowedDistanceAndThenTheRun) {
  // Along y = x - 0.75 from x = 1: the band's edge y = 0.5 lies between the frames at
  // x = 1.2 (y 0.45) and 1.3 (y 0.55); frames every 0.1 m in x, sqrt(2) * 0.1 m of travel.
  const double step = std::sqrt(2.0) * 0.1;
  for (int i = 0; !loop_.ended() && i < 40; ++i) DriveFrame(1.0 + 0.1 * i, 0.25 + 0.1 * i);
  EXPECT_TRUE(scorer_.left_path());
  // Followed: the steps that ended on the band (x 1.1 and 1.2, within 2 cm cells).
  EXPECT_NEAR(scorer_.followed_m(), 2 * step, 1e-9);
  // Off path for more than 1.5 m: the off-path run exceeds the limit on the 11th step off.
  EXPECT_EQ(scorer_.stop_rule(), "off_path");
  EXPECT_NEAR(scorer_.driven_m(), (2 + 11) * step, 1e-9);
  EXPECT_FALSE(scorer_.reached_end());
}

TEST_F(PathScorerTest, TurningBackStopsTheRunAndTheStepAcrossAResetIsNotCounted) {
  for (int i = 0; i <= 20; ++i) DriveFrame(1.0 + 0.1 * i, 0.0);  // to x = 3
  EXPECT_NEAR(scorer_.driven_m(), 2.0, 1e-9);
  // A turn in place (no drive frames), a new drive from elsewhere: the jump is not driven.
  scorer_.OnReset();
  DriveFrame(2.9, 0.1);
  EXPECT_NEAR(scorer_.driven_m(), 2.0, 1e-9);
  for (int i = 1; !loop_.ended() && i < 10; ++i) DriveFrame(2.9 - 0.1 * i, 0.1);
  // x fell more than 0.5 m below the largest reached (3.0): at x = 2.4.
  EXPECT_TRUE(scorer_.turned_back());
  EXPECT_EQ(scorer_.stop_rule(), "turned_back");
  EXPECT_NEAR(scorer_.trajectory().back().x(), 2.4, 1e-9);
  // Followed: the steps back to x = 2.5 (0.4 m), not the one that turned back.
  EXPECT_NEAR(scorer_.followed_m(), 2.0 + 0.4, 1e-9);
}

TEST_F(PathScorerTest, NearTheSideEdgeTheRobotHasLeftTheTerrain) {
  // |y| > 6 / 2 - 0.5 = 2.5 m.
  DriveFrame(2.0, 2.0);
  EXPECT_TRUE(scorer_.stop_rule().empty());
  DriveFrame(2.0, 2.55);
  EXPECT_EQ(scorer_.stop_rule(), "left_terrain");
  EXPECT_TRUE(loop_.ended());
}

}  // namespace
}  // namespace roughscan::app
