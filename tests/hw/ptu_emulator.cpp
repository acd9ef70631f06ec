#include "tests/hw/ptu_emulator.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace roughscan::hw::testing {

PtuEmulator::PtuEmulator(std::string link_path, std::uint64_t seed)
    : link_path_(std::move(link_path)), rng_(seed) {
  OpenPty();
  thread_ = std::thread([this] { Serve(); });
}

PtuEmulator::~PtuEmulator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  if (master_fd_ >= 0) ::close(master_fd_);
  std::error_code ec;
  std::filesystem::remove(link_path_, ec);
}

void PtuEmulator::OpenPty() {
  int master = -1, slave = -1;
  char name[256] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0)
    throw std::runtime_error("openpty failed");
  // Raw slave so the line discipline does not echo or translate; the slave end is closed
  // here and opened by the driver through the symlink.
  termios tio{};
  ::tcgetattr(slave, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(slave, TCSANOW, &tio);
  ::close(slave);
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  std::error_code ec;
  std::filesystem::remove(link_path_, ec);
  std::filesystem::create_symlink(name, link_path_);
  std::lock_guard lock(mutex_);
  master_fd_ = master;
}

void PtuEmulator::SetFaults(const PtuEmulatorFaults& faults) {
  std::lock_guard lock(mutex_);
  faults_ = faults;
}

void PtuEmulator::Vanish() {
  std::lock_guard lock(mutex_);
  if (master_fd_ >= 0) ::close(master_fd_);
  master_fd_ = -1;
}

void PtuEmulator::Reappear() {
  Vanish();
  OpenPty();
}

void PtuEmulator::Unplug() {
  Vanish();
  std::error_code ec;
  std::filesystem::remove(link_path_, ec);
}

long PtuEmulator::PositionNow(long from, long to, double start_s, double speed) const {
  const double now_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_).count();
  const double travelled = (now_s - start_s) * speed;
  const double distance = std::abs(static_cast<double>(to - from));
  if (travelled >= distance) return to;
  return from + static_cast<long>(std::copysign(travelled, static_cast<double>(to - from)));
}

long PtuEmulator::pan_counts() const {
  std::lock_guard lock(mutex_);
  return PositionNow(pan_from_, pan_target_, pan_start_s_, pan_speed_);
}

long PtuEmulator::tilt_counts() const {
  std::lock_guard lock(mutex_);
  return PositionNow(tilt_from_, tilt_target_, tilt_start_s_, tilt_speed_);
}

