#include "core/navigation/ground_roughness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/base/math.hpp"
#include "core/base/median.hpp"

namespace roughscan::core {

RobustFrameAverage::RobustFrameAverage(int frames) : frames_(frames) {
  if (frames < 1)
    throw std::invalid_argument("RobustFrameAverage: frames must be >= 1, got " +
                                std::to_string(frames));
  ring_.assign(frames, 0.0);
  scratch_.reserve(frames);
  kept_.assign(frames, 1);
}

void RobustFrameAverage::Add(double variance_m2) {
  if (!std::isfinite(variance_m2) || variance_m2 < 0) return;
  ring_[next_] = variance_m2;
  next_ = (next_ + 1) % frames_;
  count_ = std::min(count_ + 1, frames_);
}

void RobustFrameAverage::Reset() {
  next_ = 0;
  count_ = 0;
}

int RobustFrameAverage::Classify() const {
  // The window is ring_[0 .. count_) (the ring fills from 0; order does not matter).
  // A zero variance (a perfectly flat profile) has log -inf: it is kept when the median is
  // also zero, else it is an outlier like any other far-off frame.
  const auto log_of = [](double v) { return v > 0 ? std::log(v) : -std::numeric_limits<double>::infinity(); };
  scratch_.clear();
  for (int i = 0; i < count_; ++i) scratch_.push_back(log_of(ring_[i]));
  const double median = MedianInPlace(scratch_.data(), scratch_.size());
  if (!std::isfinite(median)) {
    std::fill(kept_.begin(), kept_.end(), 1);
    return count_;
  }
  for (int i = 0; i < count_; ++i) scratch_[i] = std::abs(log_of(ring_[i]) - median);
  const double mad = MedianInPlace(scratch_.data(), scratch_.size());
  const double spread = std::max(kMadToSigma * (std::isfinite(mad) ? mad : 0.0), kMinLogSpread);
  int kept = 0;
  for (int i = 0; i < count_; ++i) {
    kept_[i] = std::abs(log_of(ring_[i]) - median) <= kHampelSigmas * spread;
    kept += kept_[i];
  }
  return kept;
}

double RobustFrameAverage::StdM() const {
  if (count_ == 0) return kNaN;
  const int kept = Classify();
  double sum = 0.0;
  for (int i = 0; i < count_; ++i)
    if (kept_[i]) sum += ring_[i];
  return std::sqrt(sum / kept);  // kept >= 1: at least half the frames lie at the median
}

double RobustFrameAverage::PlainStdM() const {
  if (count_ == 0) return kNaN;
  double sum = 0.0;
  for (int i = 0; i < count_; ++i) sum += ring_[i];
  return std::sqrt(sum / count_);
}

int RobustFrameAverage::Rejected() const { return count_ == 0 ? 0 : count_ - Classify(); }

}  // namespace roughscan::core
