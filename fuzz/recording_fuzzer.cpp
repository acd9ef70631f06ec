// libFuzzer target: the recording reader (hw/recording.hpp). The input is a frames.jsonl:
// each line goes through ParseFrameRecord (which must never throw) and a parsed record
// must survive FormatFrameRecord -> ParseFrameRecord unchanged; then the whole input is
// read by ReadRecording from a scratch recording folder, which must either return or throw
// std::runtime_error naming frames.jsonl. One image, frame_000000.png, exists in the folder
// so records naming it get past the missing-image check.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "fuzz/fuzz_support.hpp"
#include "hw/recording.hpp"

namespace {

using roughscan::fuzz::Fail;
using roughscan::hw::FrameRecord;

bool Same(const FrameRecord& a, const FrameRecord& b) {
  return a.frame == b.frame && a.file == b.file && a.time_s == b.time_s && a.pan_rad == b.pan_rad &&
         a.tilt_rad == b.tilt_rad && a.exposure_s == b.exposure_s && a.gain == b.gain &&
         a.laser_on == b.laser_on;
}

void CheckLine(std::string_view line) {
  std::string error;
  const auto record = roughscan::hw::ParseFrameRecord(line, &error);
  if (!record) {
    if (error.empty()) Fail("rejected record without a reason");
    return;
  }
  if (!std::isfinite(record->time_s) || record->frame < 0) Fail("accepted a bad record");
  const std::filesystem::path file(record->file);
  if (file.is_absolute()) Fail("accepted an absolute image path");
  for (const auto& part : file)
    if (part == "..") Fail("accepted an image path that leaves the recording");
  const std::string again = roughscan::hw::FormatFrameRecord(*record);
  const auto back = roughscan::hw::ParseFrameRecord(again, &error);
  if (!back) Fail("formatted record does not parse: " + error + ": " + again);
  if (!Same(*record, *back)) Fail("record changed in a format/parse round trip: " + again);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const roughscan::fuzz::ScratchDir dir;
  // ReadRecording only checks that a frame's image exists; decoding is Replay's job.
  static const bool image_written = !dir.Write("frame_000000.png", "").empty();
  (void)image_written;
  const std::string_view text = roughscan::fuzz::AsText(data, size);

  // Line by line through the pure parser.
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t eol = text.find('\n', pos);
    CheckLine(text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos));
    if (eol == std::string_view::npos) break;
    pos = eol + 1;
  }

  // The whole file through the reader.
  dir.Write("frames.jsonl", text);
  try {
    const roughscan::hw::Recording rec = roughscan::hw::ReadRecording(dir.path().string());
    for (const auto& r : rec.frames)
      if (r.file.empty()) Fail("recording holds a frame without an image");
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find("frames.jsonl") == std::string::npos)
      Fail(std::string("error does not name frames.jsonl: ") + e.what());
  }
  return 0;
}
