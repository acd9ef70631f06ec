#include "hw/pan_tilt_unit.hpp"
#include "core/base/math.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace roughscan::hw {

namespace {

std::string Degrees(double rad) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(2);
  os << rad * 180.0 / core::kPi;
  return os.str();
}

std::string Trimmed(std::string_view command) {
  while (!command.empty() && command.back() == ' ') command.remove_suffix(1);
  return std::string(command);
}

}  // namespace

PanTiltUnit::PanTiltUnit(PtuOptions options) : options_(std::move(options)) {}

core::Status PanTiltUnit::Connect() {
  try {
    OpenAndInitialise();
    return core::Status::Ok();
  } catch (const std::exception& e) {
    port_.Close();
    initialised_ = false;
    return core::Status::Error(e.what());
  }
}

void PanTiltUnit::Disconnect() {
  port_.Close();
  initialised_ = false;
}

PtuReply PanTiltUnit::ExchangeOnce(std::string_view command, std::chrono::milliseconds timeout) {
  // Stale bytes (a banner, a late reply to a timed-out command) must not answer this one.
  port_.DiscardInput();
  port_.Write(command, options_.reply_timeout);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::string buffer;
  while (true) {
    PtuReply reply = ParsePtuReply(buffer);
    if (reply.kind != PtuReplyKind::kIncomplete) return reply;
    buffer.erase(0, reply.consumed);
    if (port_.ReadSome(buffer, deadline) == 0) return PtuReply{};
  }
}

long PanTiltUnit::QueryNumber(std::string_view command) {
  const std::string cmd = FormatPtuCommand(command);
  const PtuReply reply = ExchangeOnce(cmd, options_.reply_timeout);
  if (reply.kind == PtuReplyKind::kIncomplete)
    throw std::runtime_error(port_.path() + ": pan/tilt unit did not answer '" +
                             std::string(command) + "' within " +
                             std::to_string(options_.reply_timeout.count()) + " ms");
  if (reply.kind != PtuReplyKind::kOk || !reply.value)
    throw std::runtime_error(port_.path() + ": pan/tilt unit answered '" + std::string(command) +
                             "' with '" + reply.text + "'");
  return std::lround(*reply.value);
}

void PanTiltUnit::OpenAndInitialise() {
  initialised_ = false;
  port_.Open(options_.port, options_.baud);
  // Set-up: echo off, terse feedback, independent position control. Each must say '*'.
  for (const char* setup : {"ed", "ft", "ci"}) {
    const PtuReply reply = ExchangeOnce(FormatPtuCommand(setup), options_.reply_timeout);
    if (reply.kind == PtuReplyKind::kIncomplete)
      throw std::runtime_error(options_.port + ": no pan/tilt unit answering (no reply to '" +
                               setup + "' within " +
                               std::to_string(options_.reply_timeout.count()) + " ms)");
    if (reply.kind != PtuReplyKind::kOk)
      throw std::runtime_error(options_.port + ": pan/tilt unit refused '" + setup +
                               "': " + reply.text);
  }
  // Resolution replies are arc-seconds per count, possibly with decimals.
  const auto resolution = [&](const char* cmd) {
    const PtuReply reply = ExchangeOnce(FormatPtuCommand(cmd), options_.reply_timeout);
    if (reply.kind != PtuReplyKind::kOk || !reply.value || !(*reply.value > 0))
      throw std::runtime_error(options_.port + ": bad reply to resolution query '" + cmd + "': '" +
                               reply.text + "'");
    return *reply.value;
  };
  info_.pan.arcsec_per_count = resolution("pr");
  info_.tilt.arcsec_per_count = resolution("tr");
  info_.pan.min_counts = QueryNumber("pn");
  info_.pan.max_counts = QueryNumber("px");
  info_.tilt.min_counts = QueryNumber("tn");
  info_.tilt.max_counts = QueryNumber("tx");
  {
    const PtuReply reply = ExchangeOnce(FormatPtuCommand("v"), options_.reply_timeout);
    info_.version = reply.kind == PtuReplyKind::kOk ? reply.text : std::string();
  }
  initialised_ = true;
}

