// An OpenEXR header check before OpenImageIO opens a file (docs/reliability.md, "One line
// on bad files"). OpenEXR 3.1 (Debian 12) allocates each header attribute at the size the
// file claims before it reads the value: a corrupt size field of 1.7 GB allocates 1.7 GB
// and fails only after that (found by the heightmap fuzzer). The readers (sim's
// heightmaps, hw's frame images) first walk the header here, where no claimed size is
// allocated, and refuse a file whose attributes claim more bytes than it holds.
#pragma once

#include <string>

namespace roughscan::io {

// When `path` starts with the OpenEXR magic number, walks its header(s) (every part of a
// multi-part file): each attribute's name, type name and size, without reading values.
// Returns the first problem (e.g. "header attribute 'capDate' claims 1751342612 bytes,
// the file has 300 left"; "header ends before its terminator"), or "" when the header is
// sound, the file is not an OpenEXR file, or it cannot be opened (the caller's reader
// names that error).
std::string ExrHeaderError(const std::string& path);

}  // namespace roughscan::io
