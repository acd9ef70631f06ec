// Per-frame latency and memory of a run, for the report's `timing` section (the soak of
// docs/reliability.md): every frame's capture + core time, and the process's peak
// resident set (getrusage) once warmed up and at the end.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/measure/frame_loop.hpp"

namespace roughscan::app {

class RunTimingObserver : public core::FrameObserver {
 public:
  // Warm-up: the first min(100, max(1, budget / 10)) frames.
  explicit RunTimingObserver(std::int64_t frame_budget);
  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming& timing) override;

  // Adds to `timing` (report.json's object): frame_ms_median, frame_ms_p99 (capture + core
  // per frame; p99 by the nearest-rank rule, the ceil(0.99 n)-th smallest), warmup_frames,
  // peak_rss_mb_after_warmup, peak_rss_mb (ru_maxrss, MiB), and, when the run is longer
  // than the warm-up, peak_rss_growth_mb_per_1000_frames after it. Values are wall-clock
  // figures like the rest of `timing`.
  void AddTo(nlohmann::ordered_json& timing) const;

 private:
  std::int64_t warmup_frames_;
  std::vector<float> frame_ms_;
  double warm_rss_mb_ = 0.0;
};

// The process's peak resident set so far (getrusage ru_maxrss), MiB.
double PeakRssMb();

}  // namespace roughscan::app
