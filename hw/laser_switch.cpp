#include "hw/laser_switch.hpp"

#include <cstdlib>
#include <stdexcept>

namespace roughscan::hw {

LaserSwitch::LaserSwitch(LaserSwitchOptions options) : options_(std::move(options)) {}

core::Status LaserSwitch::Open() {
  if (options_.mode == LaserSwitchMode::kNone) return core::Status::Ok();
  try {
    port_.Open(options_.port, options_.baud);
    return core::Status::Ok();
  } catch (const SerialError& e) {
    return core::Status::Error(std::string("laser switch: ") + e.what());
  }
}

core::Status LaserSwitch::SetOnce(bool on) {
  if (!port_.is_open()) port_.Open(options_.port, options_.baud);
  if (options_.mode == LaserSwitchMode::kRts || options_.mode == LaserSwitchMode::kDtr) {
    // The line level that means "on" depends on the driver transistor (active_high).
    const bool level = options_.active_high ? on : !on;
    port_.SetModemLine(options_.mode == LaserSwitchMode::kRts ? ModemLine::kRts : ModemLine::kDtr,
                       level);
    return core::Status::Ok();
  }
  // Command mode: send the string, then wait for the acknowledgement if one is set.
  port_.DiscardInput();
  port_.Write(on ? options_.on_command : options_.off_command, options_.timeout);
  if (options_.ack.empty()) return core::Status::Ok();
  const auto deadline = std::chrono::steady_clock::now() + options_.timeout;
  std::string got;
  while (got.find(options_.ack) == std::string::npos) {
    if (port_.ReadSome(got, deadline) == 0)
      return core::Status::Error("laser switch on " + options_.port + ": no '" + options_.ack +
                                 "' acknowledgement within " +
                                 std::to_string(options_.timeout.count()) + " ms");
  }
  return core::Status::Ok();
}

core::Status LaserSwitch::Set(bool on) {
  if (options_.mode == LaserSwitchMode::kNone) {
    if (on) return core::Status::Ok();
    return core::Status::Error("laser switch mode is 'none': the laser cannot be switched off");
  }
  // Two tries: the second after re-opening a port that vanished.
  std::string error;
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      core::Status s = SetOnce(on);
      if (s.ok) on_ = on;
      if (s.ok || attempt == 1) return s;
      error = s.message;
    } catch (const SerialError& e) {
      error = e.what();
      port_.Close();
      if (!e.absent()) break;
    }
  }
  return core::Status::Error("laser switch: " + error);
}

}  // namespace roughscan::hw