core::Status PanTiltUnit::Command(std::string_view command, PtuReply& reply,
                                  std::chrono::milliseconds timeout) {
  std::string last_error;
  const int attempts = 1 + std::max(0, options_.retries);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (attempt > 0) ++retry_count_;
    try {
      // A port lost in an earlier attempt is re-opened (the adapter may be back).
      if (!port_.is_open() || !initialised_) {
        if (!port_.path().empty()) {  // it was open before: this is a re-open
          std::this_thread::sleep_for(options_.reopen_delay);
          ++reopen_count_;
        }
        OpenAndInitialise();
      }
      reply = ExchangeOnce(command, timeout);
      if (reply.kind == PtuReplyKind::kOk) return core::Status::Ok();
      if (reply.kind == PtuReplyKind::kIncomplete) {
        last_error = "no reply to '" + Trimmed(command) + "' within " +
                     std::to_string(timeout.count()) + " ms";
        continue;
      }
      // The unit understood and refused: retrying would not change its mind.
      return core::Status::Error(options_.port + ": pan/tilt unit refused '" + Trimmed(command) +
                                 "': " + reply.text);
    } catch (const SerialError& e) {
      last_error = e.what();
      port_.Close();
      initialised_ = false;
    } catch (const std::runtime_error& e) {
      last_error = e.what();
      port_.Close();
      initialised_ = false;
    }
  }
  return core::Status::Error(options_.port + ": pan/tilt unit failed after " +
                             std::to_string(attempts) + " attempts: " + last_error);
}

core::Status PanTiltUnit::CheckLimits(double pan_rad, double tilt_rad) const {
  if (!initialised_) return core::Status::Ok();  // limits unknown until connected
  const auto check = [](const char* axis, double v, const PtuAxis& a) -> core::Status {
    if (!std::isfinite(v) || v < a.min_rad() - 1e-9 || v > a.max_rad() + 1e-9)
      return core::Status::Error(std::string(axis) + " " + Degrees(v) +
                                 " deg is outside the unit's limits [" + Degrees(a.min_rad()) +
                                 ", " + Degrees(a.max_rad()) + "] deg");
    return core::Status::Ok();
  };
  core::Status s = check("pan", pan_rad, info_.pan);
  if (!s.ok) return s;
  return check("tilt", tilt_rad, info_.tilt);
}

core::Status PanTiltUnit::MoveTo(double pan_rad, double tilt_rad, bool await) {
  if (!initialised_) {
    const core::Status s = Connect();
    if (!s.ok) return s;
  }
  if (core::Status s = CheckLimits(pan_rad, tilt_rad); !s.ok)
    return core::Status::Error(options_.port + ": " + s.message);
  PtuReply reply;
  const long pan = RadiansToPtuCounts(pan_rad, info_.pan.arcsec_per_count);
  const long tilt = RadiansToPtuCounts(tilt_rad, info_.tilt.arcsec_per_count);
  if (core::Status s = Command(FormatPtuCommand("pp", pan), reply, options_.reply_timeout); !s.ok)
    return s;
  if (core::Status s = Command(FormatPtuCommand("tp", tilt), reply, options_.reply_timeout); !s.ok)
    return s;
  if (!await) return core::Status::Ok();
  return Command(FormatPtuCommand("a"), reply, options_.move_timeout);
}

core::Status PanTiltUnit::Position(double& pan_rad, double& tilt_rad) {
  PtuReply reply;
  if (core::Status s = Command(FormatPtuCommand("pp"), reply, options_.reply_timeout); !s.ok)
    return s;
  if (!reply.value)
    return core::Status::Error(options_.port + ": pan query gave no number: '" + reply.text + "'");
  pan_rad = PtuCountsToRadians(std::lround(*reply.value), info_.pan.arcsec_per_count);
  if (core::Status s = Command(FormatPtuCommand("tp"), reply, options_.reply_timeout); !s.ok)
    return s;
  if (!reply.value)
    return core::Status::Error(options_.port + ": tilt query gave no number: '" + reply.text + "'");
  tilt_rad = PtuCountsToRadians(std::lround(*reply.value), info_.tilt.arcsec_per_count);
  return core::Status::Ok();
}

core::Status PanTiltUnit::SetSpeed(double pan_rad_s, double tilt_rad_s) {
  if (!initialised_) {
    const core::Status s = Connect();
    if (!s.ok) return s;
  }
  if (!(pan_rad_s > 0) || !(tilt_rad_s > 0))
    return core::Status::Error(options_.port + ": pan/tilt speeds must be > 0");
  PtuReply reply;
  const long ps = RadiansToPtuCounts(pan_rad_s, info_.pan.arcsec_per_count);
  const long ts = RadiansToPtuCounts(tilt_rad_s, info_.tilt.arcsec_per_count);
  if (core::Status s = Command(FormatPtuCommand("ps", ps), reply, options_.reply_timeout); !s.ok)
    return s;
  return Command(FormatPtuCommand("ts", ts), reply, options_.reply_timeout);
}

core::Status PanTiltUnit::Reset() {
  PtuReply reply;
  if (core::Status s = Command(FormatPtuCommand("r"), reply, options_.reset_timeout); !s.ok)
    return s;
  // Limits may change with a re-home: read them again.
  initialised_ = false;
  return Connect();
}

}  // namespace roughscan::hw
