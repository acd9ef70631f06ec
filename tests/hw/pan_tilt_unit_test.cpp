#include "hw/pan_tilt_unit.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <numbers>

#include "tests/hw/ptu_emulator.hpp"

namespace roughscan::hw {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
using testing::PtuEmulator;
using testing::PtuEmulatorFaults;

constexpr double kDeg = std::numbers::pi / 180.0;

std::string LinkPath(const char* name) {
  return (std::filesystem::temp_directory_path() /
          ("roughscan_ptu_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

PtuOptions FastOptions(const std::string& port) {
  PtuOptions o;
  o.port = port;
  o.reply_timeout = milliseconds(150);
  o.move_timeout = milliseconds(3000);
  o.retries = 2;
  o.reopen_delay = milliseconds(20);
  return o;
}

TEST(PanTiltUnitTest, ConnectsAndReadsResolutionAndLimits) {
  PtuEmulator emu(LinkPath("info"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  const core::Status s = ptu.Connect();
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_DOUBLE_EQ(ptu.info().pan.arcsec_per_count, PtuEmulator::kPanArcsecPerCount);
  EXPECT_DOUBLE_EQ(ptu.info().tilt.arcsec_per_count, PtuEmulator::kTiltArcsecPerCount);
  EXPECT_EQ(ptu.info().pan.max_counts, PtuEmulator::kPanMax);
  EXPECT_EQ(ptu.info().tilt.min_counts, PtuEmulator::kTiltMin);
  EXPECT_NE(ptu.info().version.find("emulator"), std::string::npos);
}

TEST(PanTiltUnitTest, MovesInRadiansAndCountsOnTheWire) {
  PtuEmulator emu(LinkPath("move"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  ASSERT_TRUE(ptu.MoveTo(20 * kDeg, -15 * kDeg).ok);
  // Counts = angle / resolution, rounded: independent of the driver's own conversion.
  EXPECT_EQ(emu.pan_counts(), std::lround(20 * 3600 / PtuEmulator::kPanArcsecPerCount));
  EXPECT_EQ(emu.tilt_counts(), std::lround(-15 * 3600 / PtuEmulator::kTiltArcsecPerCount));
  double pan = 0, tilt = 0;
  ASSERT_TRUE(ptu.Position(pan, tilt).ok);
  EXPECT_NEAR(pan, 20 * kDeg, 0.5 * PtuEmulator::kPanArcsecPerCount / 3600 * kDeg);
  EXPECT_NEAR(tilt, -15 * kDeg, 0.5 * PtuEmulator::kTiltArcsecPerCount / 3600 * kDeg);
}

TEST(PanTiltUnitTest, AwaitWaitsForTheMoveAtTheSetSpeed) {
  PtuEmulator emu(LinkPath("speed"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  // 1000 counts/s of pan: 30 degrees = 583 counts takes about 0.58 s.
  ASSERT_TRUE(ptu.SetSpeed(1000 * PtuEmulator::kPanArcsecPerCount / 3600 * kDeg, 1.0).ok);
  const auto t0 = Clock::now();
  ASSERT_TRUE(ptu.MoveTo(30 * kDeg, 0).ok);
  const double took_s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GT(took_s, 0.45);
  EXPECT_EQ(emu.pan_counts(), std::lround(30 * 3600 / PtuEmulator::kPanArcsecPerCount));
}

TEST(PanTiltUnitTest, RefusesAnglesOutsideTheLimitsBeforeSending) {
  PtuEmulator emu(LinkPath("limits"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  const int before = emu.commands_seen();
  const core::Status s = ptu.MoveTo(170 * kDeg, 0);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("pan 170.00 deg is outside the unit's limits [-158.91, 158.91] deg"),
            std::string::npos)
      << s.message;
  EXPECT_EQ(emu.commands_seen(), before);
}

TEST(PanTiltUnitTest, ReportsTheUnitsOwnErrorReplies) {
  PtuEmulator emu(LinkPath("errors"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  PtuReply reply;
  core::Status s = ptu.Command(FormatPtuCommand("pp", 5000), reply, milliseconds(150));
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(reply.kind, PtuReplyKind::kLimit);
  EXPECT_NE(s.message.find("refused 'pp5000': !P"), std::string::npos) << s.message;
  PtuEmulatorFaults f;
  f.verbose_errors = true;
  emu.SetFaults(f);
  s = ptu.Command(FormatPtuCommand("tp", -5000), reply, milliseconds(150));
  EXPECT_NE(s.message.find("! Minimum allowable Tilt position is -1814"), std::string::npos)
      << s.message;
  s = ptu.Command(FormatPtuCommand("zz"), reply, milliseconds(150));
  EXPECT_EQ(reply.kind, PtuReplyKind::kIllegal);
  EXPECT_NE(s.message.find("! Illegal Command"), std::string::npos);
  EXPECT_EQ(ptu.retry_count(), 0);  // a refusal is an answer: no retry
}

TEST(PanTiltUnitTest, SurvivesGarbageAndSplitReplies) {
  PtuEmulator emu(LinkPath("garbage"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  PtuEmulatorFaults f;
  f.garbage_before_replies = 6;
  f.split_replies = 6;
  f.split_pause = milliseconds(60);  // shorter than the reply timeout
  emu.SetFaults(f);
  ASSERT_TRUE(ptu.MoveTo(-10 * kDeg, 5 * kDeg).ok);
  double pan = 0, tilt = 0;
  ASSERT_TRUE(ptu.Position(pan, tilt).ok);
  EXPECT_NEAR(pan, -10 * kDeg, 0.01 * kDeg * 6);
  EXPECT_EQ(ptu.retry_count(), 0);
}

TEST(PanTiltUnitTest, RetriesAfterSilenceWithinItsTimeout) {
  PtuEmulator emu(LinkPath("silence"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  PtuEmulatorFaults f;
  f.silent_commands = 1;  // one lost reply: the retry gets through
  emu.SetFaults(f);
  double pan = 1, tilt = 1;
  const core::Status s = ptu.Position(pan, tilt);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(ptu.retry_count(), 1);
  EXPECT_EQ(pan, 0.0);
}

TEST(PanTiltUnitTest, SilentUnitFailsClearlyAndNeverHangs) {
  PtuEmulator emu(LinkPath("mute"));
  PtuOptions o = FastOptions(emu.path());
  PanTiltUnit ptu(o);
  ASSERT_TRUE(ptu.Connect().ok);
  PtuEmulatorFaults f;
  f.silent_commands = 1000;
  emu.SetFaults(f);
  const auto t0 = Clock::now();
  double pan, tilt;
  const core::Status s = ptu.Position(pan, tilt);
  const auto took = std::chrono::duration_cast<milliseconds>(Clock::now() - t0);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("failed after 3 attempts"), std::string::npos) << s.message;
  // Bound: 3 attempts x reply timeout (plus the re-initialisation attempts after each
  // one) must stay well under a second here; the point is that it ends.
  EXPECT_LT(took.count(), 3 * 4 * o.reply_timeout.count() + 500) << took.count();
}

TEST(PanTiltUnitTest, ReopensAfterTheDeviceVanishesAndReturns) {
  PtuEmulator emu(LinkPath("replug"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  ASSERT_TRUE(ptu.MoveTo(10 * kDeg, 0).ok);
  emu.Reappear();  // the old pty hangs up; a new one sits under the same path
  const core::Status s = ptu.MoveTo(-20 * kDeg, 3 * kDeg);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_GE(ptu.reopen_count(), 1);
  EXPECT_EQ(emu.pan_counts(), std::lround(-20 * 3600 / PtuEmulator::kPanArcsecPerCount));
}

TEST(PanTiltUnitTest, VanishedDeviceFailsWithItsPath) {
  PtuEmulator emu(LinkPath("gone"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  emu.Unplug();
  const auto t0 = Clock::now();
  const core::Status s = ptu.MoveTo(5 * kDeg, 0);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find(emu.path()), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("No such file or directory"), std::string::npos) << s.message;
  EXPECT_LT(std::chrono::duration_cast<milliseconds>(Clock::now() - t0).count(), 1500);
}

TEST(PanTiltUnitTest, AbsentAndBusyPortsAreNamed) {
  PanTiltUnit absent(FastOptions("/dev/roughscan_no_such_tty"));
  core::Status s = absent.Connect();
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message,
            "/dev/roughscan_no_such_tty: cannot open serial port (No such file or directory)");

  PtuEmulator emu(LinkPath("busy"));
  PanTiltUnit first(FastOptions(emu.path()));
  ASSERT_TRUE(first.Connect().ok);
  PanTiltUnit second(FastOptions(emu.path()));
  s = second.Connect();
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("busy"), std::string::npos) << s.message;
}

TEST(PanTiltUnitTest, ResetReturnsHome) {
  PtuEmulator emu(LinkPath("reset"));
  PanTiltUnit ptu(FastOptions(emu.path()));
  ASSERT_TRUE(ptu.Connect().ok);
  ASSERT_TRUE(ptu.MoveTo(30 * kDeg, 10 * kDeg).ok);
  ASSERT_TRUE(ptu.Reset().ok);
  EXPECT_EQ(emu.pan_counts(), 0);
  EXPECT_EQ(emu.tilt_counts(), 0);
}

}  // namespace
}  // namespace roughscan::hw
