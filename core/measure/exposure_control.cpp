#include "core/measure/exposure_control.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/measure/bgr_avx2.hpp"
#include "core/measure/laser_colour.hpp"

namespace roughscan::core {

namespace {

// The darkening step while more samples clip than allowed (the highlight is then unknown).
constexpr double kSaturatedStep = 0.5;
// Levels below this (DN) are read as this, so a black frame asks for the largest step.
constexpr double kDarkestMeanDn = 0.5;
// More than this fraction of the samples at full scale: the frame is clipped (its median
// is), and its mean is only a lower bound of the level; it asks for the largest darkening
// step, as a black frame asks for the largest brightening one. Above 1/2, so that a mean at
// any target below 1/2 leaves the rule (a mean at the target bounds the clipped fraction).
constexpr double kClippedFrameFraction = 0.5;
// The stripe rules act when the meter found the stripe on at least this fraction of rows.
constexpr double kMinStripeRows = 0.2;
// More stripe rows than this clipped: the stripe's peak is unknown; darken by kSaturatedStep.
constexpr double kMaxSaturatedStripeRows = 0.05;
// The percentile of the stripe rows' peaks the stripe target holds.
constexpr double kStripePeakQuantile = 0.9;
// A clipped peak hides how far the stripe stands above the background: a row whose peak
// is at full scale is a stripe row already at this contrast, when the clipped run around
// the peak is line-like — at least kMinClippedRunPx and at most kMaxClippedRunFraction of
// the row wide (a sunlit patch that clips is wider; a single hot grain narrower).
constexpr double kClippedRowContrast = 2.0;
constexpr int kMinClippedRunPx = 2;
constexpr double kMaxClippedRunFraction = 0.1;

// The q-quantile of `v` (nearest rank); 0 when empty. Reorders `v`.
double Quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// Counts of a row's 8-bit levels, and their nearest-rank q-quantile: the value Quantile
// gives on the same samples, in one pass over the row instead of a selection (MeterStripe
// takes three medians per row: 35 ms of a 1280 x 960 frame with nth_element).
using LevelCounts = std::array<int, 256>;

// Counts the whole levels 0..255 of `v` into `counts`, in four interleaved tables so that
// a run of one level does not serialise on one counter.
void CountLevels(const std::vector<double>& v, std::array<LevelCounts, 4>& parts,
                 LevelCounts& counts) {
  for (LevelCounts& part : parts) part.fill(0);
  const std::size_t n = v.size(), n4 = n - n % 4;
  for (std::size_t i = 0; i < n4; i += 4) {
    ++parts[0][static_cast<std::size_t>(v[i])];
    ++parts[1][static_cast<std::size_t>(v[i + 1])];
    ++parts[2][static_cast<std::size_t>(v[i + 2])];
    ++parts[3][static_cast<std::size_t>(v[i + 3])];
  }
  for (std::size_t i = n4; i < n; ++i) ++parts[0][static_cast<std::size_t>(v[i])];
  for (std::size_t l = 0; l < 256; ++l)
    counts[l] = parts[0][l] + parts[1][l] + parts[2][l] + parts[3][l];
}

int LevelQuantile(const LevelCounts& counts, int n, double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(n - 1) + 0.5);
  std::ptrdiff_t seen = 0;
  for (int level = 0; level < 256; ++level) {
    seen += counts[static_cast<std::size_t>(level)];
    if (seen > k) return level;
  }
  return 255;
}

// Whether the row's peak at `at` is clipped (full scale) in a line-like run: the run of
// full-scale samples around it spans kMinClippedRunPx .. kMaxClippedRunFraction of the row.
bool ClippedLine(const std::vector<double>& value, std::size_t at) {
  if (value[at] < 255.0) return false;
  std::size_t lo = at, hi = at;
  while (lo > 0 && value[lo - 1] >= 255.0) --lo;
  while (hi + 1 < value.size() && value[hi + 1] >= 255.0) ++hi;
  const double run = static_cast<double>(hi - lo + 1);
  return run >= kMinClippedRunPx &&
         run <= kMaxClippedRunFraction * static_cast<double>(value.size());
}

std::string Number(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

// The reference code: the definitions, one pixel at a time (MeterKernel::kReference).
void MeterStripeReference(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                          ExposureMeasurement& m) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols < 3) return;
  std::vector<double> value(static_cast<std::size_t>(bgr.cols)), colour;
  std::vector<double> peaks, widths, backgrounds, contrasts;
  LevelCounts value_counts{}, located_counts{}, deviation_counts{};
  std::array<LevelCounts, 4> parts{};
  // The metered channels (R, G, B) as masks of a pixel's bytes: 0 leaves a channel out.
  const std::array<int, 3> mask = {metered_rgb[0] ? 0xff : 0, metered_rgb[1] ? 0xff : 0,
                                   metered_rgb[2] ? 0xff : 0};
  int saturated_rows = 0;
  // With red and another channel metered, the stripe is located by the laser's colour
  // (core/measure/laser_colour.hpp: sunlit texture can outshine it); else by brightness.
  const bool by_colour = LaserColourMetered(metered_rgb);
  for (int r = 0; r < bgr.rows; ++r) {
    // The row's values: each pixel's brightest metered channel (DN).
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b& px = row[col];
      const int v = std::max({px[2] & mask[0], px[1] & mask[1], px[0] & mask[2]});
      value[static_cast<std::size_t>(col)] = v;
    }
    if (by_colour) LaserColourRow(row, bgr.cols, metered_rgb, colour);
    const std::vector<double>& located = by_colour ? colour : value;
    // Contrast of the located signal's peak: (peak - median) / spread, spread = 1.4826 *
    // median |s - median| + 1 DN (a flat row); the background is the brightness median.
    // Both signals are whole levels 0..255, so the medians come from their counts.
    const int n = bgr.cols;
    CountLevels(value, parts, value_counts);
    if (by_colour) CountLevels(located, parts, located_counts);
    const LevelCounts& counts = by_colour ? located_counts : value_counts;
    const int located_median = LevelQuantile(counts, n, 0.5);
    deviation_counts.fill(0);
    for (int level = 0; level < 256; ++level)
      deviation_counts[static_cast<std::size_t>(std::abs(level - located_median))] +=
          counts[static_cast<std::size_t>(level)];
    const double spread = 1.4826 * LevelQuantile(deviation_counts, n, 0.5) + 1.0;
    const auto at = std::max_element(located.begin(), located.end()) - located.begin();
    const double contrast = (located[static_cast<std::size_t>(at)] - located_median) / spread;
    const double peak = value[static_cast<std::size_t>(at)];
    const double median = by_colour ? LevelQuantile(value_counts, n, 0.5) : located_median;
    contrasts.push_back(contrast);
    if (by_colour && !LaserRed(row[at], metered_rgb)) continue;
    if (contrast < kStripeRowContrast &&
        !(contrast >= kClippedRowContrast && ClippedLine(value, static_cast<std::size_t>(at))))
      continue;
    // A stripe row: its peak, background and width at half height above the background.
    const double half = 0.5 * (peak + median);
    std::ptrdiff_t lo = at, hi = at;
    while (lo > 0 && value[static_cast<std::size_t>(lo - 1)] > half) --lo;
    while (hi + 1 < bgr.cols && value[static_cast<std::size_t>(hi + 1)] > half) ++hi;
    peaks.push_back(peak / 255.0);
    backgrounds.push_back(median / 255.0);
    widths.push_back(static_cast<double>(hi - lo + 1));
    if (peak >= 255.0) ++saturated_rows;
  }
  const double rows = std::max(bgr.rows, 1);
  m.stripe_rows = static_cast<double>(peaks.size()) / rows;
  m.stripe_saturated_rows =
      peaks.empty() ? 0.0 : static_cast<double>(saturated_rows) / static_cast<double>(peaks.size());
  m.stripe_peak_level = Quantile(peaks, kStripePeakQuantile);
  m.stripe_width_px = Quantile(widths, 0.5);
  m.background_level = Quantile(backgrounds, 0.5);
  m.stripe_contrast = Quantile(contrasts, 0.5);
}

