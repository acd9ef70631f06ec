#include "core/measure/window_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define ROUGHSCAN_ALIGNMENT_AVX2 1
#else
#define ROUGHSCAN_ALIGNMENT_AVX2 0
#endif

namespace roughscan::core {

namespace {

constexpr int kShiftBlock = 16;  // shifts per block (one AVX2 vector of 16-bit lanes)

// The first brightest byte of p[0 .. n), n > 0 (std::max_element's answer, in two passes
// that vectorise: the maximum, then memchr).
int FirstBrightestColumn(const std::uint8_t* p, int n) {
  if (n <= 0) return 0;
  std::uint8_t top = 0;
  for (int i = 0; i < n; ++i) top = std::max(top, p[i]);
  return static_cast<int>(
      static_cast<const std::uint8_t*>(std::memchr(p, top, static_cast<std::size_t>(n))) - p);
}

// Full width at half the top of the line at column `peak` of p[0 .. n), the top measured over
// the row's darkest byte (at least 1 px): the run around the peak above the half level.
int LineWidthPx(const std::uint8_t* p, int n, int peak) {
  std::uint8_t dark = 255;
  for (int i = 0; i < n; ++i) dark = std::min(dark, p[i]);
  const int half = (dark + p[peak] + 1) / 2;
  int left = peak, right = peak;
  while (left > 0 && p[left - 1] >= half) --left;
  while (right + 1 < n && p[right + 1] >= half) ++right;
  return right - left + 1;
}

// 16.16 fixed point, rounded half away from zero (RedDifference's rounding).
inline std::int32_t AlignmentFixed(double v) {
  const double s = v * 65536.0;
  return static_cast<std::int32_t>(s >= 0 ? s + 0.5 : s - 0.5);
}

// The positive difference 128 max(0, R_cur - R_prev) (grey levels in 9.7 fixed point) of
// `cur128` = 128 R_cur against the bilinear previous value of the cell (a0 a1 / b0 b1) with
// 7-bit weights wx, wy in [0, 128):
//   top = 128 a0 + (a1 - a0) wx,  bot likewise,  value = top + round((bot - top) wy / 128),
// every term within 16 bits (|bot - top| <= 32640), so that sixteen shifts fit one vector;
// the rounding is the one of the vector instruction (floor((x 256 wy + 2^14) / 2^15)).
inline std::int32_t AlignmentDiff(std::int32_t cur128, std::int32_t a0, std::int32_t a1,
                                  std::int32_t b0, std::int32_t b1, std::int32_t wx,
                                  std::int32_t wy) {
  const std::int32_t top = (a0 << 7) + (a1 - a0) * wx;
  const std::int32_t bot = (b0 << 7) + (b1 - b0) * wx;
  const std::int32_t value = top + (((bot - top) * (wy << 8) + 16384) >> 15);
  return std::max(0, cur128 - value);
}

// Every shift's difference of one row's sampled pixels, added per shift: pixel i reads the
// cells at prev + offset[i] + k for shift k (k = 0 is -range), and lane k leaves out the
// pixel when its column lies within `guard` of prev_col[k] (the previous stripe, where
// shift k's warp reads it). The reference code; SumShiftedDifferencesAvx2 gives the same
// sums.
void SumShiftedDifferences(const std::uint8_t* prev, std::size_t step, const std::int32_t* offset,
                           const std::int32_t* weight_x, const std::int32_t* weight_y,
                           const std::int32_t* current, const std::int32_t* column, int pixels,
                           const std::int16_t* prev_col, int guard, int lanes, std::uint32_t* sum,
                           std::uint32_t* count) {
  for (int i = 0; i < pixels; ++i) {
    const std::uint8_t* a = prev + offset[i];
    const std::uint8_t* b = a + step;
    for (int k = 0; k < lanes; ++k) {
      if (std::abs(column[i] - prev_col[k]) <= guard) continue;
      sum[k] += static_cast<std::uint32_t>(
          AlignmentDiff(current[i], a[k], a[k + 1], b[k], b[k + 1], weight_x[i], weight_y[i]));
      ++count[k];
    }
  }
}

#if ROUGHSCAN_ALIGNMENT_AVX2
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
// SumShiftedDifferences with AVX2 (checked at run time): sixteen shifts per instruction in
// 16-bit lanes, the same integers (mulhrs is the rounding written in AlignmentDiff; the
// unsigned saturating subtraction is the max(0, .)). Lanes leaving a pixel out are masked.
__attribute__((target("avx2"))) void SumShiftedDifferencesAvx2(
    const std::uint8_t* prev, std::size_t step, const std::int32_t* offset,
    const std::int32_t* weight_x, const std::int32_t* weight_y, const std::int32_t* current,
    const std::int32_t* column, int pixels, const std::int16_t* prev_col, int guard, int lanes,
    std::uint32_t* sum, std::uint32_t* count) {
  const __m256i zero = _mm256_setzero_si256(), g = _mm256_set1_epi16(static_cast<short>(guard));
  const auto load = [](const std::uint8_t* p) __attribute__((target("avx2"))) {
    return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  };
  for (int k0 = 0; k0 < lanes; k0 += kShiftBlock) {
    const __m256i pc = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(prev_col + k0));
    __m256i sum_lo = zero, sum_hi = zero, n = zero;
    for (int i = 0; i < pixels; ++i) {
      const std::uint8_t* a = prev + offset[i] + k0;
      const __m256i a0 = load(a), a1 = load(a + 1), b0 = load(a + step), b1 = load(a + step + 1);
      const __m256i wx = _mm256_set1_epi16(static_cast<short>(weight_x[i]));
      const __m256i wy = _mm256_set1_epi16(static_cast<short>(weight_y[i] << 8));
      const __m256i top = _mm256_add_epi16(_mm256_slli_epi16(a0, 7),
                                           _mm256_mullo_epi16(_mm256_sub_epi16(a1, a0), wx));
      const __m256i bot = _mm256_add_epi16(_mm256_slli_epi16(b0, 7),
                                           _mm256_mullo_epi16(_mm256_sub_epi16(b1, b0), wx));
      const __m256i value =
          _mm256_add_epi16(top, _mm256_mulhrs_epi16(_mm256_sub_epi16(bot, top), wy));
      const __m256i keep = _mm256_cmpgt_epi16(
          _mm256_abs_epi16(_mm256_sub_epi16(_mm256_set1_epi16(static_cast<short>(column[i])), pc)),
          g);
      const __m256i d = _mm256_and_si256(
          _mm256_subs_epu16(_mm256_set1_epi16(static_cast<short>(current[i])), value), keep);
      // Per 128-bit half: unpacklo holds lanes 0-3 (8-11), unpackhi 4-7 (12-15).
      sum_lo = _mm256_add_epi32(sum_lo, _mm256_unpacklo_epi16(d, zero));
      sum_hi = _mm256_add_epi32(sum_hi, _mm256_unpackhi_epi16(d, zero));
      n = _mm256_sub_epi16(n, keep);
    }
    alignas(32) std::uint32_t lo[8], hi[8];
    alignas(32) std::uint16_t kept[16];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lo), sum_lo);
    _mm256_store_si256(reinterpret_cast<__m256i*>(hi), sum_hi);
    _mm256_store_si256(reinterpret_cast<__m256i*>(kept), n);
    for (int j = 0; j < 4; ++j) {
      sum[k0 + j] += lo[j];
      sum[k0 + 4 + j] += hi[j];
      sum[k0 + 8 + j] += lo[4 + j];
      sum[k0 + 12 + j] += hi[4 + j];
    }
    for (int j = 0; j < 16; ++j) count[k0 + j] += kept[j];
  }
}
#pragma GCC diagnostic pop
#endif

}  // namespace

