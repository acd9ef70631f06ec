// The real head (camera + pan/tilt unit) in the one run that moves the unit mid-stream: a
// survey (core::Survey, the code navigation runs). The camera is an image sequence and the
// unit the pty emulator; the unit is unplugged after the first view. The survey must end
// with one message naming the port (no hang, no exception), keep the views it took, and
// leave the head usable for the frames that do not need the unit.
#include "hw/sensor_head.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <numbers>

#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"
#include "core/base/sensor_description.hpp"
#include "core/survey/survey.hpp"
#include "hw/image_io.hpp"
#include "tests/hw/ptu_emulator.hpp"

namespace roughscan::hw {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kDeg = std::numbers::pi / 180.0;

fs::path FreshDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("roughscan_head_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A head (the real one inside) whose pan/tilt unit is unplugged once `captures_before_unplug` frames were read:
// the device vanishes between two moves of the survey.
class UnplugAfter : public core::SensorHead {
 public:
  UnplugAfter(HardwareSensorHead& inner, testing::PtuEmulator& emu, int captures_before_unplug)
      : inner_(inner), emu_(emu), left_(captures_before_unplug) {}
  bool Capture(core::Frame& frame) override {
    const bool ok = inner_.Capture(frame);
    if (ok && --left_ == 0) emu_.Unplug();
    captured_ += ok;
    return ok;
  }
  // No laser switch is configured (mode none cannot switch off), and the laser is not
  // what this test is about: the survey's laser commands are accepted here.
  core::Status SetLaser(bool) override { return core::Status::Ok(); }
  core::Status SetPanTilt(double pan_rad, double tilt_rad) override {
    return inner_.SetPanTilt(pan_rad, tilt_rad);
  }
  const core::Calibration& calibration() const override { return inner_.calibration(); }
  int captured() const { return captured_; }

 private:
  HardwareSensorHead& inner_;
  testing::PtuEmulator& emu_;
  int left_;
  int captured_ = 0;
};

TEST(HardwareSensorHeadTest, PanTiltUnitVanishingMidSurveyEndsItWithOneLineNamingThePort) {
  // 12 grey frames with a few-pixel texture, as image files of a sequence.
  const fs::path dir = FreshDir("survey");
  cv::Mat img(240, 320, CV_8UC3);
  cv::RNG rng(3);
  for (int i = 0; i < 12; ++i) {
    rng.fill(img, cv::RNG::UNIFORM, 40, 160);
    char name[32];
    std::snprintf(name, sizeof name, "f%03d.png", i);
    WriteImage((dir / name).string(), img);
  }
  testing::PtuEmulator emu((dir / "ptu").string());

  HardwareConfig config;
  config.camera.device = (dir / "f%03d.png").string();
  config.ptu.port = emu.path();
  config.ptu.reply_timeout_s = 0.15;
  config.ptu.retries = 1;
  core::SensorDescription sensor;
  const core::Calibration calibration = core::DefaultCalibrationFor(sensor);
  HardwareSensorHead head(config, sensor, core::ExposureControlConfig{}, calibration);

  // Three pans x the tilts to the horizon; settle 1 frame per move (2 captures per view).
  core::SurveyOptions options;
  options.pans_rad = {-20 * kDeg, 0.0, 20 * kDeg};
  const std::size_t views_per_pan = core::SurveyTilts(calibration, options.tilt_step_rad).size();
  ASSERT_GE(views_per_pan, 2u);
  UnplugAfter guarded(head, emu, /*captures_before_unplug=*/2);
  core::Survey survey(guarded, options);
  std::vector<core::SurveyView> views;
  const auto t0 = Clock::now();
  const core::Status s = survey.Run(views);
  const auto took_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count();

  // One message naming the port and why; the unit's timeouts bound the wait.
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find(emu.path()), std::string::npos) << s.message;
  EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
  EXPECT_LT(took_ms, 3000) << took_ms;
  // The view taken before the unit vanished is kept, at the pose it was taken from.
  ASSERT_EQ(views.size(), 1u);
  EXPECT_DOUBLE_EQ(views[0].pan_rad, -20 * kDeg);
  EXPECT_EQ(views[0].bgr.size(), cv::Size(320, 240));
  EXPECT_EQ(guarded.captured(), 2);
  // The camera still delivers (a roughness run needs no pan/tilt unit), with the last
  // pose the unit confirmed.
  core::Frame frame;
  ASSERT_TRUE(head.Capture(frame));
  EXPECT_DOUBLE_EQ(frame.pan_rad, -20 * kDeg);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::hw
