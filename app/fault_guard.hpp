// Faults a run survives (docs/reliability.md, "The fault catalogue"): SIGINT/SIGTERM and a
// device that stops delivering frames end the frame loop like the end of a stream, so the
// verb still writes what it has (report, series, recording) and marks it partial; a
// file-size limit (SIGXFSZ) turns into a failed write that names the file.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/base/sensor_head.hpp"

namespace roughscan::app {

// Ignores SIGXFSZ (main() calls it for every verb), so a write over RLIMIT_FSIZE fails
// with EFBIG and the writer's error names the file instead of the signal killing the
// process. Children (sweep runs, the figure script) inherit the ignored signal.
void IgnoreFileSizeSignal();

// SIGINT and SIGTERM then only set a flag, which GuardedHead reads before each capture; a
// second signal of either kind ends the process at once, as the default would. Installed
// by GuardedHead's constructor, so only verbs with a guarded frame loop (run, record)
// change their signal handling.
void InstallStopHandlers();

// The signal that asked the process to stop (SIGINT or SIGTERM), 0 when none.
int InterruptSignal();

// How a verb's stream ended early: why, after how many frames.
struct EarlyEnd {
  std::string reason;       // "interrupted by SIGINT", "camera lost: <its error>", ...
  std::int64_t frames = 0;  // frames captured (and processed) before the end
  int signal = 0;           // SIGINT/SIGTERM when interrupted, else 0
};

// A SensorHead in front of the backend's: Capture() returns false (the stream ends) when
// a stop signal arrived, when the inner head throws (a camera unplugged, a recording's
// image cut short), or, for a head that never ends by itself (`endless`: the hardware
// camera), when it returns false before the frame budget. early_end() says which.
class GuardedHead : public core::SensorHead {
 public:
  GuardedHead(std::shared_ptr<core::SensorHead> inner, bool endless, std::string what);
  bool Capture(core::Frame& frame) override;
  core::Status SetLaser(bool on) override { return inner_->SetLaser(on); }
  core::Status SetPanTilt(double pan_rad, double tilt_rad) override {
    return inner_->SetPanTilt(pan_rad, tilt_rad);
  }
  const core::Calibration& calibration() const override { return inner_->calibration(); }

  // Set once the stream ended early (empty reason otherwise); `frames` counts the frames
  // delivered before it.
  const EarlyEnd& early_end() const { return early_end_; }
  bool ended_early() const { return !early_end_.reason.empty(); }

 private:
  std::shared_ptr<core::SensorHead> inner_;
  bool endless_;
  std::string what_;  // the device's name in the reason ("camera", "replay DIR")
  std::int64_t delivered_ = 0;
  EarlyEnd early_end_;
};

// Whether `backend` streams without an end of its own, so that running out of frames means
// the device was lost: the real camera (`hw`) on a live device (a V4L2 index or /dev/video*,
// hw::ClassifyCameraSource), not on a video file, an image pattern or a directory of images,
// which simply end.
bool EndlessStream(const std::string& backend, const std::string& device);

// The exit status of a verb whose stream ended early: 128 + the signal when interrupted
// (130 for SIGINT, 143 for SIGTERM, as a shell reports a killed process), 1 for a lost
// device.
int EarlyEndExitCode(const EarlyEnd& end);

// Adds `"partial": {"reason": ..., "frames": N}` to a report (report.json of a run that
// ended early; absent from a complete run's report).
void MarkPartial(const EarlyEnd& end, nlohmann::ordered_json& report);

// Thrown by a verb that ended early after writing its partial outputs and printing its
// line (EarlyEndLine): main() exits with `code` and prints nothing more.
struct EarlyEndExit {
  int code = 1;
};

// The one line a verb prints on stderr for an early end, naming what it wrote.
std::string EarlyEndLine(const std::string& verb, const EarlyEnd& end, const std::string& wrote);

}  // namespace roughscan::app
