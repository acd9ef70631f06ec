// The navigation behaviour on a scripted robot, no simulator: a flat world of two surfaces
// (smooth: brown and flat; rough: green with 12 mm bumps under the stripe). The fake head
// renders what the real pipeline and survey need — laser-on frames of textured ground with
// the stripe over the true height profile (tests/core/measure/synthetic_frames.hpp), and
// laser-off survey frames ray-cast onto the coloured ground plane at the pan/tilt — and the
// fake platform integrates the commanded velocities exactly, so the poses, distances and
// frame counts the tests assert are known analytically.
#include "core/navigation/navigation_behaviour.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/measure/pipeline.hpp"
#include "tests/core/measure/synthetic_frames.hpp"

namespace roughscan::core {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kFps = 10.0;
const cv::Vec3b kSmoothBgr(70, 110, 150);  // dirt brown
const cv::Vec3b kRoughBgr(50, 140, 60);    // lawn green
const cv::Vec3b kSkyBgr(230, 200, 170);

// Where the ground is smooth (world x, y); everywhere else it is rough.
using SmoothAt = std::function<bool(double, double)>;

// 12 mm bumps of 100 mm period across the stripe: several mm std at the 100 mm scale,
// rough for the 4 mm threshold; flat ground measures well below a millimetre.
double Bumps(double lateral_m) {
  return 0.012 * std::sin(2.0 * std::numbers::pi * lateral_m / 0.1);
}

// A scripted robot: sensor head and platform over the flat two-surface world.
class FakeRobot : public SensorHead, public Platform {
 public:
  FakeRobot(SmoothAt smooth, std::int64_t stream_frames = 1'000'000)
      : calibration_(DefaultCalibration()),
        smooth_(std::move(smooth)),
        stream_frames_(stream_frames),
        laser_ahead_m_(LaserAheadM(calibration_)) {}

  bool Capture(Frame& frame) override {
    ++capture_calls_;
    if (captured_ >= stream_frames_) return false;
    // The commanded motion over one frame period (none before the first frame).
    if (captured_ > 0) {
      const double dt = 1.0 / kFps;
      const double mid = pose_.heading_rad + 0.5 * turn_rad_s_ * dt;
      pose_.x_m += forward_m_s_ * dt * std::cos(mid);
      pose_.y_m += forward_m_s_ * dt * std::sin(mid);
      pose_.heading_rad += turn_rad_s_ * dt;
      travel_m_ += std::abs(forward_m_s_) * dt;
    }
    frame.index = captured_;
    frame.time_s = captured_ / kFps;
    frame.laser_on = laser_on_;
    frame.pan_rad = pan_rad_;
    frame.tilt_rad = tilt_rad_;
    if (laser_on_)
      RenderStripeFrame(frame.bgr);
    else
      RenderSurveyFrame(frame.bgr);
    ++captured_;
    return true;
  }
  Status SetLaser(bool on) override {
    laser_on_ = on;
    return Status::Ok();
  }
  Status SetPanTilt(double pan_rad, double tilt_rad) override {
    pan_rad_ = pan_rad;
    tilt_rad_ = tilt_rad;
    return Status::Ok();
  }
  const Calibration& calibration() const override { return calibration_; }
  Status SetVelocity(double forward_m_s, double turn_rad_s) override {
    forward_m_s_ = forward_m_s;
    turn_rad_s_ = turn_rad_s;
    return Status::Ok();
  }
  std::optional<Pose2> Odometry() const override { return pose_; }

  // Laser-on frames from `frame` on show no stripe (the sun drowns it, the laser is off).
  void HideStripeFrom(std::int64_t frame) { hide_stripe_from_ = frame; }
  // Every `n`-th frame's stripe lies over 30 mm bumps whatever the ground: a frame of false
  // stripe centres (in sun, a misregistered difference; docs/navigation.md "Outlier frames").
  void FalseCentresEvery(std::int64_t n) { false_every_ = n; }