// Every level of every metered sample counted.
LevelHistogram CountAllLevels(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb) {
  LevelHistogram h;
  // Every pixel; BGR order in memory, so channel c (R, G, B) is at byte 2 - c. Each
  // metered channel counts into a table of its own (no store-to-load chain between them);
  // the levels are whole, so the sum of count x level is LevelHistogram::Add's exact sum.
  std::array<std::array<std::uint32_t, 256>, 3> counts{};
  for (int r = 0; r < bgr.rows; ++r) {
    const unsigned char* row = bgr.ptr<unsigned char>(r);
    for (int c = 0; c < 3; ++c) {
      if (!metered_rgb[c]) continue;
      std::array<std::uint32_t, 256>& table = counts[static_cast<std::size_t>(c)];
      const unsigned char* p = row + (2 - c);
      for (int col = 0; col < bgr.cols; ++col) ++table[p[3 * col]];
    }
  }
  for (int level = 0; level < 256; ++level) {
    const auto l = static_cast<std::size_t>(level);
    const std::uint64_t n = std::uint64_t{counts[0][l]} + counts[1][l] + counts[2][l];
    h.count[l] = n;
    h.total += n;
    h.sum += static_cast<double>(n) * level;
  }
  return h;
}

// MeterFrame by the definitions: every level counted, MeterStripeReference.
ExposureMeasurement MeterFrameReference(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                                        double highlight_fraction) {
  ExposureMeasurement m = MeasureLevels(CountAllLevels(bgr, metered_rgb), highlight_fraction);
  MeterStripeReference(bgr, metered_rgb, m);
  return m;
}

}  // namespace

