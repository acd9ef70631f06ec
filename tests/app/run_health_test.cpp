// app/run_health.hpp: the warnings a run raises from its scores and frame counts, their
// codes and message text (what, likely cause, fix), the JSON list, and what HealthMonitor
// counts on synthetic frames with a known number of clipped rows.
#include "app/run_health.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/base/math.hpp"

namespace roughscan::app {
namespace {

// Scores of a run of `frames` frames that measured all but the first, found the stripe on
// `detected` of the visible rows.
eval::RunScores Scores(std::int64_t frames, double detected) {
  eval::RunScores s;
  s.frames = frames;
  s.measured_frames = frames - 1;
  s.has_truth = true;
  s.visible_rows = 1000;
  s.detected_fraction = detected;
  return s;
}

// Frame counts of a healthy run: every frame laser-on, motion found, every row found.
FrameHealth Healthy(std::int64_t frames) {
  FrameHealth f;
  f.frames = f.laser_on_frames = frames;
  f.chained_frames = frames - 1;
  f.profile_rows = f.rows_found = 240 * (frames - 1);
  f.stripe_rows = 240 * (frames - 1);
  return f;
}

const RunWarning* Find(const RunHealth& h, const std::string& code) {
  for (const RunWarning& w : h.warnings())
    if (w.code == code) return &w;
  return nullptr;
}

TEST(RunHealthTest, AHealthyRunRaisesNothing) {
  Scenario scenario;
  RunHealth health;
  AssessRun(scenario, Scores(100, 0.97), Healthy(100), {}, health);
  EXPECT_TRUE(health.empty());
  EXPECT_EQ(health.ToJson().dump(), "[]");
}

TEST(RunHealthTest, AFaintStripeInSunNamesTheStudysPowerAndFilter) {
  Scenario scenario;
  scenario.frames = 10;
  scenario.lighting.sun.irradiance_w_m2 = 800;
  scenario.lighting.sun.elevation_deg = 90;  // all of it on level ground
  FrameHealth frames = Healthy(10);
  frames.rows_found = 0;
  eval::RunScores scores = Scores(10, 0.0);
  scores.measured_frames = 0;
  RunHealth health;
  AssessRun(scenario, scores, frames, {}, health);
  const RunWarning* stripe = Find(health, "stripe_not_found");
  ASSERT_NE(stripe, nullptr);
  EXPECT_EQ(stripe->message.rfind("the stripe was found on 0.0 % of the visible rows "
                                  "(profile.detected_fraction); likely cause: a 1 mW stripe is "
                                  "too faint against 800 W/m^2 of sun on the ground",
                                  0),
            0u)
      << stripe->message;
  // The study's 24.3 mW behind the filter at 1000 W/m^2, scaled to 800 W/m^2 (19.4), rounded up.
  EXPECT_NE(stripe->message.find("Fix: sensor.laser.power_mw=20 with sensor.camera.bandpass_nm=10 "
                                 "(the study's power scaled to 800 W/m^2)"),
            std::string::npos)
      << stripe->message;
  // No contrast was measured: none is said.
  EXPECT_EQ(stripe->message.find("stripe contrast"), std::string::npos) << stripe->message;
  const RunWarning* few = Find(health, "few_measured");
  ASSERT_NE(few, nullptr);
  EXPECT_EQ(few->message,
            "only 0 of 10 frames gave a measurement (series.csv column measured); "
            "the stripe was not found (stripe_not_found)");
  // Behind a filter already, the fix is the power alone; the meter's contrast is said.
  scenario.sensor.camera.bandpass_nm = 10;
  frames.stripe_contrast = 2.54;
  RunHealth filtered;
  AssessRun(scenario, scores, frames, {}, filtered);
  ASSERT_NE(Find(filtered, "stripe_not_found"), nullptr);
  const std::string& line = Find(filtered, "stripe_not_found")->message;
  EXPECT_NE(line.find("visible rows (profile.detected_fraction), stripe contrast 2.5 (a row "
                      "needs 6); likely cause"),
            std::string::npos)
      << line;
  EXPECT_NE(line.find("Fix: sensor.laser.power_mw=20 (the study's"), std::string::npos) << line;
  // Filtered and at the study's power already: the cause is not the power.
  scenario.sensor.laser.power_mw = 30;
  RunHealth strong;
  AssessRun(scenario, scores, frames, {}, strong);
  ASSERT_NE(Find(strong, "stripe_not_found"), nullptr);
  const std::string& other = Find(strong, "stripe_not_found")->message;
  EXPECT_NE(other.find("likely cause: not the laser's power: 30 mW behind a 10 nm filter is at "
                       "least the 20 mW"),
            std::string::npos)
      << other;
  EXPECT_EQ(other.find("Fix: sensor.laser.power_mw="), std::string::npos) << other;
  scenario.sensor.laser.power_mw = 1;
  scenario.sensor.camera.bandpass_nm = 0;
  frames.stripe_contrast = std::nan("");
  // In shade the cause is the power or the window, not the sun.
  scenario.lighting.sun.irradiance_w_m2 = 0;
  RunHealth shade;
  AssessRun(scenario, scores, frames, {}, shade);
  ASSERT_NE(Find(shade, "stripe_not_found"), nullptr);
  EXPECT_NE(Find(shade, "stripe_not_found")->message.find("in shade about 1.1 mW"),
            std::string::npos);
}

TEST(RunHealthTest, TheTerrainEdgeSaysWhereAndHowManyFramesFit) {
  Scenario scenario;
  scenario.frames = 1000;
  RunHealth health;
  AssessRun(scenario, Scores(207, 0.97), Healthy(207), {.stopped = true, .x_m = 1.53, .y_m = 0},
            health);
  ASSERT_EQ(health.warnings().size(), 1u);
  EXPECT_EQ(health.warnings()[0].code, "terrain_edge");
  EXPECT_EQ(health.warnings()[0].message,
            "the robot reached the terrain's edge at x = 1.53 m, y = 0.00 m after 207 of 1000 "
            "frames; the run stopped there and scores only those frames. Fix: frames=207 (what "
            "this terrain holds at platform.speed_m_s 0.1), a longer terrain.size_m, or a lower "
            "platform.speed_m_s");
  // Without the edge, fewer frames than asked is the recording ending.
  scenario.backend = "replay:/tmp/rec";
  RunHealth replay;
  AssessRun(scenario, Scores(40, 0.97), Healthy(40), {}, replay);
  ASSERT_NE(Find(replay, "stream_ended"), nullptr);
  EXPECT_EQ(Find(replay, "stream_ended")
                ->message.rfind("the recording ended after 40 of 1000 "
                                "frames",
                                0),
            0u);
}

TEST(RunHealthTest, MotionBeyondTheSearchAndClippedStripe) {
  Scenario scenario;
  scenario.frames = 20;
  scenario.platform.speed_m_s = 10;
  FrameHealth frames = Healthy(20);
  frames.clipped_rows = frames.stripe_rows * 3 / 4;
  RunHealth health;
  AssessRun(scenario, Scores(20, 0.90), frames, {}, health);
  ASSERT_NE(Find(health, "motion_search"), nullptr);
  EXPECT_NE(Find(health, "motion_search")->message.find("Fix: processing.max_speed_m_s=10"),
            std::string::npos);
  ASSERT_NE(Find(health, "stripe_clipped"), nullptr);
  EXPECT_EQ(Find(health, "stripe_clipped")
                ->message.rfind("the stripe's peak is at full scale on "
                                "75 % of the rows it was found on (exposure clipped) and the "
                                "stripe was found on 90.0 % of the rows",
                                0),
            0u);
  // Clipped but found on 97 % of the rows: the clipping costs nothing, no warning.
  RunHealth found;
  AssessRun(scenario, Scores(20, 0.97), frames, {}, found);
  EXPECT_FALSE(found.Has("stripe_clipped"));
  // At the search's speed, failed searches are what tells.
  scenario.platform.speed_m_s = 0.1;
  frames.clipped_rows = 0;
  frames.motion_failed = 10;
  RunHealth failed;
  AssessRun(scenario, Scores(20, 0.97), frames, {}, failed);
  ASSERT_EQ(failed.warnings().size(), 1u);
  EXPECT_EQ(failed.warnings()[0].message.rfind("the motion search found no shift on 10 of 19 "
                                               "frames",
                                               0),
            0u);
}

TEST(RunHealthTest, AddingAWarningIsOneLineAndLandsInTheJsonList) {
  RunHealth health;
  health.Add("navigation_degraded", "the path was lost twice");
  EXPECT_TRUE(health.Has("navigation_degraded"));
  EXPECT_FALSE(health.Has("stripe_clipped"));
  EXPECT_EQ(health.ToJson().dump(),
            R"([{"code":"navigation_degraded","message":"the path was lost twice"}])");
}

TEST(RunHealthTest, MonitorCountsClippedStripeRowsAndFoundRows) {
  HealthMonitor monitor;
  core::Frame frame;
  frame.bgr = cv::Mat(8, 40, CV_8UC3, cv::Scalar(0, 0, 100));
  frame.bgr.at<cv::Vec3b>(0, 16)[2] = 255;  // next to the column of row 0: clipped
  frame.bgr.at<cv::Vec3b>(2, 30)[2] = 255;  // far from the column of row 2: not clipped
  core::FrameResult result;
  result.motion_px = std::nan("");
  result.profiles.resize(1);
  result.profiles[0].row = {0, 1, 2};
  result.profiles[0].col_px = {15.2, std::nan(""), 15.0};
  result.profiles[0].height_m = {0.0, std::nan(""), 0.001};
  monitor.OnFrame(frame, &result, {});
  frame.laser_on = false;
  result.first_of_chain = true;  // not counted as a measured frame
  monitor.OnFrame(frame, &result, {});
  const FrameHealth& s = monitor.stats();
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.laser_on_frames, 1);
  EXPECT_EQ(s.stripe_rows, 2);
  EXPECT_EQ(s.clipped_rows, 1);
  EXPECT_EQ(s.chained_frames, 1);
  EXPECT_EQ(s.motion_failed, 1);
  EXPECT_EQ(s.profile_rows, 3);
  EXPECT_EQ(s.rows_found, 2);
  // Every 4th row and column of the laser-on frame is sampled (2 x 10 pixels); the laser-off
  // one is not. Row 0 column 16 is one of them.
  EXPECT_EQ(s.sampled_pixels, 20);
  EXPECT_EQ(s.saturated_pixels, 1);
}

// A robot that starts with its head's reach beyond a small terrain measures the border
// extruded past the edge (whose truth is extruded too, so the scores look right): the
// warning names the terrain size the head needs at that start.
TEST(RunHealthTest, AStartOffTheTerrainNamesTheSizeTheHeadNeeds) {
  Scenario scenario;
  scenario.terrain.size_m = {0.3, 0.2};
  scenario.platform.start_x_m = 0.2;
  scenario.platform.start_y_m = 0.05;
  EdgeStop edge;
  edge.started_off = true;
  edge.reach_ahead_m = 0.27;
  edge.reach_side_m = 0.15;
  RunHealth health;
  AssessRun(scenario, Scores(100, 0.97), Healthy(100), edge, health);
  const RunWarning* off = Find(health, "off_terrain");
  ASSERT_NE(off, nullptr);
  EXPECT_EQ(off->message,
            "the robot started with its front wheels or the laser stripe beyond the 0.3 x 0.2 m "
            "terrain (start x = 0.20 m, y = 0.05 m; the head reaches 0.27 m ahead and 0.15 m "
            "to the side): it measured the border extruded beyond the edge, not the terrain. "
            "Fix: terrain.size_m of at least [0.47, 0.40] plus the distance driven, or "
            "platform.start_x_m / start_y_m inside it");
  EXPECT_EQ(health.warnings().size(), 1u);
}

// A fixed exposure too long for the sun saturates the ground: the stripe and the motion
// search fail because of it, and the warnings say so instead of blaming the laser's power.
TEST(RunHealthTest, ASaturatedGroundIsOverexposedNotAFaintLaser) {
  Scenario scenario;
  scenario.frames = 10;
  scenario.lighting.sun.irradiance_w_m2 = 600;
  scenario.sensor.camera.exposure_control.enabled = false;
  FrameHealth frames = Healthy(10);
  frames.rows_found = 0;
  frames.motion_failed = 9;
  frames.sampled_pixels = 1000;
  frames.saturated_pixels = 900;
  eval::RunScores scores = Scores(10, 0.0);
  scores.measured_frames = 0;
  RunHealth health;
  AssessRun(scenario, scores, frames, {}, health);
  const RunWarning* over = Find(health, "overexposed");
  ASSERT_NE(over, nullptr);
  EXPECT_EQ(over->message,
            "90 % of the frames' pixels are at full scale in red, the ground included, and the "
            "stripe was found on 0.0 % of the rows: no stripe stands above a saturated ground. "
            "Fix: sensor.camera.exposure_control.enabled=true (the exposure loop), or a shorter "
            "sensor.camera.exposure_s / lower sensor.camera.gain");
  const RunWarning* stripe = Find(health, "stripe_not_found");
  ASSERT_NE(stripe, nullptr);
  EXPECT_NE(stripe->message.find("likely cause: the frames are overexposed (overexposed)"),
            std::string::npos)
      << stripe->message;
  EXPECT_EQ(stripe->message.find("too faint"), std::string::npos) << stripe->message;
  const RunWarning* motion = Find(health, "motion_search");
  ASSERT_NE(motion, nullptr);
  EXPECT_NE(motion->message.find("a saturated ground shows no texture"), std::string::npos);
  // Half the pixels or fewer at full scale is not overexposed.
  frames.saturated_pixels = 500;
  RunHealth half;
  AssessRun(scenario, scores, frames, {}, half);
  EXPECT_EQ(Find(half, "overexposed"), nullptr);
}

// A row's brightest point above what a stripe needs, on a run that did not find the stripe,
// is the ground's: the line says so beside the contrast.
TEST(RunHealthTest, AHighContrastWithoutAStripeIsTheGroundsTexture) {
  Scenario scenario;
  FrameHealth frames = Healthy(10);
  frames.rows_found = 0;
  frames.stripe_contrast = 37.0;
  RunHealth health;
  AssessRun(scenario, Scores(10, 0.02), frames, {}, health);
  const RunWarning* stripe = Find(health, "stripe_not_found");
  ASSERT_NE(stripe, nullptr);
  EXPECT_NE(stripe->message.find("stripe contrast 37.0 (a row needs 6; where the stripe is not "
                                 "found that brightest point of a row is the ground's texture, "
                                 "not the laser)"),
            std::string::npos)
      << stripe->message;
}

}  // namespace
}  // namespace roughscan::app
