// The real sensor head (`backend: hw`): camera + optional pan/tilt unit + optional laser
// switch behind core::SensorHead. Each frame carries the laser state and the pan/tilt
// angles of the moment it was taken (the commanded angles once the unit reported the
// move done).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "core/base/sensor_description.hpp"
#include "core/base/sensor_head.hpp"
#include "core/measure/exposure_control.hpp"
#include "hw/camera.hpp"
#include "hw/config.hpp"
#include "hw/laser_switch.hpp"
#include "hw/pan_tilt_unit.hpp"

namespace roughscan::hw {

// A device of the head could not be opened: absent or busy. `what()` is one line.
class DeviceUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The camera options a HardwareConfig asks for: the device and its size/rate (zero takes
// the sensor description's), the start exposure and the exposure loop.
CameraOptions CameraOptionsFor(const HardwareCameraConfig& config,
                               const core::SensorDescription& sensor,
                               const core::ExposureControlConfig& exposure_control);
PtuOptions PtuOptionsFor(const HardwarePtuConfig& config);
LaserSwitchOptions LaserOptionsFor(const HardwareLaserConfig& config);

class HardwareSensorHead : public core::SensorHead {
 public:
  // Opens every configured device for the described sensor head (`calibration` is its
  // geometry, from the description or a calibration file); throws DeviceUnavailable
  // naming the first that fails.
  HardwareSensorHead(const HardwareConfig& config, const core::SensorDescription& sensor,
                     const core::ExposureControlConfig& exposure_control,
                     const core::Calibration& calibration);

  bool Capture(core::Frame& frame) override;
  core::Status SetLaser(bool on) override;
  core::Status SetPanTilt(double pan_rad, double tilt_rad) override;
  const core::Calibration& calibration() const override { return calibration_; }

  const Camera& camera() const { return camera_; }

 private:
  core::Calibration calibration_;
  Camera camera_;
  std::unique_ptr<PanTiltUnit> ptu_;
  LaserSwitch laser_;
  double pan_rad_ = 0.0;
  double tilt_rad_ = 0.0;
};

}  // namespace roughscan::hw
