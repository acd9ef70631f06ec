// GuardedHead (app/fault_guard.hpp) on a scripted sensor head: the three ways a stream
// ends early — a device error, a live camera that stops delivering, a stop signal — and the
// one way it ends normally (a finite source running out), each with the frame count kept.
// The end-to-end cases (the executable on a replay or an image-directory camera cut short)
// are in tests/reliability/fault_test.cpp.
#include "app/fault_guard.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;

// Delivers `frames` frames, then either throws (`throw_at_end`) or returns false.
class ScriptedHead : public core::SensorHead {
 public:
  ScriptedHead(int frames, bool throw_at_end) : frames_(frames), throw_at_end_(throw_at_end) {}
  bool Capture(core::Frame& frame) override {
    if (delivered_ == frames_) {
      if (throw_at_end_) throw std::runtime_error("VIDIOC_DQBUF: No such device\n(errno 19)");
      return false;
    }
    frame.index = delivered_++;
    return true;
  }
  core::Status SetLaser(bool) override { return core::Status::Ok(); }
  core::Status SetPanTilt(double, double) override { return core::Status::Ok(); }
  const core::Calibration& calibration() const override { return calibration_; }

 private:
  int frames_;
  bool throw_at_end_;
  int delivered_ = 0;
  core::Calibration calibration_;
};

int CaptureAll(GuardedHead& head) {
  core::Frame frame;
  int n = 0;
  while (head.Capture(frame)) ++n;
  return n;
}

TEST(FaultGuardTest, ADeviceErrorEndsTheStreamWithItsMessageOnOneLine) {
  GuardedHead head(std::make_shared<ScriptedHead>(5, true), true, "camera /dev/video0");
  EXPECT_EQ(CaptureAll(head), 5);
  ASSERT_TRUE(head.ended_early());
  EXPECT_EQ(head.early_end().frames, 5);
  EXPECT_EQ(head.early_end().reason,
            "camera /dev/video0 lost after 5 frames: VIDIOC_DQBUF: No such device; (errno 19)");
  EXPECT_EQ(EarlyEndExitCode(head.early_end()), 1);
  core::Frame frame;
  EXPECT_FALSE(head.Capture(frame));  // stays ended: the device is not asked again
}

TEST(FaultGuardTest, ALiveCameraThatStopsDeliveringIsALostDevice) {
  GuardedHead head(std::make_shared<ScriptedHead>(3, false), true, "camera 0");
  EXPECT_EQ(CaptureAll(head), 3);
  ASSERT_TRUE(head.ended_early());
  EXPECT_EQ(head.early_end().reason, "camera 0 stopped delivering frames after 3");
  EXPECT_EQ(head.early_end().frames, 3);
}

TEST(FaultGuardTest, AFiniteSourceThatRunsOutEndsNormally) {
  GuardedHead head(std::make_shared<ScriptedHead>(4, false), false, "camera run.avi");
  EXPECT_EQ(CaptureAll(head), 4);
  EXPECT_FALSE(head.ended_early());
}

TEST(FaultGuardTest, OnlyALiveDeviceIsAnEndlessStream) {
  const fs::path dir = fs::temp_directory_path() / "roughscan_fault_guard_endless";
  fs::create_directories(dir);
  std::ofstream(dir / "run.avi") << "x";
  EXPECT_TRUE(EndlessStream("hw", "/dev/video0"));
  EXPECT_TRUE(EndlessStream("hw", "2"));
  EXPECT_FALSE(EndlessStream("hw", (dir / "run.avi").string()));          // a video file
  EXPECT_FALSE(EndlessStream("hw", (dir / "frame_%06d.png").string()));   // an image pattern
  EXPECT_FALSE(EndlessStream("hw", dir.string()));                        // an image directory
  EXPECT_FALSE(EndlessStream("sim", "/dev/video0"));
  EXPECT_FALSE(EndlessStream("replay:rec", "/dev/video0"));
  fs::remove_all(dir);
}

// Last in the file: the handler's flag stays set for the rest of the process (a second
// signal would end it), and ctest runs each case in a process of its own.
TEST(FaultGuardTest, AStopSignalEndsTheStreamBeforeTheNextCapture) {
  auto inner = std::make_shared<ScriptedHead>(100, false);
  GuardedHead head(inner, true, "camera");
  core::Frame frame;
  ASSERT_TRUE(head.Capture(frame));
  ASSERT_TRUE(head.Capture(frame));
  std::raise(SIGTERM);  // the guard's handler only records it
  EXPECT_FALSE(head.Capture(frame));
  ASSERT_TRUE(head.ended_early());
  EXPECT_EQ(head.early_end().reason, "interrupted by SIGTERM");
  EXPECT_EQ(head.early_end().frames, 2);
  EXPECT_EQ(EarlyEndExitCode(head.early_end()), 128 + SIGTERM);
}

}  // namespace
}  // namespace roughscan::app
