#include "io/exr_check.hpp"

#include <array>
#include <cstdint>
#include <fstream>
#include <optional>

namespace roughscan::io {

namespace {

constexpr std::array<unsigned char, 4> kMagic = {0x76, 0x2f, 0x31, 0x01};
constexpr std::uint32_t kLongNames = 0x400;  // version flag: names up to 255 bytes
constexpr std::uint32_t kMultiPart = 0x1000;  // version flag: a list of headers

// Reads a NUL-terminated name of at most `max_length` bytes; nullopt when the file ends or
// the name runs past its limit first.
std::optional<std::string> ReadName(std::ifstream& in, int max_length) {
  std::string name;
  for (char c; in.get(c);) {
    if (c == '\0') return name;
    if (static_cast<int>(name.size()) == max_length) return std::nullopt;
    name.push_back(c);
  }
  return std::nullopt;
}

std::optional<std::uint32_t> ReadLittleEndian32(std::ifstream& in) {
  std::array<unsigned char, 4> b{};
  if (!in.read(reinterpret_cast<char*>(b.data()), 4)) return std::nullopt;
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

// One header: attributes up to the empty name. Sets `empty` when the header has no
// attribute at all (in a multi-part file, the end of the list).
std::string WalkHeader(std::ifstream& in, std::streamoff file_size, int max_name, bool& empty) {
  empty = true;
  while (true) {
    const auto name = ReadName(in, max_name);
    if (!name) return "header ends before its terminator, or a name is longer than " +
                      std::to_string(max_name) + " bytes";
    if (name->empty()) return "";
    empty = false;
    const auto type = ReadName(in, max_name);
    if (!type) return "header attribute '" + *name + "' has no type name";
    const auto size = ReadLittleEndian32(in);
    if (!size) return "header attribute '" + *name + "' has no size";
    const auto claimed = static_cast<std::int32_t>(*size);
    const std::streamoff left = file_size - in.tellg();
    if (claimed < 0 || claimed > left)
      return "header attribute '" + *name + "' claims " + std::to_string(claimed) +
             " bytes, the file has " + std::to_string(left) + " left";
    in.seekg(claimed, std::ios::cur);
  }
}

}  // namespace

std::string ExrHeaderError(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::array<unsigned char, 4> magic{};
  if (!in.read(reinterpret_cast<char*>(magic.data()), 4) || magic != kMagic) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff file_size = in.tellg();
  in.seekg(4);
  const auto version = ReadLittleEndian32(in);
  if (!version) return "OpenEXR file ends inside its version field";
  const int max_name = (*version & kLongNames) != 0 ? 255 : 31;
  bool empty = false;
  if ((*version & kMultiPart) == 0) return WalkHeader(in, file_size, max_name, empty);
  // A multi-part file: headers until an empty one. Each takes at least one byte, so the
  // walk ends within the file.
  for (int part = 0;; ++part) {
    const std::string error = WalkHeader(in, file_size, max_name, empty);
    if (!error.empty()) return "part " + std::to_string(part) + ": " + error;
    if (empty) return part == 0 ? "multi-part OpenEXR file without a part" : "";
  }
}

}  // namespace roughscan::io
