#include "hw/recording.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "hw/image_io.hpp"
#include "hw/replay.hpp"

namespace roughscan::hw {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("roughscan_rec_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

core::Frame RandomFrame(std::int64_t index, std::uint64_t seed) {
  core::Frame f;
  f.bgr = cv::Mat(48, 64, CV_8UC3);
  std::mt19937_64 rng(seed + static_cast<std::uint64_t>(index));
  for (auto it = f.bgr.begin<cv::Vec3b>(); it != f.bgr.end<cv::Vec3b>(); ++it)
    *it = cv::Vec3b(rng() & 255, rng() & 255, rng() & 255);
  f.index = index;
  f.time_s = 0.1 * static_cast<double>(index);
  f.pan_rad = 0.01 * static_cast<double>(index);
  f.tilt_rad = -0.25;
  f.exposure_s = 0.004;
  f.gain = 1.5;
  f.laser_on = index % 2 == 0;
  f.pixel_format = index % 2 == 0 ? core::PixelFormat::kMjpeg : core::PixelFormat::kYuyv;
  return f;
}

TEST(RecordingTest, RecordLineRoundTripAndRejections) {
  FrameRecord r;
  r.frame = 3;
  r.file = "frame_000003.png";
  r.time_s = 0.3;
  r.pan_rad = -0.5;
  r.laser_on = false;
  std::string error;
  const auto back = ParseFrameRecord(FormatFrameRecord(r), &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->frame, 3);
  EXPECT_EQ(back->pan_rad, -0.5);
  EXPECT_FALSE(back->laser_on);
  EXPECT_FALSE(ParseFrameRecord(R"({"frame":1,"file":"a.png","time_s":0.1)", &error));
  EXPECT_EQ(error, "not a JSON object");
  EXPECT_FALSE(ParseFrameRecord(R"({"frame":1,"file":"a.png"})", &error));
  EXPECT_EQ(error, "missing key 'time_s'");
  EXPECT_FALSE(ParseFrameRecord(R"({"frame":1,"file":"../x.png","time_s":0})", &error));
  EXPECT_EQ(error, "key 'file' must not leave the recording, got '../x.png'");
  EXPECT_FALSE(ParseFrameRecord(R"({"frame":-1,"file":"a.png","time_s":0})", &error));
  EXPECT_FALSE(ParseFrameRecord(R"({"frame":1,"file":"a.png","time_s":0,"laser_on":1})", &error));
  EXPECT_EQ(error, "key 'laser_on' must be true or false");
  // The delivered pixel format: absent (older recordings) is rgb; a wrong name is refused.
  const auto old_record = ParseFrameRecord(R"({"frame":1,"file":"a.png","time_s":0})", &error);
  ASSERT_TRUE(old_record) << error;
  EXPECT_EQ(old_record->pixel_format, core::PixelFormat::kRgb);
  EXPECT_FALSE(
      ParseFrameRecord(R"({"frame":1,"file":"a.png","time_s":0,"pixel_format":"h264"})", &error));
  EXPECT_EQ(error, "key 'pixel_format' must be one of rgb|yuyv|mjpeg, got \"h264\"");
}

void ExpectRoundTrip(const std::string& format) {
  const fs::path dir = FreshDir(format);
  core::Calibration calib = core::DefaultCalibration(64, 48, 100.0);
  {
    RecordingWriter w(dir.string(), calib, format);
    for (int i = 0; i < 4; ++i) w.Write(RandomFrame(i, 11));
  }
  Replay replay(dir.string());
  EXPECT_EQ(replay.calibration().camera.fx_px, 100.0);
  core::Frame f;
  int n = 0;
  while (replay.Capture(f)) {
    const core::Frame want = RandomFrame(n, 11);
    EXPECT_EQ(cv::norm(f.bgr, want.bgr, cv::NORM_INF), 0.0) << format << " frame " << n;
    EXPECT_EQ(f.index, want.index);
    EXPECT_EQ(f.time_s, want.time_s);
    EXPECT_EQ(f.pan_rad, want.pan_rad);
    EXPECT_EQ(f.tilt_rad, want.tilt_rad);
    EXPECT_EQ(f.exposure_s, want.exposure_s);
    EXPECT_EQ(f.gain, want.gain);
    EXPECT_EQ(f.laser_on, want.laser_on);
    EXPECT_EQ(f.pixel_format, want.pixel_format);
    ++n;
  }
  EXPECT_EQ(n, 4);
  fs::remove_all(dir);
}

TEST(RecordingTest, PngRoundTripIsExact) { ExpectRoundTrip("png"); }
TEST(RecordingTest, ExrRoundTripKeepsEvery8BitLevel) { ExpectRoundTrip("exr"); }

TEST(RecordingTest, TruncatedLastLineIsSkippedButBadMiddleLineIsAnError) {
  const fs::path dir = FreshDir("trunc");
  {
    RecordingWriter w(dir.string(), core::DefaultCalibration(64, 48));
    for (int i = 0; i < 3; ++i) w.Write(RandomFrame(i, 5));
  }
  const fs::path index = dir / "frames.jsonl";
  {
    std::ofstream out(index, std::ios::app);
    out << R"({"frame":3,"file":"frame_00)";  // the writer died mid-line
  }
  Recording rec = ReadRecording(dir.string());
  EXPECT_EQ(rec.frames.size(), 3u);
  ASSERT_EQ(rec.warnings.size(), 1u);
  EXPECT_NE(rec.warnings[0].find("frames.jsonl:4: skipped truncated last line"), std::string::npos)
      << rec.warnings[0];
  // The same cut line in the middle is corruption, reported with file and line.
  {
    std::ofstream out(index, std::ios::app);
    out << "\n" << FormatFrameRecord({3, "frame_000002.png", 0.3}) << "\n";
  }
  try {
    ReadRecording(dir.string());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("frames.jsonl:4: not a JSON object"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// A recording with no frame (an empty frames.jsonl, or only a cut line) is refused: a replay
// of it would score nothing with exit 0.
TEST(RecordingTest, ARecordingWithNoFrameIsRefused) {
  const fs::path dir = FreshDir("empty");
  { RecordingWriter w(dir.string(), core::DefaultCalibration(64, 48)); }
  for (const std::string& index : {std::string(), std::string(R"({"frame":0,"file":"fr)")}) {
    std::ofstream(dir / "frames.jsonl", std::ios::trunc) << index;
    try {
      ReadRecording(dir.string());
      ADD_FAILURE() << "read a recording with no frame";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()),
                (dir / "frames.jsonl").string() +
                    ": holds no frame (an empty recording: record one with roughscan record)");
    }
  }
  fs::remove_all(dir);
}

TEST(RecordingTest, KilledRecorderLeavesEveryListedFrameReadable) {
  const fs::path dir = FreshDir("kill");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The recorder: writes frames until killed.
    RecordingWriter w(dir.string(), core::DefaultCalibration(64, 48));
    for (std::int64_t i = 0;; ++i) w.Write(RandomFrame(i, 99));
  }
  // Kill it mid-stream, once at least 20 lines are there.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(dir / "frames.jsonl");
    std::string line;
    int lines = 0;
    while (std::getline(in, line)) ++lines;
    if (lines >= 20) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  Replay replay(dir.string());
  ASSERT_GE(replay.recording().frames.size(), 20u);
  core::Frame f;
  std::int64_t n = 0;
  while (replay.Capture(f)) {
    EXPECT_EQ(cv::norm(f.bgr, RandomFrame(n, 99).bgr, cv::NORM_INF), 0.0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(static_cast<std::size_t>(n), replay.recording().frames.size());
  fs::remove_all(dir);
}

TEST(RecordingTest, ReplayRefusesToRewriteHistory) {
  const fs::path dir = FreshDir("cmd");
  {
    RecordingWriter w(dir.string(), core::DefaultCalibration(64, 48));
    w.Write(RandomFrame(0, 1));  // laser on, pan 0, tilt -0.25
    w.Write(RandomFrame(1, 1));  // laser off
  }
  Replay replay(dir.string());
  EXPECT_TRUE(replay.SetLaser(true).ok);
  EXPECT_TRUE(replay.SetPanTilt(0.0, -0.25).ok);
  const core::Status s = replay.SetPanTilt(0.5, 0.0);
  EXPECT_EQ(s.message, "replay: the recording was taken at other pan/tilt angles at frame 0");
  core::Frame f;
  ASSERT_TRUE(replay.Capture(f));
  EXPECT_EQ(replay.SetLaser(true).message, "replay: the recording has the laser off at frame 1");
  fs::remove_all(dir);
}

TEST(RecordingTest, NavigationRecordLineKeepsOdometryAndCommandExactly) {
  FrameRecord r;
  r.frame = 7;
  r.file = "frame_000007.png";
  r.time_s = 0.7;
  r.motion = FrameMotion{{2.5 + 1.0 / 3.0, -0.1, 0.7853981633974483}, 0.2, -1.0 / 7.0};
  std::string error;
  const auto back = ParseFrameRecord(FormatFrameRecord(r), &error);
  ASSERT_TRUE(back) << error;
  ASSERT_TRUE(back->motion);
  EXPECT_EQ(back->motion->odometry.x_m, 2.5 + 1.0 / 3.0);  // shortest round trip: exact
  EXPECT_EQ(back->motion->odometry.y_m, -0.1);
  EXPECT_EQ(back->motion->odometry.heading_rad, 0.7853981633974483);
  EXPECT_EQ(back->motion->forward_m_s, 0.2);
  EXPECT_EQ(back->motion->turn_rad_s, -1.0 / 7.0);
  // A plain record has none; one half of the pair, or a short or non-numeric list, is refused.
  r.motion.reset();
  EXPECT_FALSE(ParseFrameRecord(FormatFrameRecord(r), &error)->motion);
  EXPECT_FALSE(
      ParseFrameRecord(R"({"frame":1,"file":"a.png","time_s":0,"odometry":[0,0,0]})", &error));
  EXPECT_EQ(error,
            "key 'command' is missing (a navigation frame has both 'odometry' and 'command')");
  EXPECT_FALSE(ParseFrameRecord(
      R"({"frame":1,"file":"a.png","time_s":0,"odometry":[0,0],"command":[0,0]})", &error));
  EXPECT_EQ(error, "key 'odometry' must be a list of 3 finite numbers");
  EXPECT_FALSE(ParseFrameRecord(
      R"({"frame":1,"file":"a.png","time_s":0,"odometry":[0,0,0],"command":[0,"x"]})", &error));
  EXPECT_EQ(error, "key 'command' must be a list of 2 finite numbers");
}

// Three frames of a navigation recording: driving at 0.2 m/s, then turning.
fs::path NavigationRecording(const std::string& name) {
  const fs::path dir = FreshDir(name);
  RecordingWriter w(dir.string(), core::DefaultCalibration(64, 48));
  const FrameMotion motions[3] = {{{1.0, 0.0, 0.0}, 0.2, 0.0},
                                  {{1.02, 0.0, 0.0}, 0.2, 0.0},
                                  {{1.04, 0.0, 0.05}, 0.2, 0.5}};
  for (int i = 0; i < 3; ++i) {
    core::Frame f = RandomFrame(i, 3);
    f.laser_on = true;
    f.pan_rad = 0.0;
    w.Write(f, &motions[i]);
  }
  return dir;
}

TEST(RecordingTest, ANavigationReplayDrivesAlongTheRecordedOdometry) {
  const fs::path dir = NavigationRecording("drive");
  Replay replay(dir.string());
  ASSERT_TRUE(replay.drives());
  // Before any frame: the first frame's odometry (the start pose).
  EXPECT_EQ(replay.Odometry()->x_m, 1.0);
  core::Frame f;
  ASSERT_TRUE(replay.SetVelocity(0.2, 0.0).ok);
  ASSERT_TRUE(replay.Capture(f));
  ASSERT_TRUE(replay.Capture(f));
  EXPECT_EQ(replay.Odometry()->x_m, 1.02);
  ASSERT_TRUE(replay.SetVelocity(0.2, 0.5).ok);
  ASSERT_TRUE(replay.Capture(f));
  EXPECT_EQ(replay.Odometry()->heading_rad, 0.05);
  EXPECT_FALSE(replay.Capture(f));  // the recording ended
  EXPECT_EQ(replay.divergence(), "");
  fs::remove_all(dir);
}

TEST(RecordingTest, ANavigationReplayStopsWhereItsDecisionsDiffer) {
  const fs::path dir = NavigationRecording("diverge");
  core::Frame f;
  {
    // The recorded run turned at frame 2; this replay keeps driving straight.
    Replay replay(dir.string());
    ASSERT_TRUE(replay.SetVelocity(0.2, 0.0).ok);
    ASSERT_TRUE(replay.Capture(f));
    ASSERT_TRUE(replay.Capture(f));
    EXPECT_FALSE(replay.Capture(f));
    EXPECT_EQ(replay.diverged_at_frame(), 2);
    EXPECT_EQ(replay.divergence(),
              "frame 2 was taken driving at forward 0.2 m/s, turn 0.5 rad/s, the replay commands "
              "forward 0.2 m/s, turn 0 rad/s");
    EXPECT_EQ(replay.taken(), 2u);
    EXPECT_EQ(replay.Odometry()->x_m, 1.02);  // where it stopped
  }
  {
    // A survey the recorded run did not make: the pan/tilt request is the divergence (not
    // an error: the run ends there as at the end of a stream).
    Replay replay(dir.string());
    ASSERT_TRUE(replay.SetVelocity(0.2, 0.0).ok);
    ASSERT_TRUE(replay.Capture(f));
    EXPECT_TRUE(replay.SetPanTilt(0.5, 0.0).ok);
    EXPECT_FALSE(replay.Capture(f));
    EXPECT_EQ(replay.diverged_at_frame(), 1);
    EXPECT_EQ(replay.divergence().rfind("frame 1 was taken at pan 0.00 / tilt -14.32 deg, the "
                                        "replay asks for 28.65 / 0.00 deg",
                                        0),
              0u)
        << replay.divergence();
  }
  {
    // The laser: switched off where the recording kept it on.
    Replay replay(dir.string());
    ASSERT_TRUE(replay.SetVelocity(0.2, 0.0).ok);
    EXPECT_TRUE(replay.SetLaser(false).ok);
    EXPECT_FALSE(replay.Capture(f));
    EXPECT_EQ(replay.divergence(), "the recording has the laser on at frame 0, the replay switches "
                                   "it off");
  }
  fs::remove_all(dir);
}

TEST(RecordingTest, APlainRecordingIsNoPlatform) {
  const fs::path dir = FreshDir("plain");
  {
    RecordingWriter w(dir.string(), core::DefaultCalibration(64, 48));
    w.Write(RandomFrame(0, 1));
  }
  Replay replay(dir.string());
  EXPECT_FALSE(replay.drives());
  EXPECT_FALSE(replay.Odometry());
  EXPECT_FALSE(replay.SetVelocity(0.2, 0.0).ok);
  fs::remove_all(dir);
}

TEST(RecordingTest, WriterRefusesAnExistingRecordingAndBadFormat) {
  const fs::path dir = FreshDir("twice");
  { RecordingWriter w(dir.string(), core::DefaultCalibration()); }
  EXPECT_THROW(RecordingWriter(dir.string(), core::DefaultCalibration()), std::runtime_error);
  EXPECT_THROW(RecordingWriter((dir / "x").string(), core::DefaultCalibration(), "jpg"),
               std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::hw
