#include "hw/ptu_protocol.hpp"
#include "core/base/math.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>

namespace roughscan::hw {

namespace {

constexpr double kArcsecPerRad = 180.0 * 3600.0 / core::kPi;

bool StartsWith(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(s[i])) !=
        std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  }
  return true;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// The last signed number (integer or decimal) in `s`, if any.
std::optional<double> LastNumber(std::string_view s) {
  std::size_t end = s.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(s[end - 1]))) --end;
  if (end == 0) return std::nullopt;
  std::size_t begin = end;
  while (begin > 0 &&
         (std::isdigit(static_cast<unsigned char>(s[begin - 1])) || s[begin - 1] == '.'))
    --begin;
  if (begin > 0 && (s[begin - 1] == '-' || s[begin - 1] == '+')) --begin;
  const std::string number(s.substr(begin, end - begin));
  char* parse_end = nullptr;
  const double v = std::strtod(number.c_str(), &parse_end);
  if (parse_end == number.c_str() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// Classifies one complete line that contains '*' or '!' at `mark`.
PtuReply ClassifyLine(std::string_view line, std::size_t mark) {
  PtuReply reply;
  const std::string_view body = Trim(line.substr(mark));
  reply.text = std::string(body);
  if (body.front() == '*') {
    reply.kind = PtuReplyKind::kOk;
    reply.value = LastNumber(body.substr(1));
    return reply;
  }
  // '!' replies: terse limit codes, then the text errors of the manual.
  const std::string_view rest = Trim(body.substr(1));
  // Terse limit codes may come several at once ("!P!T").
  const bool terse_limit =
      !rest.empty() && rest.find_first_not_of("PTpt! ") == std::string_view::npos;
  if (terse_limit) {
    reply.kind = PtuReplyKind::kLimit;
  } else if (StartsWith(rest, "Maximum") || StartsWith(rest, "Minimum")) {
    reply.kind = PtuReplyKind::kLimit;
    reply.value = LastNumber(rest);
  } else if (StartsWith(rest, "Illegal")) {
    reply.kind = PtuReplyKind::kIllegal;
  } else {
    reply.kind = PtuReplyKind::kError;
  }
  return reply;
}

}  // namespace

PtuReply ParsePtuReply(std::string_view buffer) {
  std::size_t pos = 0;
  std::size_t garbage = 0;
  // Walk complete lines (ended by CR or LF); the first one holding '*' or '!' is the reply.
  while (pos < buffer.size()) {
    const std::size_t eol = buffer.find_first_of("\r\n", pos);
    if (eol == std::string_view::npos) break;
    const std::string_view line = buffer.substr(pos, eol - pos);
    std::size_t next = eol + 1;
    while (next < buffer.size() && (buffer[next] == '\r' || buffer[next] == '\n')) ++next;
    const std::size_t mark = line.find_first_of("*!");
    if (mark != std::string_view::npos) {
      PtuReply reply = ClassifyLine(line, mark);
      reply.consumed = next;
      reply.garbage_lines = garbage;
      return reply;
    }
    if (!Trim(line).empty()) ++garbage;
    pos = next;
  }
  // No complete reply: report the garbage lines consumed so the caller can drop them.
  PtuReply reply;
  reply.consumed = pos;
  reply.garbage_lines = garbage;
  return reply;
}

std::string FormatPtuCommand(std::string_view letters) { return std::string(letters) + " "; }

std::string FormatPtuCommand(std::string_view letters, long argument) {
  return std::string(letters) + std::to_string(argument) + " ";
}

long RadiansToPtuCounts(double angle_rad, double arcsec_per_count) {
  return std::lround(angle_rad * kArcsecPerRad / arcsec_per_count);
}

double PtuCountsToRadians(long counts, double arcsec_per_count) {
  return static_cast<double>(counts) * arcsec_per_count / kArcsecPerRad;
}

const char* PtuReplyKindName(PtuReplyKind kind) {
  switch (kind) {
    case PtuReplyKind::kIncomplete:
      return "incomplete";
    case PtuReplyKind::kOk:
      return "ok";
    case PtuReplyKind::kLimit:
      return "limit";
    case PtuReplyKind::kIllegal:
      return "illegal";
    case PtuReplyKind::kError:
      return "error";
  }
  return "unknown";
}

}  // namespace roughscan::hw
