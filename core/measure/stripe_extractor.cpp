#include "core/measure/stripe_extractor.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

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

// The rows of one difference image of element type T (16-bit fixed point or float).
template <class T>
void ExtractRows(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& o,
                 std::span<double> col_px, std::span<float> confidence) {
  const int n = diff.cols;
  for (int r = 0; r < diff.rows; ++r) {
    const T* row = diff.ptr<T>(r);
    // The maximum (first one on ties).
    const int peak = ArgMax(row, n);
    const T best = row[peak];
    if (!(best > 0)) {
      col_px[r] = kNaN;
      confidence[r] = 0.0f;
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
    }
    confidence[r] = conf;
    col_px[r] =
        (o.reject_weak_rows && conf < o.weak_row_confidence) ? kNaN : col_offset + peak + offset;
  }
}

}  // namespace

void ExtractStripe(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& options,
                   std::span<double> col_px, std::span<float> confidence) {
  if (diff.type() == CV_16UC1) {
    ExtractRows<std::uint16_t>(diff, col_offset, options, col_px, confidence);
  } else if (diff.type() == CV_32FC1) {
    ExtractRows<float>(diff, col_offset, options, col_px, confidence);
  } else {
    throw std::invalid_argument("stripe extractor: difference image must be CV_16UC1 or CV_32FC1");
  }
}

}  // namespace roughscan::core
