// The roughness the closed loop labels the ground under the stripe with (docs/navigation.md,
// "Outlier frames"): the running average of the last K frames' variances at the headline
// scale, as the pipeline's (core/measure/running_average.hpp), but robust to single frames
// of false stripe centres.
//
// Why: in full sun a frame whose motion search failed differences against a misregistered
// previous frame; the sunlit texture left in the difference gives false stripe centres on a
// fifth to a third of the rows, and that one frame reads 4-13 mm at 100 mm on dirt whose
// true roughness is 1.1 mm. Averaged over 20 frames it lifts the dirt's sigma to 2-9 mm for
// the next 20 frames, over the 4 mm threshold (development seeds 101, 102 in 1000 W/m² sun).
// The height noise is not the cause: 0.08 mm per sample, a floor of 0.3 % of the dirt's
// variance.
//
// The Hampel identifier on the frames of the window: a frame whose log variance lies more than
// kHampelSigmas robust standard deviations (kMadToSigma x the MAD of the window's log
// variances, at least kMinLogSpread) from the window's median is left out, and the variances of
// the others are averaged. Log: a frame's variance scatters in proportion to its size, so one
// rule serves smooth and rough ground. With no outlier the result is the plain running
// average; a window whose frames are mostly rough stays rough (the median is the majority's).
#pragma once

#include <vector>

namespace roughscan::core {

inline constexpr double kHampelSigmas = 3.0;  // the Hampel identifier's usual 3 sigma
// The smallest robust spread of log variance: frames within a factor e^(3 x 0.25) = 2.1 in
// variance (1.45 in std) of the median are always kept, however alike the others are.
inline constexpr double kMinLogSpread = 0.25;

class RobustFrameAverage {
 public:
  explicit RobustFrameAverage(int frames);  // K, @pre >= 1 (throws std::invalid_argument)

  // Pushes one frame's variance (a non-finite or negative one is skipped).
  void Add(double variance_m2);
  void Reset();
  int count() const { return count_; }  // frames in the window (<= K)

  // sqrt of the mean variance of the window's kept frames (NaN when empty).
  double StdM() const;
  // The plain running average's std over the same window (no frame left out).
  double PlainStdM() const;
  // Frames of the window StdM() leaves out.
  int Rejected() const;

 private:
  // Marks kept_ and returns the number kept.
  int Classify() const;

  int frames_;
  std::vector<double> ring_;
  int next_ = 0, count_ = 0;
  mutable std::vector<double> scratch_;
  mutable std::vector<char> kept_;
};

}  // namespace roughscan::core