void ExposureControlConfig::Validate() const {
  if (max_exposure_s > 0 && min_exposure_s > max_exposure_s)
    throw ConfigError("min_exposure_s", "must be <= max_exposure_s (" + Number(max_exposure_s) +
                                            "), got " + Number(min_exposure_s));
  if (min_gain > max_gain)
    throw ConfigError("min_gain",
                      "must be <= max_gain (" + Number(max_gain) + "), got " + Number(min_gain));
}

ExposureMeasurement MeasureLevels(const LevelHistogram& h, double highlight_fraction) {
  ExposureMeasurement m;
  if (h.total == 0) return m;
  const double n = static_cast<double>(h.total);
  m.mean_level = h.sum / (255.0 * n);
  m.saturated_fraction = static_cast<double>(h.count[255]) / n;
  // Highlight: walk down from full scale until more than the allowed fraction is above.
  const double allowed = highlight_fraction * n;
  std::uint64_t above = 0;
  int level = 255;
  for (; level > 0; --level) {
    if (static_cast<double>(above + h.count[level]) > allowed) break;
    above += h.count[level];
  }
  m.highlight_level = level / 255.0;
  return m;
}

namespace {

#if ROUGHSCAN_BGR_AVX2
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

// The row buffers of the fused meter: the pixels' brightest metered channel (value) and the
// laser's colour signal (colour, with red and another channel metered), as bytes, padded to
// whole 32-byte vectors with 255 (never counted by CountAtMostAvx2 below: its level is at
// most 254 in a bisection over 0..255).
struct MeterRow {
  std::vector<std::uint8_t> value, colour, deviation;
  int cols = 0, padded = 0;
};

// The frame's level statistics gathered in the same pass: the exact sum of the metered
// samples, and the count of each level >= `threshold` (a lower bound of the highlight level
// chosen beforehand, checked afterwards: MeterFrameAvx2).
struct FrameLevels {
  int threshold = 0;
  std::uint64_t sum = 0;
  std::array<std::uint64_t, 256> count{};
};

// Horizontal sum of the four 64-bit lanes.
__attribute__((target("avx2"), always_inline)) inline std::uint64_t SumLanes64(__m256i v) {
  const __m128i s = _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  return static_cast<std::uint64_t>(_mm_cvtsi128_si64(s)) +
         static_cast<std::uint64_t>(_mm_extract_epi64(s, 1));
}

// One row of a BGR frame: its value and colour bytes (MeterRow) from 32-pixel vectors, and
// with `frame` the metered samples' sum and the levels of those >= frame->threshold. The
// same bytes as the reference's per-pixel code: value = max over metered channels (an
// unmetered channel is masked to 0), colour = max(0, R - max(other metered)). Returns the
// row's brightest located signal (colour or value).
__attribute__((target("avx2"))) int MeterRowAvx2(const std::uint8_t* px, int cols,
                                                 const std::array<bool, 3>& metered_rgb,
                                                 bool by_colour, MeterRow& row,
                                                 FrameLevels* frame) {
  using detail::PickBgrChannel;
  __m256i mask[3][3];  // [R, G, B] shuffle masks
  for (int c = 0; c < 3; ++c) detail::BgrChannelMasks(2 - c, mask[c]);
  const __m256i zero = _mm256_setzero_si256();
  const __m256i keep[3] = {metered_rgb[0] ? _mm256_set1_epi8(-1) : zero,
                           metered_rgb[1] ? _mm256_set1_epi8(-1) : zero,
                           metered_rgb[2] ? _mm256_set1_epi8(-1) : zero};
  const __m256i threshold = _mm256_set1_epi8(static_cast<char>(frame ? frame->threshold : 0));
  __m256i sums = zero, located_max = zero;
  std::uint8_t* value = row.value.data();
  std::uint8_t* colour = row.colour.data();
  int c = 0;
  for (; c + 32 <= cols; c += 32) {
    __m256i in[3];
    detail::LoadBgr32(px + 3 * c, in);
    __m256i ch[3];
    for (int k = 0; k < 3; ++k) ch[k] = _mm256_and_si256(PickBgrChannel(in, mask[k]), keep[k]);
    const __m256i other = _mm256_max_epu8(ch[1], ch[2]);
    const __m256i v = _mm256_max_epu8(ch[0], other);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(value + c), v);
    __m256i located = v;
    if (by_colour) {
      located = _mm256_subs_epu8(ch[0], other);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(colour + c), located);
    }
    located_max = _mm256_max_epu8(located_max, located);
    if (frame) {
      // Levels of the metered channels: their sum, and each sample >= the threshold counted
      // by level (a few per cent of the samples: the bits of a compare mask).
      for (int k = 0; k < 3; ++k) {
        if (!metered_rgb[k]) continue;
        sums = _mm256_add_epi64(sums, _mm256_sad_epu8(ch[k], zero));
        const __m256i high = _mm256_cmpeq_epi8(_mm256_max_epu8(ch[k], threshold), ch[k]);
        auto bits = static_cast<std::uint32_t>(_mm256_movemask_epi8(high));
        if (bits == 0) continue;
        alignas(32) std::uint8_t level[32];
        _mm256_store_si256(reinterpret_cast<__m256i*>(level), ch[k]);
        for (; bits != 0; bits &= bits - 1) ++frame->count[level[__builtin_ctz(bits)]];
      }
    }
  }
  // The brightest located byte of the vectors, then the row's last pixels one by one.
  __m128i m =
      _mm_max_epu8(_mm256_castsi256_si128(located_max), _mm256_extracti128_si256(located_max, 1));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 8));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 4));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 2));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 1));
  int peak = _mm_cvtsi128_si32(m) & 255;
  if (frame) frame->sum += SumLanes64(sums);
  for (; c < cols; ++c) {
    const std::uint8_t* p = px + 3 * c;
    const int rgb[3] = {metered_rgb[0] ? p[2] : 0, metered_rgb[1] ? p[1] : 0,
                        metered_rgb[2] ? p[0] : 0};
    const int other = std::max(rgb[1], rgb[2]);
    value[c] = static_cast<std::uint8_t>(std::max(rgb[0], other));
    const int located = by_colour ? std::max(0, rgb[0] - other) : value[c];
    if (by_colour) colour[c] = static_cast<std::uint8_t>(located);
    peak = std::max(peak, located);
    if (frame)
      for (int k = 0; k < 3; ++k) {
        if (!metered_rgb[k]) continue;
        frame->sum += static_cast<std::uint64_t>(rgb[k]);
        if (rgb[k] >= frame->threshold) ++frame->count[static_cast<std::size_t>(rgb[k])];
      }
  }
  for (int pad = cols; pad < row.padded; ++pad) value[pad] = colour[pad] = 255;
  return peak;
}