  std::int64_t captured() const { return captured_; }
  std::int64_t capture_calls() const { return capture_calls_; }
  bool moving() const { return forward_m_s_ != 0.0 || turn_rad_s_ != 0.0; }
  const Pose2& pose() const { return pose_; }

 private:
  // Textured ground moved by the distance travelled, the stripe over the height profile
  // of the surface under it (the robot drives straight between resets of the chain).
  void RenderStripeFrame(cv::Mat& bgr) const {
    const Eigen::Vector2d stripe = WorldFromRobot(pose_, {laser_ahead_m_, 0.0});
    testing::StripeSpec spec;
    if (!smooth_(stripe.x(), stripe.y())) spec.height_of_lateral = Bumps;
    if (false_every_ > 0 && captured_ % false_every_ == 0)
      spec.height_of_lateral = [](double y) { return 2.5 * Bumps(y); };
    if (captured_ >= hide_stripe_from_) spec.amplitude = 0.0;
    testing::RenderFrame(calibration_, travel_m_, spec, bgr);
  }
  // The coloured ground plane seen at the pan/tilt, sky above the horizon.
  void RenderSurveyFrame(cv::Mat& bgr) const {
    const CameraIntrinsics& k = calibration_.camera;
    bgr.create(k.height_px, k.width_px, CV_8UC3);
    const Eigen::Isometry3d robot_from_camera =
        RobotFromCameraAt(calibration_, pan_rad_, tilt_rad_);
    const Eigen::Vector3d o = robot_from_camera.translation();
    for (int v = 0; v < k.height_px; ++v)
      for (int u = 0; u < k.width_px; ++u) {
        const Eigen::Vector3d d =
            robot_from_camera.linear() *
            Eigen::Vector3d((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0);
        cv::Vec3b c = kSkyBgr;
        if (d.z() < -1e-6) {
          const Eigen::Vector3d g = o - o.z() / d.z() * d;  // on the ground z = 0
          const Eigen::Vector2d w = WorldFromRobot(pose_, g.head<2>());
          c = smooth_(w.x(), w.y()) ? kSmoothBgr : kRoughBgr;
        }
        bgr.at<cv::Vec3b>(v, u) = c;
      }
  }

  Calibration calibration_;
  SmoothAt smooth_;
  std::int64_t stream_frames_;
  double laser_ahead_m_;
  std::int64_t captured_ = 0, capture_calls_ = 0;
  Pose2 pose_;
  double travel_m_ = 0.0;
  double forward_m_s_ = 0.0, turn_rad_s_ = 0.0;
  bool laser_on_ = true;
  double pan_rad_ = 0.0, tilt_rad_ = 0.0;
  std::int64_t hide_stripe_from_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t false_every_ = 0;
};

// Keeps every survey's decision and every closed-loop measurement.
class Recorder : public NavigationObserver {
 public:
  void OnSurvey(const SurveyRecord& record) override {
    decisions.push_back(record.decision);
    poses.push_back(record.pose);
  }
  void OnGroundMeasured(const GroundMeasurement& m) override { measured_std_m.push_back(m.std_m); }
  void OnStripeLost(const StripeLoss& loss) override { losses.push_back(loss); }
  std::vector<StripeLoss> losses;
  std::vector<NavigationDecision> decisions;
  std::vector<Pose2> poses;
  std::vector<double> measured_std_m;
};

// Stops the loop after `n` measured frames (an evaluation-side stop rule).
class StopAfter : public FrameObserver {
 public:
  StopAfter(FrameLoop& loop, int n) : loop_(loop), n_(n) {}
  void OnFrame(const Frame&, const FrameResult* result, const FrameTiming&) override {
    if (result && ++measured_ == n_) loop_.Stop();
  }

