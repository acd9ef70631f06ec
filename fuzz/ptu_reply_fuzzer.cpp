// libFuzzer target: the PTU reply parser (hw/ptu_protocol.hpp) on arbitrary bytes from the
// serial line. The driver loop is replayed: parse, drop `consumed` bytes, repeat until the
// parser asks for more. Invariants: never reads past the buffer (ASan), `consumed` never
// exceeds the buffer and is positive for every complete reply (so the loop ends), a value
// is finite, and a reply's text holds no line break.
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz/fuzz_support.hpp"
#include "hw/ptu_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using roughscan::fuzz::Fail;
  using roughscan::hw::PtuReplyKind;
  // A copy of exactly `size` bytes on the heap, so a read past the end is caught.
  const std::string bytes(roughscan::fuzz::AsText(data, size));
  std::string_view rest = bytes;
  while (true) {
    const roughscan::hw::PtuReply reply = roughscan::hw::ParsePtuReply(rest);
    if (reply.consumed > rest.size()) Fail("consumed more bytes than the buffer holds");
    if (reply.value && !std::isfinite(*reply.value)) Fail("reply value is not finite");
    if (reply.text.find_first_of("\r\n") != std::string::npos) Fail("reply text holds a line end");
    if (std::string(roughscan::hw::PtuReplyKindName(reply.kind)) == "unknown")
      Fail("reply kind has no name");
    if (reply.kind == PtuReplyKind::kIncomplete) {
      // What is left must be one unterminated line (the parser skipped every full one).
      if (rest.substr(reply.consumed).find_first_of("\r\n") != std::string_view::npos)
        Fail("incomplete reply left a complete line unparsed");
      break;
    }
    if (reply.consumed == 0) Fail("complete reply consumed no bytes");
    if (reply.text.empty() || (reply.text[0] != '*' && reply.text[0] != '!'))
      Fail("reply text does not start with '*' or '!'");
    rest.remove_prefix(reply.consumed);
  }
  return 0;
}