// How many of the `padded` bytes at p (a multiple of 32) are <= level (<= 254).
__attribute__((target("avx2"))) int CountAtMostAvx2(const std::uint8_t* p, int padded, int level) {
  const __m256i l = _mm256_set1_epi8(static_cast<char>(level)), zero = _mm256_setzero_si256();
  __m256i lanes = zero, total = zero;
  int blocks = 0;
  for (int i = 0; i < padded; i += 32) {
    const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i));
    // x <= level: max(x, level) == level; the all-ones mask is -1, so subtracting counts.
    lanes = _mm256_sub_epi8(lanes, _mm256_cmpeq_epi8(_mm256_max_epu8(x, l), l));
    if (++blocks == 255) {  // a byte lane holds 255 counts
      total = _mm256_add_epi64(total, _mm256_sad_epu8(lanes, zero));
      lanes = zero;
      blocks = 0;
    }
  }
  total = _mm256_add_epi64(total, _mm256_sad_epu8(lanes, zero));
  return static_cast<int>(SumLanes64(total));
}

// LevelQuantile of the `n` bytes at p (padded as MeterRow), without their counts: the
// smallest level L with more than k = round(q (n - 1)) bytes <= L, by bisection on L.
__attribute__((target("avx2"))) int ByteQuantileAvx2(const std::uint8_t* p, int padded, int n,
                                                     double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(n - 1) + 0.5);
  int lo = 0, hi = 255;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (CountAtMostAvx2(p, padded, mid) > k)
      hi = mid;
    else
      lo = mid + 1;
  }
  return lo;
}

