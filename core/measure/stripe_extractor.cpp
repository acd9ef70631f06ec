#include "core/measure/stripe_extractor.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <opencv2/core/hal/intrin.hpp>

namespace roughscan::core {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ParabolaOffset(double m, double c, double p) {
  const double denom = m - 2 * c + p;
  if (!(denom < 0)) return 0.0;  // not a strict maximum (flat top): stay on the pixel
  return std::clamp(0.5 * (m - p) / denom, -0.5, 0.5);
}

double GaussianOffset(double m, double c, double p) {
  if (!(m > 0 && p > 0 && c > 0)) return ParabolaOffset(m, c, p);
  return ParabolaOffset(std::log(m), std::log(c), std::log(p));
}

// Contiguous run of pixels >= fraction * peak around the peak: [a, b].
template <class T>
void PeakRun(const T* row, int n, int peak, float fraction, int& a, int& b) {
  const float level = fraction * static_cast<float>(row[peak]);
  a = peak;
  b = peak;
  while (a > 0 && row[a - 1] >= level) --a;
  while (b + 1 < n && row[b + 1] >= level) ++b;
}

// Centre of gravity over a window symmetric about the peak, +-1.5 half-maximum run
// widths (about 3.5 sigma for a Gaussian, so the cut tails are negligible).
template <class T>
double CentroidOffset(const T* row, int n, int peak, int half_max_width) {
  const int k = std::max(2, (3 * half_max_width + 1) / 2);
  const int a = std::max(0, peak - k), b = std::min(n - 1, peak + k);
  double s = 0, sw = 0;
  for (int i = a; i <= b; ++i) {
    s += static_cast<double>(row[i]) * (i - peak);
    sw += row[i];
  }
  return sw > 0 ? s / sw : 0.0;
}

}  // namespace

