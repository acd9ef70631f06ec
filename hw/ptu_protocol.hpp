// The FLIR (Directed Perception) PTU ASCII protocol, as pure functions: formatting the
// commands the driver sends and parsing the unit's replies out of a byte buffer. Nothing
// here touches a device, so the parser can be fuzzed and replayed from recordings.
//
// Wire format (PTU-D46/E46 manuals): a command is a few letters, an optional signed integer
// argument, then a delimiter (we send a space). With echo off (`ed`) and terse feedback
// (`ft`) the unit answers one line per command ending in CR LF:
//   "*"            success of a set command
//   "* 1234"       success of a query with its value (counts, or arc-seconds per count)
//   "!P" / "!T"    pan / tilt limit hit
//   "! Maximum allowable Pan position is 3090"   and other "! ..." text errors
//   "! Illegal Command" / "! Illegal Argument"
// With echo on, or in verbose mode, text precedes the '*' or the number sits at the end
// of a sentence ("* Current Pan position is 1000"); the parser accepts both.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace roughscan::hw {

enum class PtuReplyKind {
  kIncomplete,  // no complete line yet: read more bytes
  kOk,          // '*' reply, maybe with a value
  kLimit,       // "!P" / "!T" or "! Maximum/Minimum allowable ..."
  kIllegal,     // "! Illegal Command" / "! Illegal Argument"
  kError,       // any other "! ..." reply
};

struct PtuReply {
  PtuReplyKind kind = PtuReplyKind::kIncomplete;
  std::optional<double> value;    // the last number on a '*' line, if any
  std::string text;               // the reply line without echo, garbage and CR LF
  std::size_t consumed = 0;       // bytes of the buffer used (garbage lines included)
  std::size_t garbage_lines = 0;  // lines without '*' or '!' that were skipped
};

// Finds the first reply line in `buffer`. Lines holding neither '*' nor '!' (line noise,
// a banner, an echo on its own line) are skipped and counted. Bytes before the '*' or
// '!' on a line are echo or noise and dropped. Pure: never throws, never reads past
// `buffer`; `consumed` is 0 only for kIncomplete with nothing to skip.
PtuReply ParsePtuReply(std::string_view buffer);

// Builds "pp1234 " style commands. `letters` is the command ("pp", "tp", "ps", ...).
std::string FormatPtuCommand(std::string_view letters);
std::string FormatPtuCommand(std::string_view letters, long argument);

// Angle <-> position counts, given the resolution in arc-seconds per count (the reply
// of `pr`/`tr`). Rounds to the nearest count.
long RadiansToPtuCounts(double angle_rad, double arcsec_per_count);
double PtuCountsToRadians(long counts, double arcsec_per_count);

const char* PtuReplyKindName(PtuReplyKind kind);

}  // namespace roughscan::hw
