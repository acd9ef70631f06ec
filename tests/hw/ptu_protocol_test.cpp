#include "hw/ptu_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace roughscan::hw {
namespace {

TEST(PtuProtocolTest, TerseOkAndValue) {
  PtuReply r = ParsePtuReply("*\r\n");
  EXPECT_EQ(r.kind, PtuReplyKind::kOk);
  EXPECT_FALSE(r.value.has_value());
  EXPECT_EQ(r.consumed, 3u);

  r = ParsePtuReply("* -1234\r\n");
  ASSERT_EQ(r.kind, PtuReplyKind::kOk);
  ASSERT_TRUE(r.value);
  EXPECT_EQ(*r.value, -1234.0);

  r = ParsePtuReply("* 185.1428\r\n");
  ASSERT_TRUE(r.value);
  EXPECT_DOUBLE_EQ(*r.value, 185.1428);
}

TEST(PtuProtocolTest, VerboseAndEchoedReplies) {
  PtuReply r = ParsePtuReply("pp * Current Pan position is 1000\r\n");
  ASSERT_EQ(r.kind, PtuReplyKind::kOk);
  EXPECT_EQ(*r.value, 1000.0);
  EXPECT_EQ(r.text, "* Current Pan position is 1000");
}

TEST(PtuProtocolTest, ErrorReplies) {
  EXPECT_EQ(ParsePtuReply("!P\r\n").kind, PtuReplyKind::kLimit);
  EXPECT_EQ(ParsePtuReply("!T\r\n").kind, PtuReplyKind::kLimit);
  EXPECT_EQ(ParsePtuReply("!P!T\r\n").kind, PtuReplyKind::kLimit);
  PtuReply r = ParsePtuReply("! Maximum allowable Pan position is 3090\r\n");
  EXPECT_EQ(r.kind, PtuReplyKind::kLimit);
  EXPECT_EQ(*r.value, 3090.0);
  EXPECT_EQ(r.text, "! Maximum allowable Pan position is 3090");
  EXPECT_EQ(ParsePtuReply("! Minimum allowable Tilt position is -907\n").kind,
            PtuReplyKind::kLimit);
  EXPECT_EQ(ParsePtuReply("! Illegal Command\r\n").kind, PtuReplyKind::kIllegal);
  EXPECT_EQ(ParsePtuReply("! Illegal Argument\r\n").kind, PtuReplyKind::kIllegal);
  EXPECT_EQ(ParsePtuReply("! Pan controller fault\r\n").kind, PtuReplyKind::kError);
}

TEST(PtuProtocolTest, PartialReplyIsIncompleteUntilLineEnds) {
  const std::string full = "* 42\r\n";
  for (std::size_t n = 0; n + 2 < full.size(); ++n) {
    const PtuReply r = ParsePtuReply(std::string_view(full).substr(0, n));
    EXPECT_EQ(r.kind, PtuReplyKind::kIncomplete) << n;
    EXPECT_EQ(r.consumed, 0u);
  }
  // A bare CR already ends the line.
  EXPECT_EQ(ParsePtuReply("* 42\r").kind, PtuReplyKind::kOk);
}

TEST(PtuProtocolTest, GarbageLinesAreSkippedAndCounted) {
  const std::string noise = "\x13\xfe junk\r\nPTU-D46 banner\r\n\x01\x02* 7\r\n";
  const PtuReply r = ParsePtuReply(noise);
  ASSERT_EQ(r.kind, PtuReplyKind::kOk);
  EXPECT_EQ(*r.value, 7.0);
  EXPECT_EQ(r.garbage_lines, 2u);
  EXPECT_EQ(r.consumed, noise.size());
  // Only garbage: nothing to answer with, but the complete lines are consumable.
  const PtuReply g = ParsePtuReply("abc\r\nde");
  EXPECT_EQ(g.kind, PtuReplyKind::kIncomplete);
  EXPECT_EQ(g.consumed, 5u);
  EXPECT_EQ(g.garbage_lines, 1u);
}

TEST(PtuProtocolTest, SecondReplyStaysInBuffer) {
  const std::string two = "*\r\n* 5\r\n";
  const PtuReply first = ParsePtuReply(two);
  EXPECT_EQ(first.consumed, 3u);
  const PtuReply second = ParsePtuReply(std::string_view(two).substr(first.consumed));
  EXPECT_EQ(*second.value, 5.0);
}

TEST(PtuProtocolTest, CommandsAndUnits) {
  EXPECT_EQ(FormatPtuCommand("pp", -300), "pp-300 ");
  EXPECT_EQ(FormatPtuCommand("a"), "a ");
  // 185.1428 arc-seconds per count: 10 degrees = 36000 / 185.1428 = 194.4 -> 194 counts.
  EXPECT_EQ(RadiansToPtuCounts(10.0 * std::numbers::pi / 180.0, 185.1428), 194);
  EXPECT_NEAR(PtuCountsToRadians(194, 185.1428), 194 * 185.1428 / 3600.0 * std::numbers::pi / 180.0,
              1e-15);
  EXPECT_EQ(RadiansToPtuCounts(PtuCountsToRadians(-3090, 46.2857), 46.2857), -3090);
}

}  // namespace
}  // namespace roughscan::hw
