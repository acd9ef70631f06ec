// Multiscale detrended variance, exactly as docs/design.md §5: for each scale w the window
// holds n = round(w / dx) samples (n >= 3); every window start i = 0 .. N-n (stride one)
// fits z = a + b x over its valid samples (least squares, or a robust detrender) and takes
// v_i = (1/m) sum (z - a - b x)^2 over its m valid samples; windows with fewer than 80 %
// valid samples are skipped; the scale's variance is the mean of the kept v_i.
// Least squares runs in O(N) per scale with block-wise prefix sums that all scales share.
//
// Beyond docs/design.md §5 (an option, off by default): the window's v_i may instead be a
// robust variance of its residuals r_j (after the chosen detrender),
//   v_i = (1.4826 MAD)^2,  MAD = median_j |r_j - median_k r_k|,
// which equals the residual variance for Gaussian residuals (1.4826 = 1 / Phi^-1(3/4)) and
// which a minority of gross outliers (rows whose stripe was hidden) barely moves; it costs
// O(n) per window (O(N n) per scale).
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "core/measure/line_fit.hpp"

namespace roughscan::core {

struct LsScratch;
struct WindowBuffers;

// How a window's residuals become its variance: the mean square (docs/design.md §5) or the
// squared MAD scale above.
enum class WindowVariance { kMeanSquare, kMad };
inline constexpr ChoiceTable<WindowVariance, 2> kWindowVarianceNames{
    {{WindowVariance::kMeanSquare, "mean-square"}, {WindowVariance::kMad, "mad"}}};
constexpr const auto& ChoiceNames(WindowVariance) { return kWindowVarianceNames; }

// The default window widths (docs/design.md §5): 8 scales from 10 mm to 180 mm, the widest
// that fits the 0.2 m default profile (docs/geometry.md). ProcessingConfig's default and
// `roughscan analyze`'s.
inline constexpr std::array<double, 8> kDefaultScalesM{0.010, 0.020, 0.030, 0.050,
                                                       0.075, 0.100, 0.140, 0.180};
// The default detrender (ProcessingConfig's and `roughscan analyze`'s).
inline constexpr Detrend kDefaultDetrend = Detrend::kLeastSquares;

struct MultiscaleResult {
  std::vector<double> scales_m;
  std::vector<double> variance_m2;  // NaN for a scale with no kept window
  std::vector<int> windows;         // windows kept per scale
  std::vector<int> samples;         // n per scale (0 when the scale does not fit)
  double dx_m = 0.0;                // median sample spacing used (NaN when undefined)
  // With Compute's `parts` (P + 1 bounds, P parts): per scale and part, row-major
  // scales x parts, the sum of the kept window variances and their count over the windows
  // lying wholly inside the part (empty without parts).
  std::vector<double> part_sum_m2;
  std::vector<int> part_windows;
};

class MultiscaleVariance {
 public:
  MultiscaleVariance(std::vector<double> scales_m, Detrend detrend,
                     WindowVariance window_variance = WindowVariance::kMeanSquare);
  ~MultiscaleVariance();
  MultiscaleVariance(MultiscaleVariance&&) noexcept;
  MultiscaleVariance& operator=(MultiscaleVariance&&) noexcept;

  // `x_m` the lateral positions in profile order (ascending or descending; they need not be
  // strictly monotone, e.g. triangulated rows), `z_m` heights, same length; NaN in x or z
  // marks a missing sample. dx is the median |spacing| of consecutive finite x; a scale
  // whose n = round(w / dx) is below 3 or above the profile length gets samples = 0,
  // windows = 0 and NaN variance. Reuses `out`'s storage (no allocation once warmed up).
  // `parts`: optional sample indices b_0 <= ... <= b_P cutting the profile into P parts
  // [b_p, b_p+1); the same pass then sums each part's windows (MultiscaleResult).
  // Throws std::invalid_argument when the lengths differ or the bounds decrease.
  void Compute(std::span<const double> x_m, std::span<const double> z_m, MultiscaleResult& out,
               std::span<const std::size_t> parts = {});

  const std::vector<double>& scales_m() const { return scales_m_; }

 private:
  std::vector<double> scales_m_;
  Detrend detrend_;
  WindowVariance window_variance_;
  std::vector<double> spacing_;             // |dx| of consecutive samples, for the median
  std::unique_ptr<LsScratch> ls_;           // least-squares kernel's working arrays
  std::unique_ptr<WindowBuffers> buffers_;  // the window-by-window path's
};

// Window length in samples of a scale at sample spacing dx, n = round(w / dx), over a
// profile of `size` samples; 0 when n < 3, n > size or dx is not a finite positive number.
int WindowSamples(double scale_m, double dx_m, std::size_t size);

// Median |x[i+1] - x[i]| over consecutive finite x (NaN when there is no such pair), the
// dx of Compute; `scratch` holds the spacings (reused).
double MedianSpacing(std::span<const double> x_m, std::vector<double>& scratch);

// The O(N·n) definition, window by window: the reference the fast kernel is checked and
// benchmarked against.
void MultiscaleVarianceReference(std::span<const double> x_m, std::span<const double> z_m,
                                 std::span<const double> scales_m, Detrend detrend,
                                 MultiscaleResult& out,
                                 WindowVariance window_variance = WindowVariance::kMeanSquare);

}  // namespace roughscan::core
