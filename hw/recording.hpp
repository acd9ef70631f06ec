// A recording on disk: one image per frame (PNG, or EXR for linear values) and one JSON
// line per frame in frames.jsonl, plus the head's calibration.yaml. Written crash-safe:
// each image goes to a temporary name and is renamed into place, and only then is its
// JSON line appended and flushed; a recording killed at any moment leaves every frame
// that has a line readable, and at worst a truncated last line, which the reader skips.
//
// frames.jsonl line (keys fixed, units in the names):
//   {"frame":12,"file":"frame_000012.png","time_s":1.2,"pan_rad":0,"tilt_rad":0,
//    "exposure_s":0.005,"gain":1,"laser_on":true}
// A navigation recording adds, per frame, the platform's odometry at the frame and the
// velocity command it was driving under when the frame was taken (docs/hardware.md,
// "Recordings"); a replay drives by them (hw/replay.hpp):
//    ..., "odometry":[x_m, y_m, heading_rad], "command":[forward_m_s, turn_rad_s]}
// Numbers are written shortest round-trip, so they read back exactly.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/calibration.hpp"
#include "core/base/frame.hpp"
#include "core/base/sensor_head.hpp"

namespace roughscan::hw {

// The platform at one frame of a navigation recording.
struct FrameMotion {
  core::Pose2 odometry;      // the platform's odometry once the frame was taken
  double forward_m_s = 0.0;  // the velocity command the frame was taken under
  double turn_rad_s = 0.0;
};

// What frames.jsonl says about one frame.
struct FrameRecord {
  std::int64_t frame = 0;
  std::string file;  // relative to the recording directory
  double time_s = 0.0;
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
  double exposure_s = 0.0;
  double gain = 1.0;
  bool laser_on = true;
  core::PixelFormat pixel_format = core::PixelFormat::kRgb;  // as the camera delivered it
  std::optional<FrameMotion> motion = std::nullopt;  // navigation recordings only
};

// One JSON line (no newline) for a record.
std::string FormatFrameRecord(const FrameRecord& record);
// Parses one line. Returns nullopt and sets `error` when it is not a valid record (bad
// JSON, missing or mistyped key, a file name that leaves the directory). Pure; never throws.
std::optional<FrameRecord> ParseFrameRecord(std::string_view line, std::string* error);

class RecordingWriter {
 public:
  // Creates `dir` (and parents), writes calibration.yaml, opens frames.jsonl for appending.
  // `format` is "png" or "exr". Throws std::runtime_error naming the path.
  RecordingWriter(const std::string& dir, const core::Calibration& calibration,
                  const std::string& format = "png");
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Image first (temp name, fsync, rename), then the line (append, flush, fsync).
  // `motion`: the platform at the frame (navigation recordings), or null.
  void Write(const core::Frame& frame, const FrameMotion* motion = nullptr);
  std::int64_t frames_written() const { return written_; }

 private:
  std::string dir_;
  std::string format_;
  std::FILE* index_ = nullptr;
  std::int64_t written_ = 0;
};

struct Recording {
  std::string dir;
  core::Calibration calibration;  // calibration.yaml, or the default head if absent
  bool has_calibration_file = false;
  std::vector<FrameRecord> frames;
  std::vector<std::string> warnings;  // e.g. a skipped truncated last line
};

// Reads frames.jsonl. A bad last line (no newline, cut JSON: a killed writer) is skipped
// with a warning; a bad line elsewhere, or a missing image, throws std::runtime_error
// "DIR/frames.jsonl:LINE: ...".
Recording ReadRecording(const std::string& dir);

}  // namespace roughscan::hw
