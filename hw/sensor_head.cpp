#include "hw/sensor_head.hpp"

#include <chrono>

namespace roughscan::hw {

CameraOptions CameraOptionsFor(const HardwareCameraConfig& c, const core::SensorDescription& sensor,
                               const core::ExposureControlConfig& exposure_control) {
  CameraOptions o;
  o.source = c.device;
  o.width_px = c.width_px > 0 ? c.width_px : sensor.camera.width_px;
  o.height_px = c.height_px > 0 ? c.height_px : sensor.camera.height_px;
  o.fps = c.fps > 0 ? c.fps : sensor.camera.fps;
  o.exposure_s = sensor.camera.exposure_s;
  o.gain = sensor.camera.gain;
  o.gain_device_unity = c.gain_device_unity;
  o.pixel_format = c.pixel_format;
  o.exposure_control = exposure_control;
  return o;
}

PtuOptions PtuOptionsFor(const HardwarePtuConfig& c) {
  PtuOptions o;
  o.port = c.port;
  o.baud = c.baud;
  o.reply_timeout = std::chrono::milliseconds(static_cast<long>(c.reply_timeout_s * 1000));
  o.retries = c.retries;
  return o;
}

LaserSwitchOptions LaserOptionsFor(const HardwareLaserConfig& c) {
  LaserSwitchOptions o;
  o.mode = c.mode;
  o.port = c.port;
  o.baud = c.baud;
  o.active_high = c.active_high;
  o.on_command = UnescapeCommand(c.on_command);
  o.off_command = UnescapeCommand(c.off_command);
  o.ack = c.ack;
  return o;
}

HardwareSensorHead::HardwareSensorHead(const HardwareConfig& config,
                                       const core::SensorDescription& sensor,
                                       const core::ExposureControlConfig& exposure_control,
                                       const core::Calibration& calibration)
    : calibration_(calibration), laser_(LaserOptionsFor(config.laser)) {
  // Camera first (the one device every run needs), then the optional ones; the image
  // size is the geometry's (a calibration file's camera may differ from the description).
  core::SensorDescription sized = sensor;
  sized.camera.width_px = calibration.camera.width_px;
  sized.camera.height_px = calibration.camera.height_px;
  try {
    camera_.Open(CameraOptionsFor(config.camera, sized, exposure_control));
  } catch (const CameraError& e) {
    throw DeviceUnavailable(e.what());
  }
  if (!config.ptu.port.empty()) {
    ptu_ = std::make_unique<PanTiltUnit>(PtuOptionsFor(config.ptu));
    if (core::Status s = ptu_->Connect(); !s.ok) throw DeviceUnavailable(s.message);
  }
  if (core::Status s = laser_.Open(); !s.ok) throw DeviceUnavailable(s.message);
}

bool HardwareSensorHead::Capture(core::Frame& frame) {
  // The laser state first: the camera's exposure loop meters the frame as it reads it.
  frame.laser_on = laser_.on();
  if (!camera_.Read(frame)) return false;
  frame.pan_rad = pan_rad_;
  frame.tilt_rad = tilt_rad_;
  return true;
}

core::Status HardwareSensorHead::SetLaser(bool on) { return laser_.Set(on); }

core::Status HardwareSensorHead::SetPanTilt(double pan_rad, double tilt_rad) {
  if (!ptu_) {
    if (pan_rad == 0.0 && tilt_rad == 0.0) return core::Status::Ok();
    return core::Status::Error("no pan/tilt unit configured (hardware.ptu.port is empty)");
  }
  core::Status s = ptu_->MoveTo(pan_rad, tilt_rad, /*await=*/true);
  if (s.ok) {
    pan_rad_ = pan_rad;
    tilt_rad_ = tilt_rad;
  }
  return s;
}

}  // namespace roughscan::hw
