// Running average of the per-frame multiscale variance over the last K frames that had a
// measurement (the paper, §3.2: 20 frames in Fig. 4), per scale over the frames where that
// scale was finite. Variances are averaged (the std is the square root of the mean), so
// the average is the multiscale variance of the K profiles pooled. Fixed storage, no
// allocation after construction.
#pragma once

#include <span>
#include <vector>

namespace roughscan::core {

class RunningAverage {
 public:
  RunningAverage(int frames, int scales);

  // Pushes one frame's variances (NaN entries are skipped for that scale).
  void Add(std::span<const double> variance_m2);
  // Mean per scale over the frames in the window; NaN where none was finite.
  void Mean(std::span<double> out) const;
  void Reset();
  int count() const { return count_; }  // frames currently in the window (<= K)

 private:
  int frames_, scales_;
  std::vector<double> ring_;  // frames x scales
  int next_ = 0, count_ = 0;
};

}  // namespace roughscan::core