void PtuEmulator::Reply(const std::string& text) {
  // Called with mutex_ held. Noise and splitting as the faults ask.
  std::string bytes;
  if (faults_.garbage_before_replies > 0) {
    --faults_.garbage_before_replies;
    std::uniform_int_distribution<int> byte(1, 255);
    std::string noise;
    for (int i = 0; i < 12; ++i) {
      char c = static_cast<char>(byte(rng_));
      if (c == '*' || c == '!' || c == '\r' || c == '\n') c = '#';
      noise += c;
    }
    bytes = noise + "\r\n" + noise.substr(0, 5);
  }
  bytes += text + "\r\n";
  const auto write_all = [&](const std::string& b) {
    std::size_t done = 0;
    while (done < b.size() && master_fd_ >= 0) {
      const ssize_t n = ::write(master_fd_, b.data() + done, b.size() - done);
      if (n > 0)
        done += static_cast<std::size_t>(n);
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  };
  if (faults_.split_replies > 0) {
    --faults_.split_replies;
    const std::size_t half = bytes.size() / 2;
    write_all(bytes.substr(0, half));
    const auto pause = faults_.split_pause;
    mutex_.unlock();
    std::this_thread::sleep_for(pause);
    mutex_.lock();
    write_all(bytes.substr(half));
  } else {
    write_all(bytes);
  }
}

std::string PtuEmulator::Execute(const std::string& token) {
  // Split "pp-1234" into letters and an optional signed argument.
  std::size_t i = 0;
  while (i < token.size() && std::isalpha(static_cast<unsigned char>(token[i]))) ++i;
  std::string cmd = token.substr(0, i);
  for (auto& c : cmd) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string arg_text = token.substr(i);
  bool has_arg = !arg_text.empty();
  long arg = 0;
  if (has_arg) {
    char* end = nullptr;
    arg = std::strtol(arg_text.c_str(), &end, 10);
    if (*end != '\0') return "! Illegal Argument";
  }
  const auto now_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_).count();
  const auto value = [&](double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return terse_ ? std::string("* ") + buf : std::string("* Value is ") + buf;
  };
  if (cmd == "ed") {
    echo_ = false;
    return "*";
  }
  if (cmd == "ee") {
    echo_ = true;
    return "*";
  }
  if (cmd == "ft") {
    terse_ = true;
    return "*";
  }
  if (cmd == "fv") {
    terse_ = false;
    return "*";
  }
  if (cmd == "ci" || cmd == "i" || cmd == "s") return "*";
  if (cmd == "v") return "* Pan-Tilt Controller v3.02 (C)2010 roughscan emulator";
  if (cmd == "pr") return value(kPanArcsecPerCount);
  if (cmd == "tr") return value(kTiltArcsecPerCount);
  if (cmd == "pn") return value(kPanMin);
  if (cmd == "px") return value(kPanMax);
  if (cmd == "tn") return value(kTiltMin);
  if (cmd == "tx") return value(kTiltMax);
  if (cmd == "pp" || cmd == "tp") {
    const bool pan = cmd == "pp";
    long& from = pan ? pan_from_ : tilt_from_;
    long& target = pan ? pan_target_ : tilt_target_;
    double& start = pan ? pan_start_s_ : tilt_start_s_;
    const double speed = pan ? pan_speed_ : tilt_speed_;
    if (!has_arg) return value(static_cast<double>(PositionNow(from, target, start, speed)));
    const long lo = pan ? kPanMin : kTiltMin, hi = pan ? kPanMax : kTiltMax;
    if (arg > hi || arg < lo) {
      if (!faults_.verbose_errors && terse_) return pan ? "!P" : "!T";
      return std::string("! ") + (arg > hi ? "Maximum" : "Minimum") + " allowable " +
             (pan ? "Pan" : "Tilt") + " position is " + std::to_string(arg > hi ? hi : lo);
    }
    from = PositionNow(from, target, start, speed);
    target = arg;
    start = now_s;
    return "*";
  }
  if (cmd == "ps" || cmd == "ts") {
    if (!has_arg) return value(cmd == "ps" ? pan_speed_ : tilt_speed_);
    if (arg <= 0 || arg > 10000) return "! Illegal Argument";
    (cmd == "ps" ? pan_speed_ : tilt_speed_) = static_cast<double>(arg);
    return "*";
  }
  if (cmd == "a") {
    // Await: reply once both axes reached their targets.
    const double pan_left =
        std::abs(static_cast<double>(
            pan_target_ - PositionNow(pan_from_, pan_target_, pan_start_s_, pan_speed_))) /
        pan_speed_;
    const double tilt_left =
        std::abs(static_cast<double>(
            tilt_target_ - PositionNow(tilt_from_, tilt_target_, tilt_start_s_, tilt_speed_))) /
        tilt_speed_;
    const double wait_s = std::max(pan_left, tilt_left);
    mutex_.unlock();
    std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
    mutex_.lock();
    return "*";
  }
  if (cmd == "r") {
    pan_from_ = pan_target_ = 0;
    tilt_from_ = tilt_target_ = 0;
    return "*";
  }
  return "! Illegal Command";
}

void PtuEmulator::Serve() {
  std::string pending;
  while (!stop_) {
    int fd;
    {
      std::lock_guard lock(mutex_);
      fd = master_fd_;
    }
    if (fd < 0) {
      pending.clear();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 10) <= 0 || !(p.revents & POLLIN)) {
      // POLLHUP on a master means nobody has the slave open: wait for the driver.
      if (p.revents & POLLHUP) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    char buf[256];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) continue;
    pending.append(buf, static_cast<std::size_t>(n));
    // Commands end at a space, CR or LF.
    std::size_t end;
    while ((end = pending.find_first_of(" \r\n")) != std::string::npos) {
      const std::string token = pending.substr(0, end);
      pending.erase(0, end + 1);
      if (token.empty()) continue;
      ++commands_seen_;
      std::unique_lock lock(mutex_);
      if (master_fd_ != fd) break;
      if (faults_.silent_commands > 0) {
        --faults_.silent_commands;
        continue;
      }
      std::string reply = Execute(token);
      if (echo_) reply = token + " " + reply;
      if (master_fd_ == fd) Reply(reply);
    }
  }
}

}  // namespace roughscan::hw::testing
