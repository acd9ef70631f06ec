#include "hw/config.hpp"

#include <stdexcept>

#include "hw/laser_switch.hpp"

namespace roughscan::hw {

void HardwareConfig::Validate() const {
  camera.auto_exposure.Validate("hardware.camera.auto_exposure.");
  if (camera.device.empty()) throw core::ConfigError("hardware.camera.device", "must not be empty");
  for (int baud : {ptu.baud, laser.baud}) {
    switch (baud) {
      case 1200:
      case 2400:
      case 4800:
      case 9600:
      case 19200:
      case 38400:
      case 57600:
      case 115200:
      case 230400:
        break;
      default:
        throw core::ConfigError(baud == ptu.baud ? "hardware.ptu.baud" : "hardware.laser.baud",
                                "must be a standard baud rate, got " + std::to_string(baud));
    }
  }
  if (laser.mode != LaserSwitchMode::kNone && laser.port.empty())
    throw core::ConfigError(
        "hardware.laser.port",
        "must name a serial port when mode is '" + std::string(core::ChoiceName(laser.mode)) + "'");
  if (laser.mode != LaserSwitchMode::kNone && laser.port == ptu.port)
    throw core::ConfigError("hardware.laser.port",
                            "must differ from hardware.ptu.port ('" + ptu.port +
                                "'): the PTU driver owns its port exclusively");
  for (const auto& [key, text] : {std::pair{"hardware.laser.on_command", laser.on_command},
                                  std::pair{"hardware.laser.off_command", laser.off_command}}) {
    try {
      UnescapeCommand(text);
    } catch (const std::invalid_argument& e) {
      throw core::ConfigError(key, e.what());
    }
  }
}

}  // namespace roughscan::hw
