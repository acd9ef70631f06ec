// What every backend knows about the sensor head, whatever produces its frames (the
// simulator, the real camera and laser, a recording): the camera's image size, focal
// length and frame rate, its manual (start) exposure, and the laser planes' count and
// spacing, plus the calibration file that replaces the default geometry. The simulator
// adds its radiometric model of camera and laser to this (sim/config.hpp); the hardware
// head and replays use it as it is. The scenario keys are `sensor.camera.*`,
// `sensor.laser.*` and `sensor.calibration` (docs/scenarios.md).
#pragma once

#include <string>

#include "core/base/calibration.hpp"
#include "core/base/config_schema.hpp"
#include "core/base/math.hpp"

namespace roughscan::core {

// The camera as the measurement sees it: pixels, pinhole focal length, timing.
struct CameraDescription {
  int width_px{320};
  int height_px{240};
  double focal_px{450.0};    // used when no calibration file is given
  double fps{10.0};          // @pre > 0
  double exposure_s{0.005};  // fixed exposure, or the exposure loop's start value
  double gain{1.0};          // analogue gain (1: the full well maps to full scale)
  // The default head's camera pose (docs/geometry.md): height above the ground and the
  // optical axis's angle below horizontal; a calibration file gives its own pose.
  double height_m{kDefaultCameraHeightM};
  double look_down_deg{45.0};

  template <class V>
  void VisitFields(V& v) {
    v.Field("width_px", width_px, {.doc = "image width", .unit = "px", .min = 16, .max = 8192});
    v.Field("height_px", height_px, {.doc = "image height", .unit = "px", .min = 16, .max = 8192});
    v.Field("focal_px", focal_px,
            {.doc = "focal length (used when no calibration file is given)",
             .unit = "px",
             .min = 0,
             .min_exclusive = true,
             .max = 1e5});
    v.Field("fps", fps,
            {.doc = "frame rate", .unit = "1/s", .min = 0, .min_exclusive = true, .max = 1000});
    v.Field("exposure_s", exposure_s,
            {.doc = "exposure time (fixed, or the exposure loop's start)",
             .unit = "s",
             .min = 1e-6,
             .max = 10});
    v.Field("gain", gain,
            {.doc = "analogue gain (fixed, or the exposure loop's start)", .min = 1, .max = 64});
    v.Field("height_m", height_m,
            {.doc = "default head: camera height above the ground",
             .unit = "m",
             .min = 0.05,
             .max = 5});
    v.Field("look_down_deg", look_down_deg,
            {.doc = "default head: camera optical axis below horizontal",
             .unit = "deg",
             .min = 5,
             .max = 90});
  }
};

// The laser planes of the default head (a calibration file gives its own planes).
struct LaserDescription {
  double wavelength_nm{650.0};
  int stripes{1};
  // Spacing of the parallel planes along travel. 80 mm leaves each of three planes'
  // stripe windows (cut at the midpoint to the neighbour) at least +-20 mm of height on
  // every row, more than the relief of the shipped surfaces; 30 mm left less than +-15 mm
  // and lost the stripe to its neighbour's window (docs/geometry.md).
  double stripe_spacing_m{0.08};
  // Distance of the first plane ahead of the camera along travel (docs/geometry.md): at
  // 0.27 m the camera's optical axis meets the ground on the stripe, which it views 45
  // degrees down; a nearer plane is viewed more steeply, so relief hides less of it.
  double ahead_m{0.27};

  template <class V>
  void VisitFields(V& v) {
    v.Field("wavelength_nm", wavelength_nm,
            {.doc = "laser wavelength", .unit = "nm", .min = 380, .max = 1100});
    v.Field("stripes", stripes, {.doc = "parallel stripes", .min = 1, .max = 8});
    v.Field("stripe_spacing_m", stripe_spacing_m,
            {.doc = "default head: spacing of parallel stripes along travel",
             .unit = "m",
             .min = 0.001,
             .max = 1});
    v.Field("ahead_m", ahead_m,
            {.doc = "default head: distance of the first plane ahead of the camera along travel",
             .unit = "m",
             .min = 0.05,
             .max = 2});
  }
};

struct SensorDescription {
  CameraDescription camera;
  LaserDescription laser;
  std::string calibration;  // calibration YAML; empty: the default head
};

// The default head for a description: core::DefaultCalibration with the camera's size,
// focal length and pose and the laser's stripe count, spacing and distance (the calibration file,
// when the description names one, is loaded by the caller: it can fail and needs a location).
inline Calibration DefaultCalibrationFor(const SensorDescription& sensor) {
  return DefaultCalibration(sensor.camera.width_px, sensor.camera.height_px, sensor.camera.focal_px,
                            sensor.laser.stripes, sensor.laser.stripe_spacing_m,
                            sensor.laser.ahead_m, sensor.camera.height_m,
                            DegToRad(sensor.camera.look_down_deg));
}

}  // namespace roughscan::core
