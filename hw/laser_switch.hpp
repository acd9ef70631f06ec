// Switching the laser stripe on and off: through a serial port's RTS or DTR line (a
// transistor or relay on the line, see docs/hardware.md for the wiring), or by sending a
// command string to a microcontroller on a serial port. Mode "none" leaves the laser
// always on (and reports that it cannot be switched).
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "core/base/choice.hpp"
#include "core/base/sensor_head.hpp"
#include "hw/serial_port.hpp"

namespace roughscan::hw {

// hardware.laser.mode: how the laser is switched.
enum class LaserSwitchMode { kNone, kRts, kDtr, kCommand };
inline constexpr core::ChoiceTable<LaserSwitchMode, 4> kLaserSwitchModeNames{
    {{LaserSwitchMode::kNone, "none"},
     {LaserSwitchMode::kRts, "rts"},
     {LaserSwitchMode::kDtr, "dtr"},
     {LaserSwitchMode::kCommand, "command"}}};
constexpr const auto& ChoiceNames(LaserSwitchMode) { return kLaserSwitchModeNames; }

struct LaserSwitchOptions {
  LaserSwitchMode mode = LaserSwitchMode::kNone;
  std::string port;  // serial port of the switch (may be the PTU's own port: no)
  int baud = 9600;
  bool active_high = true;           // rts/dtr: line raised = laser on
  std::string on_command = "L1\n";   // command mode: bytes sent to switch on
  std::string off_command = "L0\n";  // command mode: bytes sent to switch off
  std::string ack;                   // command mode: reply to wait for (empty: none)
  std::chrono::milliseconds timeout{300};
};

class LaserSwitch {
 public:
  explicit LaserSwitch(LaserSwitchOptions options);
  // Opens the port (not for mode none). Status names the port and the reason.
  core::Status Open();
  // Switches; re-opens the port once if it vanished.
  core::Status Set(bool on);
  bool on() const { return on_; }
  const LaserSwitchOptions& options() const { return options_; }

 private:
  core::Status SetOnce(bool on);
  LaserSwitchOptions options_;
  SerialPort port_;
  bool on_ = true;
};

}  // namespace roughscan::hw
