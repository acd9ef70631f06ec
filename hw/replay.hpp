// A recording played back as a sensor head (`--backend replay:DIR`): frames come out in
// recorded order with their recorded time, pan/tilt, exposure, gain and laser state, and
// the recording's calibration. Commands cannot change the past: SetLaser and SetPanTilt
// succeed only when they ask for what was recorded next, and otherwise say so.
//
// A navigation recording (every frame has its odometry and command, hw/recording.hpp) is
// also the platform: Odometry() is the recorded odometry of the last frame taken (of the
// first frame before any), and the replayed navigation drives open loop along the recorded
// path. Its decisions are checked against the recording instead of refused: the velocity
// held when a frame is taken must be the one recorded with it, and a pan/tilt or laser
// request must be what comes next. The first request that differs is the divergence: the
// replay keeps its reason, takes no more frames, and the run ends there (a stream that
// ended), so a changed navigation core shows where it first decides otherwise.
#pragma once

#include <string>

#include "core/base/sensor_head.hpp"
#include "hw/recording.hpp"

namespace roughscan::hw {

class Replay : public core::SensorHead, public core::Platform {
 public:
  // Reads DIR/frames.jsonl (see ReadRecording); throws std::runtime_error naming the file.
  explicit Replay(const std::string& dir);

  bool Capture(core::Frame& frame) override;
  core::Status SetLaser(bool on) override;
  core::Status SetPanTilt(double pan_rad, double tilt_rad) override;
  const core::Calibration& calibration() const override { return recording_.calibration; }

  // The platform (meaningful when drives()): the held command, the recorded odometry.
  core::Status SetVelocity(double forward_m_s, double turn_rad_s) override;
  std::optional<core::Pose2> Odometry() const override;

  // True when every recorded frame has its odometry and command (a navigation recording).
  bool drives() const { return drives_; }
  // The first request that differed from the recording ("" while none did).
  const std::string& divergence() const { return divergence_; }
  std::int64_t diverged_at_frame() const { return diverged_at_frame_; }

  const Recording& recording() const { return recording_; }
  std::size_t remaining() const { return recording_.frames.size() - next_; }
  std::size_t taken() const { return next_; }

 private:
  void Diverge(const FrameRecord& next, const std::string& what);

  Recording recording_;
  std::size_t next_ = 0;
  bool drives_ = false;
  double forward_m_s_ = 0.0;  // the held velocity command
  double turn_rad_s_ = 0.0;
  std::string divergence_;
  std::int64_t diverged_at_frame_ = -1;
};

}  // namespace roughscan::hw
