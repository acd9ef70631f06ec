// Driver for a FLIR (Directed Perception) pan/tilt unit over a serial port. Angles are
// radians here and position counts on the wire (resolution from `pr`/`tr`). Every
// exchange has a deadline; a lost or garbled reply is retried, and a vanished device is
// re-opened and re-initialised before the retry. Failures come back as core::Status with
// one line naming the port and the command, never as an endless wait.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

#include "core/base/sensor_head.hpp"
#include "hw/ptu_protocol.hpp"
#include "hw/serial_port.hpp"

namespace roughscan::hw {

struct PtuOptions {
  std::string port;                                // e.g. /dev/ttyUSB0
  int baud = 9600;                                 // the factory setting of the PTU-D46
  std::chrono::milliseconds reply_timeout{500};    // per command and attempt
  std::chrono::milliseconds move_timeout{15000};   // for `a` (await the end of a move)
  std::chrono::milliseconds reset_timeout{60000};  // for `r` (the unit re-homes both axes)
  int retries = 2;                                 // extra attempts after a failed one
  std::chrono::milliseconds reopen_delay{200};     // pause before re-opening a lost port
};

struct PtuAxis {
  double arcsec_per_count = 0.0;  // `pr` / `tr`
  long min_counts = 0;            // `pn` / `tn`
  long max_counts = 0;            // `px` / `tx`
  double min_rad() const { return PtuCountsToRadians(min_counts, arcsec_per_count); }
  double max_rad() const { return PtuCountsToRadians(max_counts, arcsec_per_count); }
};

struct PtuInfo {
  std::string version;  // reply of `v`
  PtuAxis pan;
  PtuAxis tilt;
};

class PanTiltUnit {
 public:
  explicit PanTiltUnit(PtuOptions options);

  // Opens the port and initialises the unit: echo off (`ed`), terse feedback (`ft`),
  // independent control (`ci`), then reads resolutions and limits. On failure the Status
  // names the port and the step.
  core::Status Connect();
  void Disconnect();
  bool connected() const { return port_.is_open() && initialised_; }
  const PtuInfo& info() const { return info_; }

  // Commands both axes (`pp`, `tp`) and, when `await`, waits for the move to end (`a`).
  // Angles outside the unit's limits are refused before anything is sent.
  core::Status MoveTo(double pan_rad, double tilt_rad, bool await = true);
  core::Status Position(double& pan_rad, double& tilt_rad);
  // Slew speeds (`ps`, `ts`) in rad/s.
  core::Status SetSpeed(double pan_rad_s, double tilt_rad_s);
  // Re-homes the unit (`r`) and re-reads its limits.
  core::Status Reset();

  // One command and its reply, with retries and re-opening; the reply's text for errors.
  // Exposed for tools (`roughscan hw ptu`) and tests.
  core::Status Command(std::string_view command, PtuReply& reply,
                       std::chrono::milliseconds timeout);

  // Counters for tests and diagnostics.
  int reopen_count() const { return reopen_count_; }
  int retry_count() const { return retry_count_; }

 private:
  // A single exchange: returns kIncomplete on timeout; throws SerialError on I/O errors.
  PtuReply ExchangeOnce(std::string_view command, std::chrono::milliseconds timeout);
  // Opens (or re-opens) the port and runs the set-up commands; throws on failure.
  void OpenAndInitialise();
  long QueryNumber(std::string_view command);
  core::Status CheckLimits(double pan_rad, double tilt_rad) const;

  PtuOptions options_;
  SerialPort port_;
  PtuInfo info_;
  bool initialised_ = false;
  int reopen_count_ = 0;
  int retry_count_ = 0;
};

}  // namespace roughscan::hw
