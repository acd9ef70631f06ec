// A recording played back as a sensor head (`--backend replay:DIR`): frames come out in
// recorded order with their recorded time, pan/tilt, exposure, gain and laser state, and
// the recording's calibration. Commands cannot change the past: SetLaser and SetPanTilt
// succeed only when they ask for what was recorded next, and otherwise say so.
#pragma once

#include <string>

#include "core/base/sensor_head.hpp"
#include "hw/recording.hpp"

namespace roughscan::hw {

class Replay : public core::SensorHead {
 public:
  // Reads DIR/frames.jsonl (see ReadRecording); throws std::runtime_error naming the file.
  explicit Replay(const std::string& dir);

  bool Capture(core::Frame& frame) override;
  core::Status SetLaser(bool on) override;
  core::Status SetPanTilt(double pan_rad, double tilt_rad) override;
  const core::Calibration& calibration() const override { return recording_.calibration; }

  const Recording& recording() const { return recording_; }
  std::size_t remaining() const { return recording_.frames.size() - next_; }

 private:
  Recording recording_;
  std::size_t next_ = 0;
};

}  // namespace roughscan::hw