namespace {

// Largest value in row[a, b) (0 when empty).
template <class T>
T RangeMax(const T* row, int a, int b) {
  T m = 0;
  for (int c = a; c < b; ++c) m = std::max(m, row[c]);
  return m;
}

// Column of the first maximum of row[0, n), n >= 1.
template <class T>
int ArgMax(const T* row, int n) {
  int peak = 0;
  T best = row[0];
  for (int c = 1; c < n; ++c)
    if (row[c] > best) {
      best = row[c];
      peak = c;
    }
  return peak;
}

#if CV_SIMD128
// The 16-bit forms eight columns at a time (the frame difference's output type).
template <>
std::uint16_t RangeMax(const std::uint16_t* row, int a, int b) {
  std::uint16_t m = 0;
  int c = a;
  if (b - a >= 8) {
    cv::v_uint16x8 v = cv::v_load(row + c);
    for (c += 8; c + 8 <= b; c += 8) v = cv::v_max(v, cv::v_load(row + c));
    m = cv::v_reduce_max(v);
  }
  for (; c < b; ++c) m = std::max(m, row[c]);
  return m;
}

template <>
int ArgMax(const std::uint16_t* row, int n) {
  // The maximum, then the first column holding it.
  const std::uint16_t best = RangeMax(row, 0, n);
  int c = 0;
  const cv::v_uint16x8 target = cv::v_setall_u16(best);
  for (; c + 8 <= n; c += 8) {
    const int mask = cv::v_signmask(cv::v_load(row + c) == target);
    if (mask) return c + std::countr_zero(static_cast<unsigned>(mask));
  }
  while (row[c] != best) ++c;
  return c;
}
#endif

// ---- Centre from the flanks (kFlanks) ---------------------------------------------------------
constexpr int kCoarseBoxPx = 5;  // coarse search and edge smoothing: 5 px (a speckle grain or two)

// Exact running sums: integers for the 16-bit difference (one-cycle adds), double for
// float rows (exact for the integer-valued rows of tests, so both give the same bits).
template <class T>
using SumOf = std::conditional_t<std::is_integral_v<T>, std::int64_t, double>;

// Start of the `box`-wide run of row[0, n) with the largest sum (first on ties), and the sum.
template <class T>
int BestBox(const T* row, int n, int box, double& best) {
  SumOf<T> s = 0;
  for (int i = 0; i < box; ++i) s += row[i];
  SumOf<T> top = s;
  int start = 0;
  for (int i = box; i < n; ++i) {
    s += static_cast<SumOf<T>>(row[i]) - static_cast<SumOf<T>>(row[i - box]);
    if (s > top) {
      top = s;
      start = i - box + 1;
    }
  }
  best = static_cast<double>(top);
  return start;
}

// Largest sum of a `box`-wide run whose centre (start + box / 2) lies outside [lo, hi]
// (0 when none): one running sum, the maximum taken on either side of the band.
template <class T>
double RivalBox(const T* row, int n, int box, int lo, int hi) {
  SumOf<T> s = 0, best = 0;
  for (int i = 0; i < box; ++i) s += row[i];
  // The run [i - box + 1, i] has its centre at i - box + 1 + box / 2.
  const int shift = box / 2 - box + 1;
  int i = box - 1;
  const auto advance = [&] {
    ++i;
    s += static_cast<SumOf<T>>(row[i]) - static_cast<SumOf<T>>(row[i - box]);
  };
  if (i + shift < lo) best = std::max(best, s);
  while (i + 1 < n && i + 1 + shift < lo) {
    advance();
    best = std::max(best, s);
  }
  while (i + 1 < n && i + 1 + shift <= hi) advance();
  if (i + shift > hi) best = std::max(best, s);
  while (i + 1 < n) {
    advance();
    best = std::max(best, s);
  }
  return static_cast<double>(best);
}

// Mean of row[i-2 .. i+2] (clipped to the row): the profile whose edges are located.
template <class T>
double Mean5(const T* row, int n, int i) {
  const int a = std::max(0, i - 2), b = std::min(n - 1, i + 2);
  double s = 0;
  for (int k = a; k <= b; ++k) s += static_cast<double>(row[k]);
  return s / (b - a + 1);
}

// The sub-pixel ends [left, right] of the run around p where the 5-px mean profile m stays
// >= level, each crossing interpolated linearly between the last pixel inside and the
// first outside.
template <class T>
void RunEnds(const T* row, int n, int p, double level, double& left, double& right) {
  int a = p, b = p;
  while (a > 0 && Mean5(row, n, a - 1) >= level) --a;
  while (b + 1 < n && Mean5(row, n, b + 1) >= level) ++b;
  const auto beyond = [&](int inside, int outside) {
    if (outside < 0 || outside >= n) return 0.0;
    const double vi = Mean5(row, n, inside), vo = Mean5(row, n, outside);
    return vi > vo ? std::clamp((vi - level) / (vi - vo), 0.0, 1.0) : 0.0;
  };
  left = a - beyond(a, a - 1);
  right = b + beyond(b, b + 1);
}

// The centre of a wide, real-camera line on one row from its flanks (kFlanks):
//   coarse   p = the centre of the brightest 5-px run (not the brightest pixel: speckle);
//   level    P = max of the 5-px mean profile m over p +- 2 (the line's top, or plateau);
//   flanks   the sub-pixel crossings x_l(f), x_r(f) of f P by m, for f = 0.25, 0.35, 0.45;
//   centre   the mean of the midpoints (x_l(f) + x_r(f)) / 2; width x_r - x_l at f = 0.5.
// Why the flanks and not the intensities: where the line saturates, on - off is 255 - off,
// so the laser-off texture is printed, inverted, on the flat top (a chessboard square there
// moves a centre of gravity or a smoothed maximum by pixels), and speckle modulates the
// whole line. The lower flanks are steep and unsaturated, a fixed fraction of the line's
// own top, so the window follows the line's width and exposure; the midpoint is the centre
// of any symmetric profile, clipped or not, and three levels average the speckle on the
// flanks. Levels above half are left out: a darker square under a saturated top is ~0.6 P.
// Confidence: 1 - R / S with S the sum over the line's own width at the centre and R the
// largest sum of another run as wide whose centre is more than max(guard_px, 2 width) away:
// a ratio at the line's scale, so exposure, per-pixel speckle and noise do not change what
// it means. Returns false for a row without signal.
template <class T>
bool FlanksCentre(const T* row, int n, int guard_px, double& col, float& conf, float& width) {
  // Coarse position: the brightest short run.
  const int box = std::min(kCoarseBoxPx, n);
  double box_sum = 0;
  const int p = BestBox(row, n, box, box_sum) + box / 2;
  if (!(box_sum > 0)) return false;
  // The line's top on the smoothed profile.
  double top = 0;
  for (int i = std::max(0, p - 2); i <= std::min(n - 1, p + 2); ++i)
    top = std::max(top, Mean5(row, n, i));
  // Midpoints of the flanks at three levels; the width at half the top.
  constexpr double kLevels[] = {0.25, 0.35, 0.45};
  double sum = 0, left = 0, right = 0;
  for (double f : kLevels) {
    RunEnds(row, n, p, f * top, left, right);
    sum += 0.5 * (left + right);
  }
  col = sum / std::size(kLevels);
  RunEnds(row, n, p, 0.5 * top, left, right);
  const double w = std::max(1.0, right - left);
  width = static_cast<float>(w);
  // Confidence at the line's own scale.
  const int wb = std::clamp(static_cast<int>(std::lround(w)), 1, n);
  const int centre = static_cast<int>(std::lround(col));
  const int guard = std::max(guard_px, static_cast<int>(std::ceil(2 * w)));
  double own = 0;
  for (int i = centre - wb / 2; i < centre - wb / 2 + wb; ++i)
    own += static_cast<double>(row[std::clamp(i, 0, n - 1)]);
  const double rival = RivalBox(row, n, wb, centre - guard, centre + guard);
  conf = own > 0 ? static_cast<float>(std::clamp(1.0 - rival / own, 0.0, 1.0)) : 0.0f;
  return true;
}

// The rows of one difference image of element type T (16-bit fixed point or float).
template <class T>
void ExtractRows(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& o,
                 std::span<double> col_px, std::span<float> confidence, std::span<float> width_px) {
  const int n = diff.cols;
  for (int r = 0; r < diff.rows; ++r) {
    const T* row = diff.ptr<T>(r);
    if (o.extraction == Extraction::kFlanks) {
      double col = kNaN;
      float conf = 0.0f, width = 0.0f;
      if (FlanksCentre(row, n, o.guard_px, col, conf, width)) col += col_offset;
      confidence[r] = conf;
      if (!width_px.empty()) width_px[r] = width;
      col_px[r] = (o.reject_weak_rows && conf < o.weak_row_confidence) ? kNaN : col;
      continue;
    }
    // The maximum (first one on ties).
    const int peak = ArgMax(row, n);
    const T best = row[peak];
    if (!(best > 0)) {
      col_px[r] = kNaN;
      confidence[r] = 0.0f;
      if (!width_px.empty()) width_px[r] = 0.0f;
      continue;
    }
    // Confidence: the strongest competitor outside the guard band, which is at least
    // guard_px and at least twice the peak's half-maximum width (wide stripes).
    int ha = 0, hb = 0;
    PeakRun(row, n, peak, 0.5f, ha, hb);
    const int guard = std::max(o.guard_px, 2 * (hb - ha + 1));
    const T rival = std::max(RangeMax(row, 0, std::max(0, peak - guard)),
                             RangeMax(row, std::min(n, peak + guard + 1), n));
    const float conf =
        std::clamp(1.0f - static_cast<float>(rival) / static_cast<float>(best), 0.0f, 1.0f);
    double offset = 0.0;
    const bool inner = peak > 0 && peak + 1 < n;
    switch (o.extraction) {
      case Extraction::kMax:
        break;
      case Extraction::kParabola:
        if (inner) offset = ParabolaOffset(row[peak - 1], row[peak], row[peak + 1]);
        break;
      case Extraction::kGaussian:
        if (inner) offset = GaussianOffset(row[peak - 1], row[peak], row[peak + 1]);
        break;
      case Extraction::kCentroid:
        offset = CentroidOffset(row, n, peak, hb - ha + 1);
        break;
      case Extraction::kFlanks:  // handled above
        break;
    }
    confidence[r] = conf;
    if (!width_px.empty()) width_px[r] = static_cast<float>(hb - ha + 1);
    col_px[r] =
        (o.reject_weak_rows && conf < o.weak_row_confidence) ? kNaN : col_offset + peak + offset;
  }
}

}  // namespace

void ExtractStripe(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& options,
                   std::span<double> col_px, std::span<float> confidence) {
  ExtractStripe(diff, col_offset, options, col_px, confidence, {});
}

void ExtractStripe(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& options,
                   std::span<double> col_px, std::span<float> confidence,
                   std::span<float> width_px) {
  if (diff.type() == CV_16UC1) {
    ExtractRows<std::uint16_t>(diff, col_offset, options, col_px, confidence, width_px);
  } else if (diff.type() == CV_32FC1) {
    ExtractRows<float>(diff, col_offset, options, col_px, confidence, width_px);
  } else {
    throw std::invalid_argument("stripe extractor: difference image must be CV_16UC1 or CV_32FC1");
  }
}

}  // namespace roughscan::core
