// A serial port opened through termios: raw 8N1 at a given baud rate, reads with a
// deadline (poll), exclusive use (TIOCEXCL + flock, so a second user sees "busy"), and
// the RTS/DTR modem lines. Works on USB adapters and on pseudo-terminals (tests).
#pragma once

#include <chrono>
#include <string>
#include <string_view>

namespace roughscan::hw {

// A failed serial operation. `absent` is true when the device file does not exist or
// went away (unplugged), `busy` when another process holds it.
class SerialError : public std::runtime_error {
 public:
  SerialError(const std::string& message, bool absent, bool busy)
      : std::runtime_error(message), absent_(absent), busy_(busy) {}
  bool absent() const { return absent_; }
  bool busy() const { return busy_; }

 private:
  bool absent_;
  bool busy_;
};

enum class ModemLine { kRts, kDtr };

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Opens `path` raw at `baud` (one of the standard rates). Throws SerialError naming
  // the path and the reason.
  void Open(const std::string& path, int baud);
  void Close();
  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

  // Writes all of `bytes` within `timeout`; throws SerialError on failure or timeout.
  void Write(std::string_view bytes, std::chrono::milliseconds timeout);
  // Appends whatever arrives before `deadline` (at least one byte unless it passes) to
  // `out`. Returns the number of bytes read (0: deadline passed). Throws SerialError
  // (absent) when the device hung up.
  std::size_t ReadSome(std::string& out, std::chrono::steady_clock::time_point deadline);
  // Drops bytes waiting in the input queue.
  void DiscardInput();

  // Raises or lowers RTS/DTR (TIOCMBIS/TIOCMBIC). Throws SerialError when the device has
  // no modem lines (a pseudo-terminal, some USB adapters).
  void SetModemLine(ModemLine line, bool on);

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace roughscan::hw
