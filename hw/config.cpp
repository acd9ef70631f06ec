#include "hw/config.hpp"

#include <cstdlib>
#include <stdexcept>

namespace roughscan::hw {

void HardwareConfig::Validate() const {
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

std::string UnescapeCommand(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\\' || i + 1 == text.size()) {
      out += text[i];
      continue;
    }
    const char c = text[++i];
    if (c == 'n')
      out += '\n';
    else if (c == 'r')
      out += '\r';
    else if (c == 't')
      out += '\t';
    else if (c == '\\')
      out += '\\';
    else if (c == 'x' && i + 2 < text.size()) {
      const std::string hex = text.substr(i + 1, 2);
      char* end = nullptr;
      const long v = std::strtol(hex.c_str(), &end, 16);
      if (end != hex.c_str() + 2)
        throw std::invalid_argument("bad \\x escape in laser command '" + text + "'");
      out += static_cast<char>(v);
      i += 2;
    } else {
      throw std::invalid_argument(std::string("unknown escape \\") + c + " in laser command '" +
                                  text + "'");
    }
  }
  return out;
}

}  // namespace roughscan::hw
