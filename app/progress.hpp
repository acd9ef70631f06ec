// Progress of a long loop on stderr. On a terminal: one bar redrawn in place with rate and
// ETA (at most 10 redraws a second); otherwise (logs, pipes, CI) a plain line every 10 %.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "core/measure/frame_loop.hpp"

namespace roughscan::app {

class Progress {
 public:
  // `total` steps of `unit` ("frames"); `enabled` false prints nothing.
  Progress(std::string label, std::int64_t total, std::string unit, bool enabled = true,
           std::FILE* out = stderr);
  // Reports that `done` steps are complete.
  void Update(std::int64_t done);
  // Ends the display (final line on a terminal).
  void Finish();

  // The text of one display for `done` of `total` after `elapsed_s` (for tests).
  static std::string Line(const std::string& label, std::int64_t done, std::int64_t total,
                          const std::string& unit, double elapsed_s, bool bar);

 private:
  std::string label_;
  std::int64_t total_;
  std::string unit_;
  bool enabled_;
  std::FILE* out_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  int last_decile_ = -1;
  bool finished_ = false;
  std::int64_t done_ = 0;
};

// Frame loops' progress: one step per captured frame, counted on across the loops it
// observes (a verb that runs several, like `templates build`); the verb calls
// Progress::Finish when its last loop is done.
class FrameProgress : public core::FrameObserver {
 public:
  explicit FrameProgress(Progress& progress) : progress_(progress) {}
  void OnFrame(const core::Frame&, const core::FrameResult*, const core::FrameTiming&) override {
    progress_.Update(++frames_);
  }

 private:
  Progress& progress_;
  std::int64_t frames_ = 0;
};

}  // namespace roughscan::app