// |x - centre| of the row's located bytes (the pads stay 255).
__attribute__((target("avx2"))) void AbsoluteDeviationsAvx2(const std::uint8_t* p, int cols,
                                                            int padded, int centre,
                                                            std::uint8_t* out) {
  const __m256i m = _mm256_set1_epi8(static_cast<char>(centre));
  for (int i = 0; i < padded; i += 32) {
    const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i),
                        _mm256_or_si256(_mm256_subs_epu8(x, m), _mm256_subs_epu8(m, x)));
  }
  for (int i = cols; i < padded; ++i) out[i] = 255;
}

// The first index of `level` among the first `cols` bytes at p (it is there).
__attribute__((target("avx2"))) int FirstIndexAvx2(const std::uint8_t* p, int cols, int level) {
  const __m256i l = _mm256_set1_epi8(static_cast<char>(level));
  int i = 0;
  for (; i + 32 <= cols; i += 32) {
    const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i));
    const auto bits = static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(x, l)));
    if (bits != 0) return i + __builtin_ctz(bits);
  }
  for (; i < cols; ++i)
    if (p[i] == level) return i;
  return cols - 1;  // not reached
}

#pragma GCC diagnostic pop

// The stripe's per-row rules of MeterStripeReference, on the byte rows of MeterRowAvx2
// (the same quantities, so the same measurement bit for bit; the test compares them).
struct StripeRows {
  std::vector<double> peaks, widths, backgrounds, contrasts;
  int saturated_rows = 0;
};

void MeterStripeRowAvx2(const cv::Vec3b* row, const std::array<bool, 3>& metered_rgb,
                        bool by_colour, MeterRow& buf, int located_peak, StripeRows& out) {
  const int n = buf.cols;
  const std::uint8_t* value = buf.value.data();
  const std::uint8_t* located = by_colour ? buf.colour.data() : value;
  // Contrast of the located signal's peak: (peak - median) / spread, spread = 1.4826 *
  // median |s - median| + 1 DN; the background is the brightness median.
  const int located_median = ByteQuantileAvx2(located, buf.padded, n, 0.5);
  AbsoluteDeviationsAvx2(located, n, buf.padded, located_median, buf.deviation.data());
  const double spread = 1.4826 * ByteQuantileAvx2(buf.deviation.data(), buf.padded, n, 0.5) + 1.0;
  const int at = FirstIndexAvx2(located, n, located_peak);
  const double contrast = (located_peak - located_median) / spread;
  const double peak = value[at];
  const double median = by_colour ? ByteQuantileAvx2(value, buf.padded, n, 0.5) : located_median;
  out.contrasts.push_back(contrast);
  if (by_colour && !LaserRed(row[at], metered_rgb)) return;
  // ClippedLine on the bytes: the full-scale run around the peak is line-like.
  const auto clipped_line = [&] {
    if (value[at] < 255) return false;
    int lo = at, hi = at;
    while (lo > 0 && value[lo - 1] == 255) --lo;
    while (hi + 1 < n && value[hi + 1] == 255) ++hi;
    const double run = static_cast<double>(hi - lo + 1);
    return run >= kMinClippedRunPx && run <= kMaxClippedRunFraction * static_cast<double>(n);
  };
  if (contrast < kStripeRowContrast && !(contrast >= kClippedRowContrast && clipped_line())) return;
  // A stripe row: its peak, background and width at half height above the background.
  const double half = 0.5 * (peak + median);
  int lo = at, hi = at;
  while (lo > 0 && value[lo - 1] > half) --lo;
  while (hi + 1 < n && value[hi + 1] > half) ++hi;
  out.peaks.push_back(peak / 255.0);
  out.backgrounds.push_back(median / 255.0);
  out.widths.push_back(static_cast<double>(hi - lo + 1));
  if (peak >= 255.0) ++out.saturated_rows;
}

// The stripe fields from the rows' results (MeterStripeReference's last lines).
void FinishStripe(StripeRows& s, int rows, ExposureMeasurement& m) {
  const double r = std::max(rows, 1);
  m.stripe_rows = static_cast<double>(s.peaks.size()) / r;
  m.stripe_saturated_rows =
      s.peaks.empty() ? 0.0
                      : static_cast<double>(s.saturated_rows) / static_cast<double>(s.peaks.size());
  m.stripe_peak_level = Quantile(s.peaks, kStripePeakQuantile);
  m.stripe_width_px = Quantile(s.widths, 0.5);
  m.background_level = Quantile(s.backgrounds, 0.5);
  m.stripe_contrast = Quantile(s.contrasts, 0.5);
}

