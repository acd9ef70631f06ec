#include "core/measure/running_average.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roughscan::core {

RunningAverage::RunningAverage(int frames, int scales)
    : frames_(frames), scales_(scales), ring_(static_cast<std::size_t>(frames) * scales) {
  if (frames < 1)
    throw std::invalid_argument("running average: frames must be >= 1, got " +
                                std::to_string(frames));
}

void RunningAverage::Add(std::span<const double> v) {
  double* slot = ring_.data() + static_cast<std::size_t>(next_) * scales_;
  for (int k = 0; k < scales_; ++k)
    slot[k] = k < static_cast<int>(v.size()) ? v[k] : std::numeric_limits<double>::quiet_NaN();
  next_ = (next_ + 1) % frames_;
  if (count_ < frames_) ++count_;
}

void RunningAverage::Mean(std::span<double> out) const {
  for (int k = 0; k < scales_ && k < static_cast<int>(out.size()); ++k) {
    double s = 0;
    int m = 0;
    for (int f = 0; f < count_; ++f) {
      const double v = ring_[static_cast<std::size_t>(f) * scales_ + k];
      if (std::isfinite(v)) {
        s += v;
        ++m;
      }
    }
    out[k] = m > 0 ? s / m : std::numeric_limits<double>::quiet_NaN();
  }
}

void RunningAverage::Reset() {
  next_ = 0;
  count_ = 0;
}

}  // namespace roughscan::core
