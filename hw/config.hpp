// The `hardware:` section of a scenario: which devices the `hw` backend opens and how.
// Keys, units and ranges are listed once in VisitFields (core/config_schema.hpp).
//
//   hardware:
//     camera: {device: /dev/video0}
// The camera's size, rate and start exposure come from `sensor.camera` (core's
// SensorDescription) and its exposure loop from `sensor.camera.exposure_control`, the same
// keys the simulator reads. Header and hw/config.cpp only: the scenario library validates
// this section through roughscan_hw_config without linking any device code.
//     ptu: {port: /dev/ttyUSB0, baud: 9600}
//     laser: {mode: rts, port: /dev/ttyUSB1}
#pragma once

#include <string>

#include "core/base/config_schema.hpp"
#include "hw/camera_format.hpp"
#include "hw/laser_switch.hpp"

namespace roughscan::hw {

struct HardwareCameraConfig {
  std::string device{"0"};  // index, /dev/videoN, a video file or an image sequence
  int width_px{0};          // 0: sensor.camera.width_px
  int height_px{0};         // 0: sensor.camera.height_px
  double fps{0.0};          // 0: sensor.camera.fps
  double gain_device_unity{0.0};
  CameraFormatRequest pixel_format{CameraFormatRequest::kAuto};

  template <class V>
  void VisitFields(V& v) {
    v.Field("device", device,
            {.doc = "camera: V4L2 index or /dev/videoN, or a video file / image sequence "
                    "(printf pattern or directory) standing in for it"});
    v.Field("width_px", width_px,
            {.doc = "capture width; 0 takes sensor.camera.width_px",
             .unit = "px",
             .min = 0,
             .max = 8192});
    v.Field("height_px", height_px,
            {.doc = "capture height; 0 takes sensor.camera.height_px",
             .unit = "px",
             .min = 0,
             .max = 8192});
    v.Field(
        "fps", fps,
        {.doc = "capture rate; 0 takes sensor.camera.fps", .unit = "1/s", .min = 0, .max = 1000});
    v.Field("gain_device_unity", gain_device_unity,
            {.doc = "V4L2 gain value meaning a factor of 1; 0 takes the device's value at open",
             .min = 0,
             .max = 1e6});
    v.Field("pixel_format", pixel_format,
            {.doc = "format asked of a V4L2 device: auto takes YUYV (uncompressed) if the "
                    "device gives it at the asked size and rate, else MJPEG; yuyv or mjpeg "
                    "insist, and a device that refuses it stops the run naming the formats it "
                    "offers; ignored for files"});
  }
};

struct HardwarePtuConfig {
  std::string port;  // empty: no pan/tilt unit
  int baud{9600};
  double reply_timeout_s{0.5};
  int retries{2};

  template <class V>
  void VisitFields(V& v) {
    v.Field("port", port, {.doc = "serial port of the FLIR/DP pan/tilt unit; empty: none"});
    v.Field("baud", baud,
            {.doc = "baud rate (1200..230400, a standard rate)",
             .unit = "1/s",
             .min = 1200,
             .max = 230400});
    v.Field(
        "reply_timeout_s", reply_timeout_s,
        {.doc = "time the unit has to answer one command", .unit = "s", .min = 0.01, .max = 30});
    v.Field("retries", retries, {.doc = "extra attempts after a lost reply", .min = 0, .max = 10});
  }
};

struct HardwareLaserConfig {
  LaserSwitchMode mode{LaserSwitchMode::kNone};
  std::string port;
  int baud{9600};
  bool active_high{true};
  std::string on_command{"L1\\n"};
  std::string off_command{"L0\\n"};
  std::string ack;

  template <class V>
  void VisitFields(V& v) {
    v.Field("mode", mode,
            {.doc = "how the laser is switched: not at all, a serial port's RTS or DTR line, or "
                    "a command string"});
    v.Field("port", port, {.doc = "serial port of the switch (rts, dtr, command)"});
    v.Field("baud", baud,
            {.doc = "baud rate (command mode)", .unit = "1/s", .min = 1200, .max = 230400});
    v.Field("active_high", active_high,
            {.doc = "rts/dtr: the laser is on when the line is raised"});
    v.Field("on_command", on_command,
            {.doc = "command mode: bytes that switch on (escapes \\n \\r \\t \\xHH)"});
    v.Field("off_command", off_command, {.doc = "command mode: bytes that switch off"});
    v.Field("ack", ack, {.doc = "command mode: reply to wait for; empty: do not wait"});
  }
};

struct HardwareConfig {
  HardwareCameraConfig camera;
  HardwarePtuConfig ptu;
  HardwareLaserConfig laser;

  template <class V>
  void VisitFields(V& v) {
    v.Section("camera", camera, "the colour camera");
    v.Section("ptu", ptu, "the pan/tilt unit");
    v.Section("laser", laser, "the laser switch");
  }
  // Cross-field rules; throws core::ConfigError("hardware.KEY", ...).
  void Validate() const;
};

// Turns "\n", "\r", "\t", "\\" and "\xHH" escapes of a YAML command string into bytes;
// throws std::invalid_argument naming a bad escape.
std::string UnescapeCommand(const std::string& text);

}  // namespace roughscan::hw