 private:
  FrameLoop& loop_;
  int n_;
  int measured_ = 0;
};

// A robot, its pipeline, the loop and the behaviour, wired as the app wires them.
struct Rig {
  Rig(SmoothAt smooth, NavigationConfig config, std::int64_t max_frames = 100'000,
      std::int64_t stream_frames = 1'000'000, ProcessingConfig pc = Processing())
      : robot(std::move(smooth), stream_frames),
        nav(std::move(config)),
        processing(std::move(pc)),
        pipeline(robot.calibration(), processing),
        loop(robot, &pipeline, max_frames),
        behaviour(nav, processing, robot.calibration(), kFps,
                  {.x_min_m = -2, .y_min_m = -4, .x_max_m = 6, .y_max_m = 4}, loop, robot) {
    behaviour.AddObserver(recorder);
  }
  static ProcessingConfig Processing() {
    ProcessingConfig pc;
    pc.running_average_frames = 5;  // a full average after 5 measured frames
    return pc;
  }
  FakeRobot robot;
  NavigationConfig nav;
  ProcessingConfig processing;
  RoughnessPipeline pipeline;
  FrameLoop loop;
  NavigationBehaviour behaviour;
  Recorder recorder;
};

// Frames of a drive of `distance_m` at the default speed (0.2 m/s) and kFps.
int DriveFrames(double distance_m) {
  return static_cast<int>(std::lround(distance_m / 0.2 * kFps));
}

// A 1 m band along +x that bends 25 degrees left at x = 1 m.
bool BendingPath(double x, double y) {
  if (x < 1.0) return std::abs(y) < 0.5 && x > -1.0;
  const Eigen::Vector2d along(std::cos(25 * kDeg), std::sin(25 * kDeg));
  const Eigen::Vector2d p(x - 1.0, y);
  return std::abs(p.x() * along.y() - p.y() * along.x()) < 0.5;
}

NavigationConfig WideSurvey() {
  NavigationConfig c;
  c.survey.pans_deg = {-30.0, 0.0, 30.0};
  return c;
}

TEST(NavigationBehaviourTest, TurnsTowardTheBendAndDrivesOntoIt) {
  NavigationConfig config = WideSurvey();
  config.max_surveys = 1;
  Rig rig(BendingPath, config);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kMaxSurveys);

  // One survey: the patch straight ahead lies off the bent path, so it turns left onto it.
  ASSERT_EQ(rig.recorder.decisions.size(), 1u);
  const NavigationDecision& d = rig.recorder.decisions[0];
  ASSERT_EQ(d.kind, NavigationDecision::Kind::kDrive);
  EXPECT_GT(d.heading_change_rad, 5 * kDeg);
  EXPECT_LE(d.heading_change_rad, 40 * kDeg);
  const NavigationTally& t = rig.behaviour.tally();
  EXPECT_EQ(t.surveys, 1);
  EXPECT_EQ(t.drives, 1);
  EXPECT_EQ(t.rotations, 0);

  // The turn is exact and the drives are whole frames at 0.2 m/s: half a drive, then one
  // (0.02 m per frame; the stream's first frame is taken before the robot moves).
  EXPECT_NEAR(rig.robot.pose().heading_rad, d.heading_change_rad, 1e-9);
  const double expected_m = 0.02 * (DriveFrames(0.75) - 1 + DriveFrames(1.5));
  EXPECT_NEAR(t.odometry_distance_m, expected_m, 1e-9);
  EXPECT_TRUE(BendingPath(rig.robot.pose().x_m, rig.robot.pose().y_m));
  EXPECT_GT(rig.robot.pose().y_m, 0.2);
  EXPECT_FALSE(rig.robot.moving());