WindowAligner::WindowAligner(const cv::Rect& window, const WindowAlignmentOptions& options)
    : window_(window), options_(options) {
  if (options.range_px < 0 || options.stripe_guard_px < 0)
    throw std::invalid_argument("window alignment: range and stripe guard must be >= 0, got " +
                                std::to_string(options.range_px) + " and " +
                                std::to_string(options.stripe_guard_px));
  if (!(options.stripe_guard_widths >= 0 && options.stripe_guard_widths <= 100))
    throw std::invalid_argument("window alignment: stripe_guard_widths must be in [0, 100], got " +
                                std::to_string(options.stripe_guard_widths));
  if (!(options.min_gain >= 0 && options.min_gain < 1))
    throw std::invalid_argument("window alignment: min_gain must be in [0, 1), got " +
                                std::to_string(options.min_gain));
  if (options.sample_px < 1)
    throw std::invalid_argument("window alignment: sample_px must be >= 1, got " +
                                std::to_string(options.sample_px));
  // Every k-th row and column, k = round(sqrt(area / sample_px)).
  const double area = static_cast<double>(std::max(0, window.width)) * std::max(0, window.height);
  sample_step_ = std::max(1, static_cast<int>(std::lround(std::sqrt(area / options.sample_px))));
  const int shifts = 2 * options.range_px + 1;
  lanes_ = (shifts + kShiftBlock - 1) / kShiftBlock * kShiftBlock;
  const auto lanes = static_cast<std::size_t>(lanes_);
  prev_col_.assign(lanes, 0);
  row_sum_.assign(lanes, 0);
  row_count_.assign(lanes, 0);
  sum_.assign(lanes, 0);
  count_.assign(lanes, 0);
  const auto columns = static_cast<std::size_t>(std::max(0, window.width) / sample_step_ + 1);
  for (auto* v : {&offset_, &weight_x_, &weight_y_, &current_, &column_}) v->assign(columns, 0);
  cost_.assign(static_cast<std::size_t>(shifts), 0.0);
}