// The fused meter: one pass over the frame gives the stripe's rows and, with `levels`, the
// frame's level statistics (MeterFrameAvx2).
void MeterRowsAvx2(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                   ExposureMeasurement& m, FrameLevels* levels) {
  MeterRow buf;
  buf.cols = bgr.cols;
  buf.padded = (bgr.cols + 31) / 32 * 32;
  buf.value.assign(static_cast<std::size_t>(buf.padded), 255);
  buf.colour.assign(static_cast<std::size_t>(buf.padded), 255);
  buf.deviation.assign(static_cast<std::size_t>(buf.padded), 255);
  StripeRows out;
  out.contrasts.reserve(static_cast<std::size_t>(bgr.rows));
  const bool by_colour = LaserColourMetered(metered_rgb);
  for (int r = 0; r < bgr.rows; ++r) {
    const int peak =
        MeterRowAvx2(bgr.ptr<std::uint8_t>(r), bgr.cols, metered_rgb, by_colour, buf, levels);
    MeterStripeRowAvx2(bgr.ptr<cv::Vec3b>(r), metered_rgb, by_colour, buf, peak, out);
  }
  FinishStripe(out, bgr.rows, m);
}

// The highlight walk (MeasureLevels) needs the counts of the levels it visits only: from
// full scale down to the first level where more than the allowed samples lie at or above.
// A threshold T with more than that above it bounds the walk, so only samples >= T are
// counted by level (the rest only summed). T comes from every kSubsampleRows-th row, with a
// margin (twice the allowed share, plus kSubsampleMargin samples), and is checked on the
// whole frame; where it fails the frame is counted in full (the reference's loop). Where
// more than kMaxCountedShare of the subsample lies above T (a flat or clipped frame) the
// threshold saves nothing, and the frame is counted in full directly.
constexpr int kSubsampleRows = 16;
constexpr double kSubsampleMargin = 16.0;
constexpr double kMaxCountedShare = 0.25;

int HighlightThreshold(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                       double highlight_fraction) {
  std::array<std::uint32_t, 256> counts{};
  std::uint64_t samples = 0;
  for (int r = kSubsampleRows / 2; r < bgr.rows; r += kSubsampleRows) {
    const unsigned char* row = bgr.ptr<unsigned char>(r);
    for (int c = 0; c < 3; ++c) {
      if (!metered_rgb[c]) continue;
      const unsigned char* p = row + (2 - c);
      for (int col = 0; col < bgr.cols; ++col) ++counts[p[3 * col]];
      samples += static_cast<std::uint64_t>(bgr.cols);
    }
  }
  if (samples == 0) return 0;
  const double wanted = 2.0 * highlight_fraction * static_cast<double>(samples) + kSubsampleMargin;
  std::uint64_t above = 0;
  for (int level = 255; level > 0; --level) {
    above += counts[static_cast<std::size_t>(level)];
    if (static_cast<double>(above) >= wanted)
      return static_cast<double>(above) <= kMaxCountedShare * static_cast<double>(samples) ? level
                                                                                           : 0;
  }
  return 0;
}

ExposureMeasurement MeterFrameAvx2(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                                   double highlight_fraction) {
  if (bgr.cols < 3) return MeterFrameReference(bgr, metered_rgb, highlight_fraction);
  const int threshold = HighlightThreshold(bgr, metered_rgb, highlight_fraction);
  FrameLevels levels;
  levels.threshold = threshold;
  ExposureMeasurement stripe;
  MeterRowsAvx2(bgr, metered_rgb, stripe, threshold > 0 ? &levels : nullptr);
  // The check: more than the allowed samples at or above T, so the walk stops at T or above;
  // else (or without a threshold) every level is counted.
  LevelHistogram h;
  h.total = static_cast<std::uint64_t>(metered_rgb[0] + metered_rgb[1] + metered_rgb[2]) *
            static_cast<std::uint64_t>(bgr.total());
  std::uint64_t above = 0;
  for (int level = threshold; level < 256; ++level) above += levels.count[level];
  if (threshold > 0 &&
      static_cast<double>(above) > highlight_fraction * static_cast<double>(h.total)) {
    h.count = levels.count;
    h.sum = static_cast<double>(levels.sum);  // exact: an integer below 2^53
  } else {
    h = CountAllLevels(bgr, metered_rgb);
  }
  ExposureMeasurement m = MeasureLevels(h, highlight_fraction);
  m.stripe_rows = stripe.stripe_rows;
  m.stripe_peak_level = stripe.stripe_peak_level;
  m.stripe_saturated_rows = stripe.stripe_saturated_rows;
  m.stripe_width_px = stripe.stripe_width_px;
  m.background_level = stripe.background_level;
  m.stripe_contrast = stripe.stripe_contrast;
  return m;
}
#endif