  // The closed loop measured the path as smooth, and the memory holds it.
  ASSERT_FALSE(rig.recorder.measured_std_m.empty());
  for (double s : rig.recorder.measured_std_m) EXPECT_LT(s, config.roughness_threshold_m);
  ASSERT_GE(rig.behaviour.labeller().memory().size(), 1u);
  EXPECT_LT(rig.behaviour.labeller().memory()[0].roughness_m, config.roughness_threshold_m);
}

TEST(NavigationBehaviourTest, RoughEverywhereEndsTheDriveEarlyRotatesAndStopsAfterMaxSurveys) {
  NavigationConfig config;
  config.max_surveys = 3;
  Rig rig([](double, double) { return false; }, config);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kMaxSurveys);
  EXPECT_STREQ(std::string(ChoiceName(NavigationStop::kMaxSurveys)).c_str(), "max_surveys");

  // The first drive ends after stop_after_rough_frames rough averages, well short of half
  // a drive: the chain's first frame, 5 measured frames to the first full average, then
  // 7 more (0.02 m per frame after the stream's first).
  const NavigationTally& t = rig.behaviour.tally();
  ASSERT_EQ(rig.recorder.measured_std_m.size(),
            static_cast<std::size_t>(config.stop_after_rough_frames));
  for (double s : rig.recorder.measured_std_m) EXPECT_GT(s, config.roughness_threshold_m);
  EXPECT_NEAR(t.odometry_distance_m, 0.02 * (5 + config.stop_after_rough_frames - 1), 1e-9);

  // Nothing qualifies: three rotations of rotate_step_deg in one direction (a search keeps
  // its direction), to 90 degrees from the travel direction and not beyond.
  EXPECT_EQ(t.surveys, 3);
  EXPECT_EQ(t.drives, 0);
  EXPECT_EQ(t.rotations, 3);
  for (const NavigationDecision& d : rig.recorder.decisions) {
    EXPECT_EQ(d.kind, NavigationDecision::Kind::kRotate);
    EXPECT_NEAR(d.heading_change_rad, 30 * kDeg, 1e-12);
  }
  EXPECT_NEAR(rig.robot.pose().heading_rad, 90 * kDeg, 1e-9);
  EXPECT_FALSE(rig.robot.moving());
}

// Smooth ground everywhere, but every 10th frame's stripe reads 30 mm bumps (false centres):
// half of the 5-frame windows hold one such frame, whose variance alone would lift their mean
// far over the 4 mm threshold. The closed loop leaves it out (core::RobustFrameAverage): every
// measurement reads smooth and no drive ends early on rough ground.
TEST(NavigationBehaviourTest, AFrameOfFalseStripeCentresDoesNotMakeSmoothGroundRough) {
  NavigationConfig config;
  config.max_surveys = 1;
  Rig rig([](double, double) { return true; }, config);
  rig.robot.FalseCentresEvery(10);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kMaxSurveys);
  // The first half drive: its frames after the chain's first, one full average per frame
  // from the 5th on.
  ASSERT_GE(rig.recorder.measured_std_m.size(), 20u);
  for (double s : rig.recorder.measured_std_m) EXPECT_LT(s, 0.25 * config.roughness_threshold_m);
  EXPECT_NEAR(rig.behaviour.tally().odometry_distance_m,
              0.02 * (DriveFrames(0.75) - 1 + DriveFrames(1.5)), 1e-9);
}

