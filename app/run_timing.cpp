#include "app/run_timing.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>

namespace roughscan::app {

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

RunTimingObserver::RunTimingObserver(std::int64_t frame_budget)
    : warmup_frames_(std::min<std::int64_t>(100, std::max<std::int64_t>(1, frame_budget / 10))) {
  // Reserved up front, so the latencies themselves do not grow the resident set.
  frame_ms_.reserve(static_cast<std::size_t>(std::max<std::int64_t>(0, frame_budget)));
}

void RunTimingObserver::OnFrame(const core::Frame&, const core::FrameResult*,
                                const core::FrameTiming& timing) {
  frame_ms_.push_back(static_cast<float>(timing.capture_ms + timing.core_ms));
  if (static_cast<std::int64_t>(frame_ms_.size()) == warmup_frames_) warm_rss_mb_ = PeakRssMb();
}

void RunTimingObserver::AddTo(nlohmann::ordered_json& timing) const {
  if (frame_ms_.empty()) return;
  // Median (mean of the two middle values for an even count) and nearest-rank p99.
  std::vector<float> sorted = frame_ms_;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n)));
  timing["frame_ms_median"] = median;
  timing["frame_ms_p99"] = static_cast<double>(sorted[std::max<std::size_t>(rank, 1) - 1]);
  const double peak = PeakRssMb();
  const auto frames = static_cast<std::int64_t>(n);
  if (frames >= warmup_frames_) {
    timing["warmup_frames"] = warmup_frames_;
    timing["peak_rss_mb_after_warmup"] = warm_rss_mb_;
  }
  timing["peak_rss_mb"] = peak;
  if (frames > warmup_frames_)
    timing["peak_rss_growth_mb_per_1000_frames"] =
        (peak - warm_rss_mb_) * 1000.0 / static_cast<double>(frames - warmup_frames_);
}

}  // namespace roughscan::app
