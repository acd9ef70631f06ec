// What the core needs from a robot: a sensor head (camera + laser + pan/tilt) and a
// platform (motion commands, optional odometry). sim/ and hw/ implement these; app/ picks
// one. Hardware paths report failures as a Status and recover where they can.
#pragma once

#include <optional>
#include <string>

#include "core/base/calibration.hpp"
#include "core/base/frame.hpp"

namespace roughscan::core {

struct Status {
  bool ok = true;
  std::string message;  // empty when ok
  static Status Ok() { return {}; }
  static Status Error(std::string m) { return {false, std::move(m)}; }
};

class SensorHead {
 public:
  virtual ~SensorHead() = default;
  // Fills `frame` with the next image. Returns false at the end of a finite stream
  // (recording, video file); throws std::runtime_error on a device failure it cannot mend.
  virtual bool Capture(Frame& frame) = 0;
  virtual Status SetLaser(bool on) = 0;
  virtual Status SetPanTilt(double pan_rad, double tilt_rad) = 0;
  virtual const Calibration& calibration() const = 0;
};

// Planar robot pose in the world (odometry or, in the simulator, the truth).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
};

class Platform {
 public:
  virtual ~Platform() = default;
  // Forward speed along the heading and turn rate; the platform holds them until changed.
  virtual Status SetVelocity(double forward_m_s, double turn_rad_s) = 0;
  // Odometry when the platform has it.
  virtual std::optional<Pose2> Odometry() const = 0;
};

}  // namespace roughscan::core
