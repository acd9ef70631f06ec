#include "hw/laser_switch.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "tests/core/base/choice_round_trip.hpp"
#include "hw/config.hpp"  // UnescapeCommand

namespace roughscan::hw {
namespace {

// A pty pair standing in for a microcontroller that switches the laser.
struct Pty {
  int master = -1;
  std::string slave_path;
  Pty() {
    int slave = -1;
    char name[256] = {};
    EXPECT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
    termios tio{};
    ::tcgetattr(slave, &tio);
    ::cfmakeraw(&tio);
    ::tcsetattr(slave, TCSANOW, &tio);
    ::close(slave);
    slave_path = name;
  }
  ~Pty() { ::close(master); }
  std::string ReadAvailable(int wait_ms) {
    std::string out;
    pollfd p{master, POLLIN, 0};
    while (::poll(&p, 1, wait_ms) > 0 && (p.revents & POLLIN)) {
      char buf[64];
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
      wait_ms = 20;
    }
    return out;
  }
};

TEST(LaserSwitchTest, CommandModeSendsTheConfiguredStrings) {
  Pty pty;
  LaserSwitchOptions o;
  o.mode = LaserSwitchMode::kCommand;
  o.port = pty.slave_path;
  o.on_command = UnescapeCommand("LASER ON\\r\\n");
  o.off_command = UnescapeCommand("LASER OFF\\r\\n");
  LaserSwitch laser(o);
  ASSERT_TRUE(laser.Open().ok);
  ASSERT_TRUE(laser.Set(false).ok);
  EXPECT_EQ(pty.ReadAvailable(200), "LASER OFF\r\n");
  EXPECT_FALSE(laser.on());
  ASSERT_TRUE(laser.Set(true).ok);
  EXPECT_EQ(pty.ReadAvailable(200), "LASER ON\r\n");
  EXPECT_TRUE(laser.on());
}

TEST(LaserSwitchTest, CommandModeWaitsForTheAcknowledgement) {
  Pty pty;
  LaserSwitchOptions o;
  o.mode = LaserSwitchMode::kCommand;
  o.port = pty.slave_path;
  o.ack = "OK";
  o.timeout = std::chrono::milliseconds(150);
  LaserSwitch laser(o);
  ASSERT_TRUE(laser.Open().ok);
  // No answer: a clear timeout.
  core::Status s = laser.Set(false);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("no 'OK' acknowledgement within 150 ms"), std::string::npos)
      << s.message;
  // A device that answers after reading the command.
  std::thread device([&] {
    pty.ReadAvailable(500);
    ASSERT_EQ(::write(pty.master, "OK\r\n", 4), 4);
  });
  s = laser.Set(true);
  device.join();
  EXPECT_TRUE(s.ok) << s.message;
}

TEST(LaserSwitchTest, ModemLinesOnAPtyAreReportedUnsupported) {
  // Linux pseudo-terminals have no RTS/DTR: the switch must say so, not pretend.
  Pty pty;
  LaserSwitchOptions o;
  o.mode = LaserSwitchMode::kRts;
  o.port = pty.slave_path;
  LaserSwitch laser(o);
  ASSERT_TRUE(laser.Open().ok);
  const core::Status s = laser.Set(false);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("cannot lower RTS (the device has no modem control lines"),
            std::string::npos)
      << s.message;
}

TEST(LaserSwitchTest, AbsentPortAndNoneMode) {
  LaserSwitchOptions o;
  o.mode = LaserSwitchMode::kDtr;
  o.port = "/dev/roughscan_no_laser";
  LaserSwitch laser(o);
  const core::Status s = laser.Open();
  EXPECT_EQ(s.message,
            "laser switch: /dev/roughscan_no_laser: cannot open serial port (No such file or "
            "directory)");
  LaserSwitch none(LaserSwitchOptions{});
  EXPECT_TRUE(none.Set(true).ok);
  EXPECT_FALSE(none.Set(false).ok);
}

TEST(LaserSwitchTest, Unescape) {
  EXPECT_EQ(UnescapeCommand("a\\x41\\n\\\\"), "aA\n\\");
  EXPECT_THROW(UnescapeCommand("\\q"), std::invalid_argument);
}

TEST(LaserSwitchTest, ModeTableRoundTrips) {
  testing::ExpectChoiceTableRoundTrips<LaserSwitchMode>();
  EXPECT_EQ(core::ChoiceList<LaserSwitchMode>(), "none|rts|dtr|command");
}

}  // namespace
}  // namespace roughscan::hw
