#include "hw/replay.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/base/math.hpp"
#include "hw/image_io.hpp"

namespace roughscan::hw {

namespace {

// Within 0.1 degree of the recorded angles counts as the same pose.
constexpr double kPanTiltTolRad = 0.1 * core::kDegToRad;

// A replayed command is the recorded one when it agrees to 1e-9 (relative, or absolute
// near 0): the recording keeps its numbers exactly, so a faithful replay computes the same
// doubles, and only a different decision differs by more.
bool SameCommand(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

std::string Velocity(double forward_m_s, double turn_rad_s) {
  char text[96];
  std::snprintf(text, sizeof text, "forward %.6g m/s, turn %.6g rad/s", forward_m_s, turn_rad_s);
  return text;
}

}  // namespace

Replay::Replay(const std::string& dir) : recording_(ReadRecording(dir)) {
  drives_ = !recording_.frames.empty();
  for (const FrameRecord& r : recording_.frames) drives_ = drives_ && r.motion.has_value();
}

void Replay::Diverge(const FrameRecord& next, const std::string& what) {
  if (!divergence_.empty()) return;
  divergence_ = what;
  diverged_at_frame_ = next.frame;
}

bool Replay::Capture(core::Frame& frame) {
  if (next_ >= recording_.frames.size() || !divergence_.empty()) return false;
  const FrameRecord& r = recording_.frames[next_];
  if (drives_ && (!SameCommand(forward_m_s_, r.motion->forward_m_s) ||
                  !SameCommand(turn_rad_s_, r.motion->turn_rad_s))) {
    Diverge(r, "frame " + std::to_string(r.frame) + " was taken driving at " +
                   Velocity(r.motion->forward_m_s, r.motion->turn_rad_s) +
                   ", the replay commands " + Velocity(forward_m_s_, turn_rad_s_));
    return false;
  }
  ++next_;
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
  if (next_ < recording_.frames.size() && recording_.frames[next_].laser_on != on) {
    const FrameRecord& r = recording_.frames[next_];
    const std::string what = std::string("the recording has the laser ") + (on ? "off" : "on") +
                             " at frame " + std::to_string(r.frame);
    if (drives_) {
      Diverge(r, what + ", the replay switches it " + (on ? "on" : "off"));
      return core::Status::Ok();
    }
    return core::Status::Error("replay: " + what);
  }
  return core::Status::Ok();
}

core::Status Replay::SetPanTilt(double pan_rad, double tilt_rad) {
  if (next_ >= recording_.frames.size()) return core::Status::Ok();
  const FrameRecord& r = recording_.frames[next_];
  if (std::abs(r.pan_rad - pan_rad) > kPanTiltTolRad ||
      std::abs(r.tilt_rad - tilt_rad) > kPanTiltTolRad) {
    if (drives_) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "frame %lld was taken at pan %.2f / tilt %.2f deg, the replay asks for "
                    "%.2f / %.2f deg",
                    static_cast<long long>(r.frame), r.pan_rad / core::kDegToRad,
                    r.tilt_rad / core::kDegToRad, pan_rad / core::kDegToRad,
                    tilt_rad / core::kDegToRad);
      Diverge(r, text);
      return core::Status::Ok();
    }
    return core::Status::Error(
        "replay: the recording was taken at other pan/tilt angles at frame " +
        std::to_string(r.frame));
  }
  return core::Status::Ok();
}

core::Status Replay::SetVelocity(double forward_m_s, double turn_rad_s) {
  if (!drives_)
    return core::Status::Error(
        "replay: the recording has no odometry and commands (not a navigation recording)");
  forward_m_s_ = forward_m_s;
  turn_rad_s_ = turn_rad_s;
  return core::Status::Ok();
}

std::optional<core::Pose2> Replay::Odometry() const {
  if (!drives_) return std::nullopt;
  return recording_.frames[next_ == 0 ? 0 : next_ - 1].motion->odometry;
}

}  // namespace roughscan::hw