bool UseAvx2(MeterKernel kernel) {
#if ROUGHSCAN_BGR_AVX2
  return kernel == MeterKernel::kBest && __builtin_cpu_supports("avx2");
#else
  (void)kernel;
  return false;
#endif
}

}  // namespace

ExposureMeasurement MeterFrame(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                               double highlight_fraction, MeterKernel kernel) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return {};
#if ROUGHSCAN_BGR_AVX2
  if (UseAvx2(kernel)) return MeterFrameAvx2(bgr, metered_rgb, highlight_fraction);
#endif
  return MeterFrameReference(bgr, metered_rgb, highlight_fraction);
}

void MeterStripe(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb, ExposureMeasurement& m,
                 MeterKernel kernel) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols < 3) return;
#if ROUGHSCAN_BGR_AVX2
  if (UseAvx2(kernel)) {
    MeterRowsAvx2(bgr, metered_rgb, m, nullptr);
    return;
  }
#endif
  MeterStripeReference(bgr, metered_rgb, m);
}

std::array<bool, 3> ImageChannels(const cv::Mat& bgr, double dark_fraction) {
  std::array<bool, 3> metered{true, true, true};
  if (bgr.empty() || bgr.type() != CV_8UC3) return metered;
  const cv::Scalar mean = cv::mean(bgr);  // B, G, R
  const double strongest = std::max({mean[0], mean[1], mean[2]});
  if (strongest <= 0) return metered;
  for (int c = 0; c < 3; ++c) metered[c] = mean[2 - c] >= dark_fraction * strongest;
  return metered;
}

ExposureController::ExposureController(const ExposureControlConfig& config, double frame_period_s,
                                       bool laser_power_settable)
    : config_(config),
      max_exposure_s_(config.max_exposure_s > 0 ? std::min(config.max_exposure_s, frame_period_s)
                                                : frame_period_s),
      laser_power_settable_(laser_power_settable) {
  max_exposure_s_ = std::max(max_exposure_s_, config_.min_exposure_s);
}

ExposureSetting ExposureController::Split(double total) const {
  // Shutter first (gain adds noise), then gain.
  ExposureSetting s;
  s.exposure_s = std::clamp(total / config_.min_gain, config_.min_exposure_s, max_exposure_s_);
  s.gain = std::clamp(total / s.exposure_s, config_.min_gain, config_.max_gain);
  return s;
}

ExposureSetting ExposureController::Limit(const ExposureSetting& setting) const {
  ExposureSetting s = Split(setting.exposure_s * setting.gain);
  s.laser_power =
      laser_power_settable_ ? std::clamp(setting.laser_power, config_.min_laser_power, 1.0) : 1.0;
  return s;
}

bool ExposureController::StripeActive(const ExposureMeasurement& m) const {
  return config_.stripe_control && m.laser_on && m.stripe_rows >= kMinStripeRows;
}

double ExposureController::StripeBound(const ExposureMeasurement& m, double r_dark,
                                       bool& floored) const {
  floored = false;
  if (!StripeActive(m)) return r_dark;
  // Towards the stripe target, outside a deadband around it (the peak then holds); halving
  // while too many stripe rows clip (their peak is unknown).
  double r = 1.0;
  const double peak = std::max(m.stripe_peak_level, kDarkestMeanDn / 255.0);
  if (m.stripe_saturated_rows > kMaxSaturatedStripeRows)
    r = kSaturatedStep;
  else if (std::abs(peak / config_.stripe_target - 1.0) >= config_.deadband)
    r = std::pow(std::clamp(config_.stripe_target / peak, 1.0 / config_.max_step, config_.max_step),
                 config_.damping);
  r = std::min(r, r_dark);
  // The floor: the stripe and the highlight rules may darken the background (the stripe
  // rows' median, which the stripe itself does not lift) down to min_background, no
  // further.
  const double r_floor =
      config_.min_background / std::max(m.background_level, kDarkestMeanDn / 255.0);
  if (r < r_floor) {
    floored = true;
    r = std::max(r_floor, std::min(r, 1.0));
  }
  return r;
}

