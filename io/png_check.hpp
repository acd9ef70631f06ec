// A silent PNG decode check (docs/reliability.md, "One line on bad files"). OpenImageIO's
// PNG reader records libpng's error, but libpng then falls through to its default handler,
// which prints "libpng error: ..." on stderr before roughscan's own line. The readers
// (sim's heightmaps, hw's frame images) first decode the file here, with handlers that
// keep libpng's messages, so a corrupt or truncated PNG is refused with one line.
#pragma once

#include <string>

namespace roughscan::io {

// Decodes every row of `path` when it starts with the PNG signature, without printing:
// returns libpng's error message (e.g. "IDAT: Read error: hit end of file") when the file
// is truncated or corrupt, "" when it decodes or is not a PNG (or cannot be opened: the
// caller's reader names that error).
std::string PngDecodeError(const std::string& path);

}  // namespace roughscan::io
