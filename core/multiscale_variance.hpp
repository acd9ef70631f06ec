// Multiscale detrended variance, exactly as DESIGN.md §5: for each scale w the window
// holds n = round(w / dx) samples (n >= 3); every window start i = 0 .. N-n (stride one)
// fits z = a + b x over its valid samples (least squares, or a robust detrender) and takes
// v_i = (1/m) sum (z - a - b x)^2 over its m valid samples; windows with fewer than 80 %
// valid samples are skipped; the scale's variance is the mean of the kept v_i.
// Least squares runs in O(N) per scale with centred running sums.
#pragma once

#include <span>
#include <string_view>
#include <vector>

namespace roughscan::core {

enum class Detrend { kLeastSquares, kHuber, kTukey, kTheilSen };

// "ls" | "huber" | "tukey" | "theil-sen"; throws std::invalid_argument otherwise.
Detrend ParseDetrend(std::string_view name);

struct MultiscaleResult {
  std::vector<double> scales_m;
  std::vector<double> variance_m2;  // NaN for a scale with no kept window
  std::vector<int> windows;         // windows kept per scale
  std::vector<int> samples;         // n per scale (0 when the scale does not fit)
};

class MultiscaleVariance {
 public:
  MultiscaleVariance(std::vector<double> scales_m, Detrend detrend);

  // `x_m` ascending (the lateral positions), `z_m` heights, same length; NaN in z marks a
  // missing sample. dx is the median spacing of consecutive x. Reuses `out`'s storage.
  void Compute(std::span<const double> x_m, std::span<const double> z_m,
               MultiscaleResult& out);

  const std::vector<double>& scales_m() const { return scales_m_; }

 private:
  std::vector<double> scales_m_;
  Detrend detrend_;
  std::vector<double> scratch_;  // robust detrenders' working storage
};

// The O(N·n) definition, window by window: the reference the fast kernel is checked and
// benchmarked against.
void MultiscaleVarianceReference(std::span<const double> x_m, std::span<const double> z_m,
                                 std::span<const double> scales_m, Detrend detrend,
                                 MultiscaleResult& out);

}  // namespace roughscan::core