double ExposureController::NextLaserPower(const ExposureMeasurement& m, double power, double r,
                                          bool floored) const {
  if (!laser_power_settable_ || !config_.stripe_control || !m.laser_on) return power;
  // Laser-on frame without a stripe: back towards full power.
  double q = 1.0;
  if (!StripeActive(m)) {
    q = std::pow(config_.max_step, config_.damping);
  } else if (m.stripe_saturated_rows > kMaxSaturatedStripeRows) {
    // The stripe clips: dim it when the background cannot go darker.
    q = floored ? kSaturatedStep : 1.0;
  } else {
    // The power that puts the peak at the target after the exposure step r: the peak is
    // the background plus the laser's part, which scales with both:
    //   peak' = r * (background + q * (peak - background)) = stripe_target.
    const double bg = m.background_level * r;
    const double laser = std::max(m.stripe_peak_level - m.background_level, 1.0 / 255.0) * r;
    const double wanted =
        std::clamp((config_.stripe_target - bg) / laser, 1.0 / config_.max_step, config_.max_step);
    const double peak_after = bg + laser;
    // Dimmer only at the floor; brighter only while below full power and below the band.
    if (floored && wanted < 1.0) q = std::pow(wanted, config_.damping);
    if (!floored && power < 1.0 && peak_after < config_.stripe_target * (1.0 - config_.deadband))
      q = std::pow(std::max(wanted, 1.0), config_.damping);
  }
  if (std::abs(std::log(q)) < std::log1p(0.25 * config_.deadband)) return power;
  return std::clamp(power * q, config_.min_laser_power, 1.0);
}

ExposureSetting ExposureController::Update(const ExposureMeasurement& m,
                                           const ExposureSetting& taken_with) {
  if (!config_.enabled) return taken_with;
  // The correction towards the target, damped and bounded.
  const double mean = std::max(m.mean_level, kDarkestMeanDn / 255.0);
  double r_mean = std::pow(
      std::clamp(config_.target / mean, 1.0 / config_.max_step, config_.max_step), config_.damping);
  // A clipped frame (laser on or off: the survey's view after the filter swings out) is
  // darkened by the largest step; its mean would ask for only target / 1 (x0.53 per frame).
  if (m.saturated_fraction > kClippedFrameFraction && m.mean_level > config_.target)
    r_mean = std::pow(1.0 / config_.max_step, config_.damping);
  // The ceiling: the highlight level must stay at or below kHighlightCeiling; while more
  // samples clip than allowed, darken by a fixed step.
  // Laser-off frames have no stripe whose highlights need protecting (ExposureMeasurement).
  const bool saturated = m.laser_on && m.saturated_fraction > config_.max_saturated;
  const double r_high = m.laser_on && m.highlight_level > 0 ? kHighlightCeiling / m.highlight_level
                                                            : config_.max_step;
  // The darkening bound of the highlights and of the stripe (laser-on frames that found
  // it), down to the background floor; a floored bound no longer counts as saturated.
  double r_dark = r_high;
  if (saturated) r_dark = std::min(r_dark, kSaturatedStep);
  bool floored = false;
  const double r_stripe = StripeBound(m, r_dark, floored);
  const bool clipping = saturated && !floored;
  const double r = std::min(r_mean, r_stripe);

  // Hold inside the deadband (when the highlights and the stripe allow it: a stripe at its
  // target holds a mean below its target); once outside, track until the step left is
  // below deadband / 4.
  bool hold = false;
  if (!tracking_) {
    const bool in_band = std::abs(m.mean_level / config_.target - 1.0) < config_.deadband;
    const bool stripe_holds = StripeActive(m) && r_stripe == 1.0 && r_mean >= 1.0;
    hold =
        !clipping && r_stripe >= 1.0 && ((in_band && (r_high >= 1.0 || floored)) || stripe_holds);
    tracking_ = !hold;
  }
  if (!hold && !clipping && std::abs(std::log(r)) < std::log1p(0.25 * config_.deadband)) {
    tracking_ = false;
    hold = true;
  }
  // Scale the total exposure and split it (at a limit the setting stays); the laser power
  // follows the step taken.
  ExposureSetting next = taken_with;
  if (!hold)
    next = Split(std::max(taken_with.exposure_s, config_.min_exposure_s) *
                 std::max(taken_with.gain, config_.min_gain) * r);
  next.laser_power = NextLaserPower(m, taken_with.laser_power, hold ? 1.0 : r, floored);
  return next;
}

}  // namespace roughscan::core
