// A FLIR PTU emulator on a pseudo-terminal, for tests without hardware (and for the
// reliability fuzzers). It speaks the ASCII protocol of hw/ptu_protocol.hpp, moves at a
// finite speed (so `a` really waits), and injects faults on request: garbage bytes, replies
// split in two with a pause, silence, and a device that vanishes and comes back under the
// same path (a symlink re-pointed to a new pty, as a re-enumerated USB adapter does).
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <random>
#include <string>
#include <thread>

namespace roughscan::hw::testing {

struct PtuEmulatorFaults {
  int garbage_before_replies = 0;  // the next N replies are preceded by noise (own line + inline)
  int split_replies = 0;           // the next N replies arrive in two parts
  std::chrono::milliseconds split_pause{80};
  int silent_commands = 0;      // the next N commands get no reply at all
  bool verbose_errors = false;  // limit errors as "! Maximum allowable ..." instead of "!P"
};

class PtuEmulator {
 public:
  // Creates the pty and a symlink `link_path` to its slave; starts the serving thread.
  explicit PtuEmulator(std::string link_path, std::uint64_t seed = 7);
  ~PtuEmulator();
  PtuEmulator(const PtuEmulator&) = delete;
  PtuEmulator& operator=(const PtuEmulator&) = delete;

  const std::string& path() const { return link_path_; }
  void SetFaults(const PtuEmulatorFaults& faults);
  // Closes the pty master: the driver sees a hang-up. The symlink stays (dangling).
  void Vanish();
  // A new pty under the same symlink, unit state kept (as after a USB re-plug).
  void Reappear();
  // Removes the symlink too: the device is absent.
  void Unplug();

  // Unit state, in counts.
  long pan_counts() const;
  long tilt_counts() const;
  int commands_seen() const { return commands_seen_.load(); }

  static constexpr double kPanArcsecPerCount = 185.1428;
  static constexpr double kTiltArcsecPerCount = 92.5714;
  static constexpr long kPanMin = -3090, kPanMax = 3090;
  static constexpr long kTiltMin = -1814, kTiltMax = 1208;

 private:
  void Serve();
  void OpenPty();
  std::string Execute(const std::string& token);
  void Reply(const std::string& text);
  long PositionNow(long from, long to, double start_s, double speed) const;

  std::string link_path_;
  std::mt19937_64 rng_;
  mutable std::mutex mutex_;
  int master_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<int> commands_seen_{0};
  std::thread thread_;
  PtuEmulatorFaults faults_;
  // Motion state: each axis moves from *_from to *_target at *_speed counts/s.
  long pan_from_ = 0, pan_target_ = 0, tilt_from_ = 0, tilt_target_ = 0;
  double pan_start_s_ = 0, tilt_start_s_ = 0;
  double pan_speed_ = 4000, tilt_speed_ = 4000;
  bool terse_ = false;
  bool echo_ = true;
  std::chrono::steady_clock::time_point epoch_ = std::chrono::steady_clock::now();
};

}  // namespace roughscan::hw::testing