TEST(NavigationBehaviourTest, RotatesTowardTheSideWithTraversableGround) {
  // A smooth pad under the start and a strip of the same surface to the right, too narrow
  // for the robot (0.3 m < 0.6 m): no patch qualifies, but the right holds seen
  // traversable ground, so the search turns right.
  const auto pad_and_strip = [](double x, double y) {
    if (x > -1.0 && x < 1.2 && std::abs(y) < 0.5) return true;
    const Eigen::Vector2d along(std::cos(-25 * kDeg), std::sin(-25 * kDeg));
    const Eigen::Vector2d p(x - 0.76, y);
    const double s = p.dot(along);
    return s > 0.9 && s < 2.8 && std::abs(p.x() * along.y() - p.y() * along.x()) < 0.15;
  };
  NavigationConfig config = WideSurvey();
  config.max_surveys = 1;
  Rig rig(pad_and_strip, config);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kMaxSurveys);
  ASSERT_EQ(rig.recorder.decisions.size(), 1u);
  const auto [left, right] =
      rig.behaviour.navigator().SidePromise(rig.behaviour.map(), rig.recorder.poses[0]);
  EXPECT_GT(right, left);
  EXPECT_EQ(rig.recorder.decisions[0].kind, NavigationDecision::Kind::kRotate);
  EXPECT_NEAR(rig.recorder.decisions[0].heading_change_rad, -30 * kDeg, 1e-12);
  EXPECT_NEAR(rig.robot.pose().heading_rad, -30 * kDeg, 1e-9);
}

TEST(NavigationBehaviourTest, StopsAtTheEndOfTheStream) {
  // The stream ends inside the first survey (half a drive is 38 frames, a survey 24).
  NavigationConfig config = WideSurvey();
  const std::int64_t stream = DriveFrames(0.75) + 10;
  Rig rig(BendingPath, config, 100'000, stream);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kStreamEnded);
  EXPECT_EQ(rig.loop.frames(), stream);
  EXPECT_EQ(rig.robot.captured(), stream);
  EXPECT_EQ(rig.behaviour.tally().surveys, 0);  // the survey was not completed
  EXPECT_TRUE(rig.recorder.decisions.empty());
  EXPECT_FALSE(rig.robot.moving());
}

TEST(NavigationBehaviourTest, HonoursTheFrameBudget) {
  // The budget ends the second drive: the head is never asked for a frame beyond it.
  NavigationConfig config = WideSurvey();
  const std::int64_t budget = 100;
  Rig rig(BendingPath, config, budget);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kFrameBudget);
  EXPECT_EQ(rig.loop.frames(), budget);
  EXPECT_EQ(rig.robot.capture_calls(), budget);
  EXPECT_EQ(rig.behaviour.tally().surveys, 1);
  EXPECT_EQ(rig.behaviour.tally().drives, 1);
  EXPECT_FALSE(rig.robot.moving());
}

TEST(NavigationBehaviourTest, AnObserverStopsTheRunMidDrive) {
  // A loop observer (the app's truth-based stop rules) ends the run after 12 measured
  // frames of the first drive: no survey follows.
  Rig rig(BendingPath, NavigationConfig{});
  StopAfter stop(rig.loop, 12);
  rig.loop.AddObserver(stop);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kStreamEnded);
  EXPECT_EQ(rig.loop.frames(), 12);
  EXPECT_NEAR(rig.behaviour.tally().odometry_distance_m, 0.02 * 11, 1e-9);
  EXPECT_EQ(rig.behaviour.tally().surveys, 0);
  EXPECT_FALSE(rig.robot.moving());
}

TEST(NavigationBehaviourTest, TheGraphSegmenterNeedsTheAppsBaseline) {
  NavigationConfig config;
  config.segmentation.segmenter = Segmenter::kGraph;
  try {
    Rig rig(BendingPath, config);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "navigation.segmentation.segmenter 'graph' needs the OpenCV baseline, which "
                 "only the roughscan app provides");
  }
}

}  // namespace
}  // namespace roughscan::core

