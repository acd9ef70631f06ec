#include "hw/replay.hpp"

#include <cmath>
#include <filesystem>

#include "core/base/math.hpp"
#include "hw/image_io.hpp"

namespace roughscan::hw {

Replay::Replay(const std::string& dir) : recording_(ReadRecording(dir)) {}

bool Replay::Capture(core::Frame& frame) {
  if (next_ >= recording_.frames.size()) return false;
  const FrameRecord& r = recording_.frames[next_++];
  frame.bgr = ReadFrameImage((std::filesystem::path(recording_.dir) / r.file).string());
  frame.index = r.frame;
  frame.time_s = r.time_s;
  frame.pan_rad = r.pan_rad;
  frame.tilt_rad = r.tilt_rad;
  frame.exposure_s = r.exposure_s;
  frame.gain = r.gain;
  frame.laser_on = r.laser_on;
  frame.pixel_format = r.pixel_format;
  return true;
}

core::Status Replay::SetLaser(bool on) {
  if (next_ < recording_.frames.size() && recording_.frames[next_].laser_on != on)
    return core::Status::Error(std::string("replay: the recording has the laser ") +
                               (on ? "off" : "on") + " at frame " +
                               std::to_string(recording_.frames[next_].frame));
  return core::Status::Ok();
}

core::Status Replay::SetPanTilt(double pan_rad, double tilt_rad) {
  if (next_ >= recording_.frames.size()) return core::Status::Ok();
  const FrameRecord& r = recording_.frames[next_];
  // Within 0.1 degree of the recorded angles counts as the same pose.
  constexpr double kTolRad = 0.1 * core::kDegToRad;
  if (std::abs(r.pan_rad - pan_rad) > kTolRad || std::abs(r.tilt_rad - tilt_rad) > kTolRad)
    return core::Status::Error(
        "replay: the recording was taken at other pan/tilt angles at frame " +
        std::to_string(r.frame));
  return core::Status::Ok();
}

}  // namespace roughscan::hw