void WindowAligner::AddRow(const cv::Mat& current, const cv::Mat& previous,
                           const Eigen::Matrix3d& h, int r) {
  const int range = options_.range_px;
  const int w = previous.cols, hgt = previous.rows;
  const double v = window_.y + r;
  const double u0 = window_.x, u1 = window_.x + window_.width - 1.0;
  const std::uint8_t* cur_row = current.ptr<std::uint8_t>(window_.y + r) + window_.x;
  // The current stripe: the row's brightest pixel; the guard from its width (both stripes
  // are the same laser's line).
  const int stripe = FirstBrightestColumn(cur_row, window_.width);
  int guard = options_.stripe_guard_px;
  if (options_.stripe_guard_widths > 0)
    guard =
        std::max(guard, static_cast<int>(std::lround(options_.stripe_guard_widths *
                                                     LineWidthPx(cur_row, window_.width, stripe))));
  // (16-bit lanes hold the columns: a guard past the window leaves every column out.)
  guard = std::min(guard, window_.width + 1);
  // The previous stripe: the brightest previous pixel, among the columns the shifted warps
  // read, on the row the warp reads at the window's centre column.
  const auto source = [&](double u, double& x, double& y) {
    const double z = h(2, 0) * u + h(2, 1) * v + h(2, 2);
    x = (h(0, 0) * u + h(0, 1) * v + h(0, 2)) / z;
    y = (h(1, 0) * u + h(1, 1) * v + h(1, 2)) / z;
  };
  double x0, y0, x1, y1, xc, yc;
  source(u0, x0, y0);
  source(u1, x1, y1);
  source(0.5 * (u0 + u1), xc, yc);
  const int pr = std::clamp(static_cast<int>(std::lround(yc)), 0, hgt - 1);
  const double lo = std::clamp(std::floor(std::min(x0, x1)) - range - 1, 0.0, w - 1.0);
  const double hi = std::clamp(std::ceil(std::max(x0, x1)) + range + 2, 0.0, w - 1.0);
  const int first = static_cast<int>(lo);
  const double prev_stripe_x = first + FirstBrightestColumn(previous.ptr<std::uint8_t>(pr) + first,
                                                            static_cast<int>(hi) - first + 1);
  // Where shift s's warp reads it, along the window row (the warp is linear along a row over
  // a window; the shift adds s to every source column).
  for (int k = 0; k < lanes_; ++k) {
    const double s = k - range;
    const double at =
        std::abs(x1 - x0) > 1e-9 ? (prev_stripe_x - s - x0) / (x1 - x0) * (u1 - u0) : -1e9;
    // (Clamped to just outside the window: 16 bits, and no sampled column within the guard.)
    prev_col_[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(
        std::clamp(std::round(at), -guard - 1.0, window_.width + guard + 1.0));
  }
  // The sampled pixels outside the current stripe's guard: their sources at shift 0.
  const int step = sample_step_;
  int fast = 0;
  std::fill(row_sum_.begin(), row_sum_.end(), 0u);
  std::fill(row_count_.begin(), row_count_.end(), 0u);
  const std::size_t prev_step = previous.step[0];
  // The homogeneous source (hx, hy, hz) is linear along the row.
  const double c0 = window_.x + step / 2;
  double hx = h(0, 0) * c0 + h(0, 1) * v + h(0, 2), hy = h(1, 0) * c0 + h(1, 1) * v + h(1, 2),
         hz = h(2, 0) * c0 + h(2, 1) * v + h(2, 2);
  const double dhx = step * h(0, 0), dhy = step * h(1, 0), dhz = step * h(2, 0);
  for (int c = step / 2; c < window_.width; c += step, hx += dhx, hy += dhy, hz += dhz) {
    if (std::abs(c - stripe) <= guard) continue;
    const double inv = 1.0 / hz, x = hx * inv, y = hy * inv;
    const std::int32_t fx = AlignmentFixed(x), fy = AlignmentFixed(y);
    const std::int32_t cur128 = static_cast<std::int32_t>(cur_row[c]) << 7;
    const int ix = fx >> 16, iy = fy >> 16;
    // Every lane's cell inside (the cells of shifts -range .. lanes - 1 - range).
    if (x >= 0 && y >= 0 && ix - range >= 0 && ix - range + lanes_ <= w - 1 && iy + 1 <= hgt - 1) {
      const auto i = static_cast<std::size_t>(fast++);
      offset_[i] = static_cast<std::int32_t>(static_cast<std::size_t>(iy) * prev_step) + ix - range;
      weight_x_[i] = (fx >> 9) & 127;
      weight_y_[i] = (fy >> 9) & 127;
      current_[i] = cur128;
      column_[i] = c;
      continue;
    }
    // Near the border, shift by shift: a source off the plane gives 0 (RedDifference).
    for (int k = 0; k < 2 * range + 1; ++k) {
      const int pc = prev_col_[static_cast<std::size_t>(k)];
      if (std::abs(c - pc) <= guard) continue;
      const std::int32_t sx = fx + (k - range) * 65536;
      std::int32_t d = 0;
      if (sx >= 0 && fy >= 0 && sx <= (w - 1) * 65536 && fy <= (hgt - 1) * 65536) {
        const std::int32_t cx = std::min(sx >> 16, w - 2), cy = std::min(fy >> 16, hgt - 2);
        const std::int32_t wx = std::min<std::int32_t>(128, (sx - (cx << 16)) >> 9);
        const std::int32_t wy = std::min<std::int32_t>(128, (fy - (cy << 16)) >> 9);
        const std::uint8_t* a = previous.ptr<std::uint8_t>(cy) + cx;
        const std::uint8_t* b = a + prev_step;
        d = AlignmentDiff(cur128, a[0], a[1], b[0], b[1], wx, wy);
      }
      row_sum_[static_cast<std::size_t>(k)] += static_cast<std::uint32_t>(d);
      ++row_count_[static_cast<std::size_t>(k)];
    }
  }
  // The pixels inside, every shift at once.
  auto* kernel = SumShiftedDifferences;
#if ROUGHSCAN_ALIGNMENT_AVX2
  if (options_.vector_kernel && __builtin_cpu_supports("avx2")) kernel = SumShiftedDifferencesAvx2;
#endif
  kernel(previous.data, prev_step, offset_.data(), weight_x_.data(), weight_y_.data(),
         current_.data(), column_.data(), fast, prev_col_.data(), guard, lanes_, row_sum_.data(),
         row_count_.data());
  for (std::size_t k = 0; k < sum_.size(); ++k) {
    sum_[k] += row_sum_[k];
    count_[k] += row_count_[k];
  }
}

WindowAlignment WindowAligner::Align(const cv::Mat& current, const cv::Mat& previous,
                                     Eigen::Matrix3d& prev_from_cur) {
  WindowAlignment out;
  const int range = options_.range_px;
  // C(s) for every integer shift over the sampled rows, both stripes left out.
  std::fill(sum_.begin(), sum_.end(), 0u);
  std::fill(count_.begin(), count_.end(), 0u);
  for (int r = sample_step_ / 2; r < window_.height; r += sample_step_)
    AddRow(current, previous, prev_from_cur, r);
  for (int k = 0; k < 2 * range + 1; ++k) {
    const auto i = static_cast<std::size_t>(k);
    cost_[i] = count_[i] > 0
                   ? static_cast<double>(sum_[i]) / (128.0 * static_cast<double>(count_[i]))
                   : 0.0;
  }
  const int best =
      static_cast<int>(std::min_element(cost_.begin(), cost_.end()) - cost_.begin()) - range;
  out.cost_zero = cost_[static_cast<std::size_t>(range)];
  out.cost_best = cost_[static_cast<std::size_t>(best + range)];
  if (best == 0 || !(out.cost_best < (1.0 - options_.min_gain) * out.cost_zero)) return out;
  // Sub-pixel: the V fit of C around its minimum (a minimum on the range's edge stays).
  double shift = best;
  if (best > -range && best < range) {
    const double minus = cost_[static_cast<std::size_t>(best - 1 + range)];
    const double plus = cost_[static_cast<std::size_t>(best + 1 + range)];
    const double denom = 2.0 * (std::max(minus, plus) - out.cost_best);
    if (denom > 0) shift += std::clamp((minus - plus) / denom, -0.5, 0.5);
  }
  prev_from_cur.row(0) += shift * prev_from_cur.row(2);
  out.shift_px = shift;
  out.taken = true;
  return out;
}

}  // namespace roughscan::core