namespace roughscan::core {
namespace {

// Rows of weak stripe evidence dropped (as the navigation scenarios do): without a stripe
// the differenced frames then hold no stripe points.
ProcessingConfig DroppingWeakRows() {
  ProcessingConfig pc = Rig::Processing();
  pc.reject_weak_rows = true;
  pc.weak_row_confidence = 0.5;
  return pc;
}

TEST(NavigationBehaviourTest, WithoutAStripeAndNothingMeasuredItSaysSoOnceAndStops) {
  // The stripe is never seen: the first drive (38 frames) declares it lost after
  // lost_after_frames frames that miss it (the chain's first frame cannot see one), and
  // with an empty colour memory the robot stops before any survey.
  NavigationConfig config = WideSurvey();
  config.max_surveys = 2;  // bounds the run if the rule failed
  Rig rig([](double, double y) { return std::abs(y) < 0.5; }, config, 100'000, 1'000'000,
          DroppingWeakRows());
  rig.robot.HideStripeFrom(0);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kStripeLost);
  EXPECT_EQ(std::string(ChoiceName(NavigationStop::kStripeLost)), "stripe_lost");
  const NavigationTally& t = rig.behaviour.tally();
  ASSERT_EQ(rig.recorder.losses.size(), 1u);
  const StripeLoss& loss = rig.recorder.losses[0];
  EXPECT_FALSE(loss.has_fallback);
  EXPECT_EQ(loss.frames_without_stripe, config.degradation.lost_after_frames);
  EXPECT_LT(loss.last_stripe_fraction, config.degradation.min_stripe_fraction);
  // Frames: the chain's first, then lost_after_frames blind ones; 0.02 m each after the
  // stream's first.
  EXPECT_EQ(loss.frame, 1 + config.degradation.lost_after_frames);
  EXPECT_NEAR(t.odometry_distance_m, 0.02 * config.degradation.lost_after_frames, 1e-9);
  EXPECT_EQ(t.surveys, 0);
  EXPECT_TRUE(t.stripe_lost);
  EXPECT_EQ(t.stop_reason, "no stripe in 30 drive frames and no measured colour to fall back on");
  EXPECT_TRUE(rig.recorder.measured_std_m.empty());
  EXPECT_FALSE(rig.robot.moving());
}

TEST(NavigationBehaviourTest, LosingTheStripeAfterMeasuringFollowsTheColourMemoryAtReducedSpeed) {
  // The first drive measures the path (the memory learns its colour); from frame 40 on
  // (in the first survey) the stripe is gone. The second survey still finds the path by
  // colour, the robot keeps driving, is told once, and the drive after the loss goes at
  // half speed.
  NavigationConfig config;
  config.max_surveys = 2;
  Rig rig([](double, double y) { return std::abs(y) < 0.5; }, config, 100'000, 1'000'000,
          DroppingWeakRows());
  rig.robot.HideStripeFrom(40);
  EXPECT_EQ(rig.behaviour.Run(), NavigationStop::kMaxSurveys);
  const NavigationTally& t = rig.behaviour.tally();
  ASSERT_EQ(rig.recorder.losses.size(), 1u);
  EXPECT_TRUE(rig.recorder.losses[0].has_fallback);
  EXPECT_TRUE(t.stripe_lost);
  EXPECT_EQ(t.drives, 2);
  EXPECT_EQ(t.rotations, 0);
  // The first survey's drive loses it after the chain's first frame and 30 blind ones
  // and finishes at full speed; the second survey's drive goes at 0.1 m/s: 150 frames of
  // 0.01 m each.
  EXPECT_EQ(t.blind_drives, 1);
  const double first_m = 0.02 * (DriveFrames(0.75) - 1);
  const double second_m = 0.02 * DriveFrames(1.5);
  EXPECT_NEAR(t.odometry_distance_m, first_m + second_m + 1.5, 1e-9);
  EXPECT_NEAR(t.blind_distance_m, 0.02 * (DriveFrames(1.5) - 1 - 30) + 1.5, 1e-9);
  // Nothing was learnt while blind: the measurements are the first drive's.
  for (double s : rig.recorder.measured_std_m) EXPECT_LT(s, config.roughness_threshold_m);
  EXPECT_LE(rig.recorder.measured_std_m.size(), static_cast<std::size_t>(DriveFrames(0.75)));
  EXPECT_LT(std::abs(rig.robot.pose().y_m), 0.5);
}

}  // namespace
}  // namespace roughscan::core
