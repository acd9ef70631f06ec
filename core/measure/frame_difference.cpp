#include "core/measure/frame_difference.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <opencv2/core/hal/intrin.hpp>

#include "core/measure/bgr_avx2.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define ROUGHSCAN_DIFFERENCE_AVX2 1
#else
#define ROUGHSCAN_DIFFERENCE_AVX2 0
#endif

namespace roughscan::core {

namespace {

constexpr int kSegment = 8;  // pixels between exact homography evaluations

// Positive part of cur - bilinear(prev at 16.16 fixed point (fx, fy)), scaled by 256.
// Weights are 8-bit: w = (f >> 8) & 255; the bilinear value is in units of 1/65536 grey.
inline std::uint16_t DiffAt(const std::uint8_t* prev, std::size_t step, std::uint8_t cur,
                            std::int32_t fx, std::int32_t fy) {
  const std::uint8_t* a = prev + static_cast<std::size_t>(fy >> 16) * step + (fx >> 16);
  const std::uint8_t* b = a + step;
  const std::int32_t wx = (fx >> 8) & 255, wy = (fy >> 8) & 255;
  const std::int32_t top = (a[0] << 8) + (a[1] - a[0]) * wx;  // grey * 256
  const std::int32_t bot = (b[0] << 8) + (b[1] - b[0]) * wx;
  const std::int32_t value = (top << 8) + (bot - top) * wy;  // grey * 65536
  const std::int32_t d = (static_cast<std::int32_t>(cur) << 16) - value;
  return static_cast<std::uint16_t>(d > 0 ? (d + 128) >> 8 : 0);
}

// DiffAt for a source that may sit exactly on the last row or column (x <= w - 1,
// y <= h - 1): the bilinear cell is clamped inside and its weight may reach 256.
inline std::uint16_t DiffAtEdge(const std::uint8_t* prev, std::size_t step, int w, int h,
                                std::uint8_t cur, std::int32_t fx, std::int32_t fy) {
  const std::int32_t x0 = std::min(fx >> 16, w - 2), y0 = std::min(fy >> 16, h - 2);
  const std::int32_t wx = std::min<std::int32_t>(256, (fx - (x0 << 16)) >> 8);
  const std::int32_t wy = std::min<std::int32_t>(256, (fy - (y0 << 16)) >> 8);
  const std::uint8_t* a = prev + static_cast<std::size_t>(y0) * step + x0;
  const std::uint8_t* b = a + step;
  const std::int32_t top = (a[0] << 8) + (a[1] - a[0]) * wx;
  const std::int32_t bot = (b[0] << 8) + (b[1] - b[0]) * wx;
  const std::int32_t value = (top << 8) + (bot - top) * wy;
  const std::int32_t d = (static_cast<std::int32_t>(cur) << 16) - value;
  return static_cast<std::uint16_t>(d > 0 ? (d + 128) >> 8 : 0);
}

// 16.16 fixed point, rounded (no libm call: std::lround is not inlined on baseline x86-64).
inline std::int32_t ToFixed(double v) {
  const double s = v * 65536.0;
  return static_cast<std::int32_t>(s >= 0 ? s + 0.5 : s - 0.5);
}

}  // namespace

namespace {

// What ExtractPlane writes per pixel.
enum class PlaneOp { kBlue, kGreen, kRed, kRedMinusGreen };

#if ROUGHSCAN_DIFFERENCE_AVX2
// Rows ahead of the one being read that ExtractRowAvx2 prefetches. A frame that has left
// the caches (BM_PipelineFrame cycles four 3.7 MB frames) was read at 15 GB/s row by row,
// latency bound: the red plane of the 893 x 960 region took 0.22 ms CPU where the same
// bytes stream from memory in about 0.08 ms. Two or four rows ahead measured 0.09-0.11 ms
// (load 9-11; one row ahead 0.14 ms); the frame's total did not move measurably with it
// (docs/performance.md, "The per-frame core").
constexpr int kPrefetchRows = 4;

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
// Thirty-two pixels at a time with AVX2 (checked at run time): each 128-bit lane takes
// sixteen pixels (48 bytes in three loads) and picks the wanted bytes with one byte shuffle
// per load — pixel j's channel ch is byte 3 j + ch, found in load floor((3 j + ch) / 16) —
// so the same bytes as the scalar code. Red's brightest value and saturated count are
// gathered on the way (saturated lanes counted per byte lane, summed with psadbw every 255
// blocks and at the row's end). `next` (or null): the row kPrefetchRows on, whose same
// bytes are prefetched. Returns the first column not done.
__attribute__((target("avx2"))) int ExtractRowAvx2(const std::uint8_t* src, std::uint8_t* dst,
                                                   int width, PlaneOp op, bool exposure,
                                                   int& max_red, long long& saturated,
                                                   const std::uint8_t* next = nullptr) {
  using detail::PickBgrChannel;
  __m256i red_mask[3], other_mask[3];
  detail::BgrChannelMasks(2, red_mask);
  detail::BgrChannelMasks(op == PlaneOp::kBlue ? 0 : 1, other_mask);
  const __m256i full = _mm256_set1_epi8(-1), zero = _mm256_setzero_si256();
  __m256i red_max = zero, lane_count = zero;
  long long count = 0;
  const auto flush = [&]() __attribute__((target("avx2"))) {
    const __m256i sums = _mm256_sad_epu8(lane_count, zero);
    count += _mm256_extract_epi64(sums, 0) + _mm256_extract_epi64(sums, 1) +
             _mm256_extract_epi64(sums, 2) + _mm256_extract_epi64(sums, 3);
    lane_count = zero;
  };
  int c = 0, blocks = 0;
  for (; c + 32 <= width; c += 32) {
    // Lane 0: pixels c .. c+15 (bytes 0..47), lane 1: pixels c+16 .. c+31 (bytes 48..95).
    const std::uint8_t* p = src + 3 * c;
    if (next) {
      _mm_prefetch(reinterpret_cast<const char*>(next + 3 * c), _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(next + 3 * c + 64), _MM_HINT_T0);
    }
    __m256i in[3];
    detail::LoadBgr32(p, in);
    const __m256i red = PickBgrChannel(in, red_mask);
    __m256i out = red;
    if (op == PlaneOp::kRedMinusGreen)
      out = _mm256_subs_epu8(red, PickBgrChannel(in, other_mask));
    else if (op != PlaneOp::kRed)
      out = PickBgrChannel(in, other_mask);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + c), out);
    if (exposure) {
      red_max = _mm256_max_epu8(red_max, red);
      lane_count = _mm256_sub_epi8(lane_count, _mm256_cmpeq_epi8(red, full));
      if (++blocks == 255) {
        flush();
        blocks = 0;
      }
    }
  }
  if (exposure) {
    flush();
    // Brightest red: fold the 32 lanes.
    __m128i m = _mm_max_epu8(_mm256_castsi256_si128(red_max), _mm256_extracti128_si256(red_max, 1));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 8));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 4));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 2));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 1));
    max_red = std::max(max_red, _mm_cvtsi128_si32(m) & 255);
    saturated += count;
  }
  return c;
}
#pragma GCC diagnostic pop
#endif

// One plane of a BGR rectangle: `value(b, g, r)` per pixel, on vectors of sixteen and on
// scalars alike (thirty-two at a time first where the processor has AVX2), with the red
// channel's exposure when asked.
template <class VectorOp, class ScalarOp>
void ExtractPlane(const cv::Mat& bgr, const cv::Rect& rect, cv::Mat& plane, RedExposure* exposure,
                  PlaneOp op, VectorOp vector_op, ScalarOp scalar_op) {
  int max_red = 0;
  long long saturated = 0;
#if ROUGHSCAN_DIFFERENCE_AVX2
  const bool wide = __builtin_cpu_supports("avx2");
#endif
  for (int r = rect.y; r < rect.y + rect.height; ++r) {
    const std::uint8_t* src = bgr.ptr<std::uint8_t>(r) + 3 * rect.x;
    std::uint8_t* dst = plane.ptr<std::uint8_t>(r) + rect.x;
    int c = 0;
#if ROUGHSCAN_DIFFERENCE_AVX2
    if (wide)
      c = ExtractRowAvx2(
          src, dst, rect.width, op, exposure != nullptr, max_red, saturated,
          r + kPrefetchRows < rect.y + rect.height ? src + kPrefetchRows * bgr.step[0] : nullptr);
#endif
#if CV_SIMD128
    // Sixteen pixels at a time: split the interleaved B, G, R bytes.
    // Saturated lanes are counted per lane (the all-ones mask is -1) and flushed before a
    // lane count can wrap.
    cv::v_uint8x16 red_max = cv::v_setzero_u8(), lane_count = cv::v_setzero_u8();
    const cv::v_uint8x16 full = cv::v_setall_u8(255);
    const auto flush = [&] {
      cv::v_uint16x8 lo, hi;
      cv::v_expand(lane_count, lo, hi);
      saturated += cv::v_reduce_sum(lo + hi);
      lane_count = cv::v_setzero_u8();
    };
    int blocks = 0;
    for (; c + 16 <= rect.width; c += 16) {
      cv::v_uint8x16 b, g, red;
      cv::v_load_deinterleave(src + 3 * c, b, g, red);
      cv::v_store(dst + c, vector_op(b, g, red));
      if (exposure) {
        red_max = cv::v_max(red_max, red);
        lane_count = cv::v_sub_wrap(lane_count, red == full);
        if (++blocks == 255) {
          flush();
          blocks = 0;
        }
      }
    }
    if (exposure) {
      flush();
      max_red = std::max(max_red, static_cast<int>(cv::v_reduce_max(red_max)));
    }
#endif
    for (; c < rect.width; ++c) {
      const std::uint8_t* p = src + 3 * c;
      dst[c] = scalar_op(p[0], p[1], p[2]);
      max_red = std::max(max_red, static_cast<int>(p[2]));
      saturated += p[2] == 255;
    }
  }
  if (exposure) *exposure = RedExposure{max_red, saturated};
}

}  // namespace

void ExtractChannel(const cv::Mat& bgr, int channel, const cv::Rect& rect, cv::Mat& plane,
                    RedExposure* exposure) {
  const PlaneOp op = channel == 0 ? PlaneOp::kBlue : channel == 1 ? PlaneOp::kGreen : PlaneOp::kRed;
  ExtractPlane(
      bgr, rect, plane, exposure, op,
      [channel](const auto& b, const auto& g, const auto& r) {
        return channel == 0 ? b : channel == 1 ? g : r;
      },
      [channel](std::uint8_t b, std::uint8_t g, std::uint8_t r) {
        return channel == 0 ? b : channel == 1 ? g : r;
      });
}

void ExtractRedMinusGreen(const cv::Mat& bgr, const cv::Rect& rect, cv::Mat& plane,
                          RedExposure* exposure) {
  // Unsigned 8-bit vector subtraction saturates at 0.
  ExtractPlane(
      bgr, rect, plane, exposure, PlaneOp::kRedMinusGreen,
      [](const auto&, const auto& g, const auto& r) { return r - g; },
      [](std::uint8_t, std::uint8_t g, std::uint8_t r) {
        return static_cast<std::uint8_t>(r > g ? r - g : 0);
      });
}

namespace {

#if CV_SIMD128
using cv::v_add_wrap, cv::v_int16x8, cv::v_int32x4, cv::v_load_expand, cv::v_mul_hi, cv::v_mul_wrap,
    cv::v_pack, cv::v_reinterpret_as_s16, cv::v_reinterpret_as_u16, cv::v_select, cv::v_setall_s16,
    cv::v_setall_s32, cv::v_setall_u16, cv::v_setzero_s16, cv::v_shl, cv::v_shr, cv::v_store,
    cv::v_sub_wrap, cv::v_uint16x8;

// Eight pixels of one segment at once (OpenCV universal intrinsics: SSE2 on x86-64, NEON on
// ARM), bit-identical to DiffAt, in 16-bit lanes only. Lane k samples at (fx + k dfx,
// fy + k dfy); its integer source column is xb + k + ox_k and row yb + oy_k with ox_k,
// oy_k in {0, 1} (the homography moves the source by about one pixel per pixel along a
// row, so over eight pixels the offsets change by at most one), so the neighbours come
// from contiguous loads at most one pixel apart, picked per lane. With wrap-around
// arithmetic
//   top = 256 a0 + (a1 - a0) wx,  bot likewise   (true values in [0, 65280]: exact mod 2^16)
// and DiffAt's value = 256 top + D wy, D = bot - top, its output
//   max(0, floor((65536 cur - value + 128) / 256)) = max(0, 256 cur - C),
//   C = floor((value + 127) / 256) = top + floor((D+ wy + 127) / 256) - floor((D- wy + 128) / 256)
// with D+ = max(D, 0), D- = max(-D, 0) (one of them is 0); each floor((P + r) / 256) of
// P = D wy < 2^24 is mulhi(D, 256 wy) + [(P mod 256) + r >= 256]. Returns false, writing
// nothing, when the segment does not have that form or touches the image border (the
// caller then takes the scalar path).
bool DiffSegment(const std::uint8_t* prev, std::size_t step, int w, int h, const std::uint8_t* cur,
                 std::uint16_t* out, std::int32_t fx, std::int32_t fy, std::int32_t dfx,
                 std::int32_t dfy) {
  constexpr int kLast = kSegment - 1;
  const std::int32_t fx_last = fx + kLast * dfx, fy_last = fy + kLast * dfy;
  // floor(fx_k) - k and floor(fy_k) are monotonic in k, so the end lanes bound them; every
  // lane's cell must lie inside (unsigned compares also reject negative positions).
  const int ix0 = fx >> 16, ix1 = fx_last >> 16, iy0 = fy >> 16, iy1 = fy_last >> 16;
  const unsigned last_x = static_cast<unsigned>(w - 2), last_y = static_cast<unsigned>(h - 2);
  if ((static_cast<unsigned>(ix0) > last_x) | (static_cast<unsigned>(ix1) > last_x) |
      (static_cast<unsigned>(iy0) > last_y) | (static_cast<unsigned>(iy1) > last_y))
    return false;
  // Column offsets: floor(fx_last) - kLast - floor(fx_0) in {-1, 0, 1}; rows likewise.
  const int step_x = ix1 - kLast - ix0, step_y = iy1 - iy0;
  if ((static_cast<unsigned>(step_x + 1) > 2u) | (static_cast<unsigned>(step_y + 1) > 2u))
    return false;
  const int xb = ix0 + std::min(step_x, 0), yb = iy0 + std::min(step_y, 0);
  const bool x_span = step_x != 0, y_span = step_y != 0;
  if (x_span && xb + kSegment + 1 > w - 1) return false;
  const std::uint8_t* r0 = prev + static_cast<std::size_t>(yb) * step;
  const v_uint16x8 lane(0, 1, 2, 3, 4, 5, 6, 7);
  // Eight lanes at a time; lane k of the half starting at pixel `first`.
  for (int first = 0; first < kSegment; first += 8) {
    const std::int32_t gx = fx + first * dfx, gy = fy + first * dfy;
    const int base = xb + first;
    // Weights: bits 8..15 of each lane's position, from the low 16 bits (mod 2^16 stepping).
    const auto weights = [&](std::int32_t f, std::int32_t df) {
      const v_uint16x8 low =
          v_add_wrap(v_setall_u16(static_cast<std::uint16_t>(f)),
                     v_mul_wrap(lane, v_setall_u16(static_cast<std::uint16_t>(df))));
      return v_shr<8>(low);
    };
    const v_uint16x8 wx = weights(gx, dfx), wy = weights(gy, dfy);
    // Per-lane offset masks (lanes whose integer position is one above the base).
    const auto offsets = [&](std::int32_t f, std::int32_t df, int origin, bool along) {
      const v_int32x4 k0(0, 1, 2, 3), k1(4, 5, 6, 7), d = v_setall_s32(df);
      const v_int32x4 p0 = v_setall_s32(f) + v_int32x4(0, df, 2 * df, 3 * df);
      const v_int32x4 p1 = p0 + d + d + d + d, o = v_setall_s32(origin);
      const v_int32x4 o0 = v_shr<16>(p0) - (along ? o + k0 : o);
      const v_int32x4 o1 = v_shr<16>(p1) - (along ? o + k1 : o);
      return v_reinterpret_as_u16(v_pack(o0, o1) != v_setzero_s16());
    };
    // The two horizontal neighbours on source row `row` for every lane.
    v_uint16x8 mx;
    if (x_span) mx = offsets(gx, dfx, base, true);
    const auto pair = [&](const std::uint8_t* row, v_uint16x8& left, v_uint16x8& right) {
      left = v_load_expand(row + base);
      right = v_load_expand(row + base + 1);
      if (x_span) {
        const v_uint16x8 far = v_load_expand(row + base + 2);
        left = v_select(mx, right, left);
        right = v_select(mx, far, right);
      }
    };
    v_uint16x8 a0, a1, b0, b1;
    pair(r0, a0, a1);
    pair(r0 + step, b0, b1);
    if (y_span) {
      const v_uint16x8 my = offsets(gy, dfy, yb, false);
      v_uint16x8 c0, c1;
      pair(r0 + 2 * step, c0, c1);
      a0 = v_select(my, b0, a0);
      a1 = v_select(my, b1, a1);
      b0 = v_select(my, c0, b0);
      b1 = v_select(my, c1, b1);
    }
    // Bilinear rows, then C and the saturated difference.
    const v_uint16x8 top = v_add_wrap(v_shl<8>(a0), v_mul_wrap(v_sub_wrap(a1, a0), wx));
    const v_uint16x8 bot = v_add_wrap(v_shl<8>(b0), v_mul_wrap(v_sub_wrap(b1, b0), wx));
    const v_uint16x8 wy256 = v_shl<8>(wy), low_byte = v_setall_u16(255);
    // floor((D wy + r) / 256) for D >= 0, with the carry test (P mod 256) > 255 - r.
    const auto scaled = [&](const v_uint16x8& d, std::int16_t threshold) {
      const v_int16x8 rest = v_reinterpret_as_s16(v_mul_wrap(d, wy) & low_byte);
      const v_uint16x8 carry = v_reinterpret_as_u16(rest > v_setall_s16(threshold));
      return v_sub_wrap(v_mul_hi(d, wy256), carry);  // the mask is all ones: minus -1 adds 1
    };
    const v_uint16x8 d_plus = bot - top, d_minus = top - bot;  // saturating: max(0, .)
    const v_uint16x8 c = v_sub_wrap(v_add_wrap(top, scaled(d_plus, 128)), scaled(d_minus, 127));
    v_store(out + first, v_shl<8>(v_load_expand(cur + first)) - c);  // saturating: max(0, .)
  }
  return true;
}
#endif

#if ROUGHSCAN_DIFFERENCE_AVX2
// The helper lambdas below return 256-bit vectors; they are only called inside the AVX2
// function (and inlined there), never across the baseline ABI, so GCC's note that such a
// return "changes the ABI" does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
// Two consecutive segments (sixteen lanes) in one 256-bit pass, on x86-64 processors with
// AVX2 (checked at run time; the binary itself stays baseline x86-64). The same arithmetic
// as DiffSegment, lane for lane, so the same bits: lanes 0-7 step from segment A's start
// (fa, dfa), lanes 8-15 from segment B's (fb, dfb). B's integer column offset relative to
// lane k is tested over all sixteen lanes at once: each half is monotonic, so the four end
// lanes bound them.
// (Inlined into both its callers, DiffPairsAvx2 and DiffTailAvx2.)
__attribute__((target("avx2"), always_inline)) inline bool DiffTwoSegments(
    const std::uint8_t* prev, std::size_t step, int w, int h, const std::uint8_t* cur,
    std::uint16_t* out, std::int32_t fxa, std::int32_t fya, std::int32_t dfxa, std::int32_t dfya,
    std::int32_t fxb, std::int32_t fyb, std::int32_t dfxb, std::int32_t dfyb) {
  const std::int32_t xa7 = fxa + 7 * dfxa, ya7 = fya + 7 * dfya;
  const std::int32_t xb7 = fxb + 7 * dfxb, yb7 = fyb + 7 * dfyb;
  const int ix[4] = {fxa >> 16, xa7 >> 16, fxb >> 16, xb7 >> 16};
  const int iy[4] = {fya >> 16, ya7 >> 16, fyb >> 16, yb7 >> 16};
  const unsigned last_x = static_cast<unsigned>(w - 2), last_y = static_cast<unsigned>(h - 2);
  bool outside = false;
  for (int i = 0; i < 4; ++i)
    outside |= (static_cast<unsigned>(ix[i]) > last_x) | (static_cast<unsigned>(iy[i]) > last_y);
  if (outside) return false;
  // floor(x_k) - k at the end lanes 0, 7, 8, 15, and the rows.
  const int e[4] = {ix[0], ix[1] - 7, ix[2] - 8, ix[3] - 15};
  const int xb = std::min(std::min(e[0], e[1]), std::min(e[2], e[3]));
  const int x_span = std::max(std::max(e[0], e[1]), std::max(e[2], e[3])) - xb;
  const int yb = std::min(std::min(iy[0], iy[1]), std::min(iy[2], iy[3]));
  const int y_span = std::max(std::max(iy[0], iy[1]), std::max(iy[2], iy[3])) - yb;
  // Up to two columns of drift along a pair (fast motion: the source moves by more than
  // 1/16 px per pixel against the current row); the loads read up to xb + x_span + 16.
  if (x_span > 2 || y_span > 1 || (x_span && xb + 16 + x_span > w - 1)) return false;
  // Lane k of each half; the halves' starts and steps.
  const __m256i k8 = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2, 3, 4, 5, 6, 7);
  // Per-half starts and steps (low 16 bits; lanes 0-7 from A, 8-15 from B).
  const __m256i f16x = _mm256_set_m128i(_mm_set1_epi16(static_cast<short>(fxb)),
                                        _mm_set1_epi16(static_cast<short>(fxa)));
  const __m256i f16y = _mm256_set_m128i(_mm_set1_epi16(static_cast<short>(fyb)),
                                        _mm_set1_epi16(static_cast<short>(fya)));
  const __m256i d16x = _mm256_set_m128i(_mm_set1_epi16(static_cast<short>(dfxb)),
                                        _mm_set1_epi16(static_cast<short>(dfxa)));
  const __m256i d16y = _mm256_set_m128i(_mm_set1_epi16(static_cast<short>(dfyb)),
                                        _mm_set1_epi16(static_cast<short>(dfya)));
  // Weights: bits 8..15 of each lane's position (mod 2^16 stepping).
  const __m256i wx = _mm256_srli_epi16(_mm256_add_epi16(f16x, _mm256_mullo_epi16(k8, d16x)), 8);
  const __m256i wy = _mm256_srli_epi16(_mm256_add_epi16(f16y, _mm256_mullo_epi16(k8, d16y)), 8);
  // Per-lane offsets: full positions in 32-bit lanes, minus the base (and k along a row).
  const auto offsets = [&](std::int32_t fa, std::int32_t da, std::int32_t fb, std::int32_t db,
                           int base, bool along) __attribute__((target("avx2"))) {
    const __m256i k = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256i pa =
        _mm256_add_epi32(_mm256_set1_epi32(fa), _mm256_mullo_epi32(k, _mm256_set1_epi32(da)));
    const __m256i pb =
        _mm256_add_epi32(_mm256_set1_epi32(fb), _mm256_mullo_epi32(k, _mm256_set1_epi32(db)));
    __m256i oa = _mm256_sub_epi32(_mm256_srai_epi32(pa, 16), _mm256_set1_epi32(base));
    __m256i ob = _mm256_sub_epi32(_mm256_srai_epi32(pb, 16), _mm256_set1_epi32(base));
    if (along) {
      oa = _mm256_sub_epi32(oa, k);
      ob = _mm256_sub_epi32(ob, _mm256_add_epi32(k, _mm256_set1_epi32(8)));
    }
    // packs works per 128-bit lane: [a0-3 b0-3 a4-7 b4-7] -> reorder to [a0-7 b0-7].
    return _mm256_permute4x64_epi64(_mm256_packs_epi32(oa, ob), 0xD8);
  };
  const auto load = [](const std::uint8_t* p) __attribute__((target("avx2"))) {
    return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  };
  // Lanes one column on (mx1) and two columns on (mx2) from the base.
  __m256i mx1 = _mm256_setzero_si256(), mx2 = mx1;
  if (x_span) {
    const __m256i ox = offsets(fxa, dfxa, fxb, dfxb, xb, true);
    mx1 = _mm256_cmpgt_epi16(ox, _mm256_setzero_si256());
    mx2 = _mm256_cmpgt_epi16(ox, _mm256_set1_epi16(1));
  }
  const auto pair = [&](const std::uint8_t* row, __m256i& left, __m256i& right)
      __attribute__((target("avx2"))) {
    left = load(row + xb);
    right = load(row + xb + 1);
    if (x_span) {
      const __m256i far = load(row + xb + 2);
      left = _mm256_blendv_epi8(left, right, mx1);
      right = _mm256_blendv_epi8(right, far, mx1);
      if (x_span > 1) {
        left = _mm256_blendv_epi8(left, far, mx2);
        right = _mm256_blendv_epi8(right, load(row + xb + 3), mx2);
      }
    }
  };
  const std::uint8_t* r0 = prev + static_cast<std::size_t>(yb) * step;
  __m256i a0, a1, b0, b1;
  pair(r0, a0, a1);
  pair(r0 + step, b0, b1);
  if (y_span) {
    const __m256i my =
        _mm256_cmpgt_epi16(offsets(fya, dfya, fyb, dfyb, yb, false), _mm256_setzero_si256());
    __m256i c0, c1;
    pair(r0 + 2 * step, c0, c1);
    a0 = _mm256_blendv_epi8(a0, b0, my);
    a1 = _mm256_blendv_epi8(a1, b1, my);
    b0 = _mm256_blendv_epi8(b0, c0, my);
    b1 = _mm256_blendv_epi8(b1, c1, my);
  }
  const __m256i top =
      _mm256_add_epi16(_mm256_slli_epi16(a0, 8), _mm256_mullo_epi16(_mm256_sub_epi16(a1, a0), wx));
  const __m256i bot =
      _mm256_add_epi16(_mm256_slli_epi16(b0, 8), _mm256_mullo_epi16(_mm256_sub_epi16(b1, b0), wx));
  const __m256i wy256 = _mm256_slli_epi16(wy, 8), low_byte = _mm256_set1_epi16(255);
  const auto scaled = [&](__m256i d, short threshold) __attribute__((target("avx2"))) {
    const __m256i rest = _mm256_and_si256(_mm256_mullo_epi16(d, wy), low_byte);
    const __m256i carry = _mm256_cmpgt_epi16(rest, _mm256_set1_epi16(threshold));
    return _mm256_sub_epi16(_mm256_mulhi_epu16(d, wy256), carry);
  };
  const __m256i c =
      _mm256_sub_epi16(_mm256_add_epi16(top, scaled(_mm256_subs_epu16(bot, top), 128)),
                       scaled(_mm256_subs_epu16(top, bot), 127));
  const __m256i now = _mm256_slli_epi16(load(cur), 8);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), _mm256_subs_epu16(now, c));
  return true;
}
#pragma GCC diagnostic pop
#endif

// A row's warp state at the next segment's start: the homogeneous source (px, py, pw) of
// the pixel, its image position (sx, sy) = (px, py) / pw, and that position in 16.16 fixed
// point (fx, fy).
struct RowState {
  double px, py, pw, sx, sy;
  std::int32_t fx, fy;
};

// One segment of a row: first column, length, fixed-point start and per-pixel steps, and
// the exact source positions of its start and of its end (the next segment's start).
struct Segment {
  int c0, len;
  std::int32_t fx, fy, dfx, dfy;
  double sx, sy, sx1, sy1;
};

#if ROUGHSCAN_DIFFERENCE_AVX2
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
constexpr int kChunkPairs = 16;  // segment pairs planned per call (stack arrays)

// ToFixed on four doubles: the same rounding (s +- 0.5 by the sign of s = 65536 v, then
// truncation; cvttpd2dq and the scalar cvttsd2si give the same value, also out of range).
__attribute__((target("avx2"))) inline __m128i ToFixed4(__m256d v) {
  const __m256d s = _mm256_mul_pd(v, _mm256_set1_pd(65536.0)), half = _mm256_set1_pd(0.5);
  const __m256d non_negative = _mm256_cmp_pd(s, _mm256_setzero_pd(), _CMP_GE_OQ);
  return _mm256_cvttpd_epi32(
      _mm256_blendv_pd(_mm256_sub_pd(s, half), _mm256_add_pd(s, half), non_negative));
}

// `pairs` (<= kChunkPairs) consecutive pairs of full segments of one row from column c0,
// by DiffTwoSegments, with the segments' set-up done four at a time: the homogeneous
// ends are the scalar code's running sums (p += 8 dp, added in the same order, so the same
// doubles), then the divisions, the fixed-point conversions and the per-pixel steps
// ((s1 - s0) / 8) run on four segments per instruction. Same bits as the segment-by-segment
// code. A pair the kernel refuses is written to `segs` (two entries) with `refused` set,
// for the caller's per-segment code. Advances `st` past the pairs.
__attribute__((target("avx2"))) void DiffPairsAvx2(RowState& st, double dx, double dy, double dw,
                                                   int c0, int pairs, const std::uint8_t* prev,
                                                   std::size_t step, int w, int h,
                                                   const std::uint8_t* cur, std::uint16_t* out,
                                                   Segment* segs, bool* refused) {
  constexpr int kMax = 2 * kChunkPairs + 4;  // boundaries 0..n, padded to whole vectors
  alignas(32) double bx[kMax], by[kMax], bw[kMax], sx[kMax], sy[kMax];
  alignas(32) std::int32_t fx[kMax], fy[kMax], dfx[kMax], dfy[kMax];
  const int n = 2 * pairs;
  // Boundary b = 0 is the state; b = 1..n the segments' ends, summed as the scalar code does.
  const double dx8 = dx * kSegment, dy8 = dy * kSegment, dw8 = dw * kSegment;
  double x = st.px, y = st.py, z = st.pw;
  for (int b = 1; b <= n; ++b) {
    x += dx8;
    y += dy8;
    z += dw8;
    bx[b] = x;
    by[b] = y;
    bw[b] = z;
  }
  const int padded = 1 + (n + 3) / 4 * 4;  // boundaries 1 .. padded - 1 in whole vectors
  for (int b = n + 1; b < padded; ++b) {
    bx[b] = by[b] = 0.0;
    bw[b] = 1.0;
  }
  sx[0] = st.sx;
  sy[0] = st.sy;
  fx[0] = st.fx;
  fy[0] = st.fy;
  for (int b = 1; b < padded; b += 4) {
    const __m256d q = _mm256_loadu_pd(bw + b);
    const __m256d vx = _mm256_div_pd(_mm256_loadu_pd(bx + b), q);
    const __m256d vy = _mm256_div_pd(_mm256_loadu_pd(by + b), q);
    _mm256_storeu_pd(sx + b, vx);
    _mm256_storeu_pd(sy + b, vy);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(fx + b), ToFixed4(vx));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(fy + b), ToFixed4(vy));
  }
  // Per-pixel steps of segments 0 .. n-1: ToFixed((s[b + 1] - s[b]) / 8).
  const __m256d eighth = _mm256_set1_pd(1.0 / kSegment);
  for (int b = 0; b < n; b += 4) {
    const __m256d ex = _mm256_sub_pd(_mm256_loadu_pd(sx + b + 1), _mm256_loadu_pd(sx + b));
    const __m256d ey = _mm256_sub_pd(_mm256_loadu_pd(sy + b + 1), _mm256_loadu_pd(sy + b));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dfx + b), ToFixed4(_mm256_mul_pd(ex, eighth)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dfy + b), ToFixed4(_mm256_mul_pd(ey, eighth)));
  }
  // The kernel, two segments at a time.
  for (int i = 0; i < pairs; ++i) {
    const int a = 2 * i, c = c0 + 2 * kSegment * i;
    refused[i] = !DiffTwoSegments(prev, step, w, h, cur + c, out + c, fx[a], fy[a], dfx[a], dfy[a],
                                  fx[a + 1], fy[a + 1], dfx[a + 1], dfy[a + 1]);
    if (refused[i])
      for (int k = 0; k < 2; ++k)
        segs[a + k] = Segment{c + k * kSegment, kSegment,  fx[a + k], fy[a + k],     dfx[a + k],
                              dfy[a + k],       sx[a + k], sy[a + k], sx[a + k + 1], sy[a + k + 1]};
  }
  st = RowState{x, y, z, sx[n], sy[n], fx[n], fy[n]};
}

// A row's last 9-15 pixels (`rest`), a full segment `a` and a shorter one `b`, as one pair
// on padded copies: b's lanes k < len sample at fx + k dfx, as the scalar loop does.
// False, writing nothing, when the kernel refuses the pair.
__attribute__((target("avx2"))) bool DiffTailAvx2(const std::uint8_t* prev, std::size_t step, int w,
                                                  int h, const std::uint8_t* cur,
                                                  std::uint16_t* out, int rest, const Segment& a,
                                                  const Segment& b) {
  std::uint8_t cur_padded[2 * kSegment] = {};
  std::uint16_t out_padded[2 * kSegment];
  std::copy_n(cur, rest, cur_padded);
  if (!DiffTwoSegments(prev, step, w, h, cur_padded, out_padded, a.fx, a.fy, a.dfx, a.dfy, b.fx,
                       b.fy, b.dfx, b.dfy))
    return false;
  std::copy_n(out_padded, rest, out);
  return true;
}
#pragma GCC diagnostic pop
#endif

}  // namespace

void RedDifference(const cv::Mat& current, const cv::Mat& previous, const cv::Rect& window,
                   const Eigen::Matrix3d& h, cv::Mat& diff, DifferenceKernel kernel) {
  if (current.type() != CV_8UC1 || previous.type() != CV_8UC1 || current.size() != previous.size())
    throw std::invalid_argument("red difference: expected two 8-bit planes of one size");
  if ((window & cv::Rect({0, 0}, current.size())) != window)
    throw std::invalid_argument("red difference: window must lie inside the planes");
  diff.create(window.height, window.width, CV_16UC1);
  const int w = previous.cols, hgt = previous.rows;
  const std::uint8_t* prev = previous.data;
  const std::size_t step = previous.step[0];
  // The widest kernel asked for that the processor runs.
#if ROUGHSCAN_DIFFERENCE_AVX2
  const bool wide = kernel == DifferenceKernel::kBest && __builtin_cpu_supports("avx2");
#endif
  // Fast-path sources must stay where both bilinear neighbours exist, with a margin for
  // the fixed-point stepping's rounding (a few 1/65536 px over a segment).
  constexpr double kMargin = 1e-3;
  const auto inside = [&](double sx, double sy) {
    return sx >= kMargin && sy >= kMargin && sx < w - 1 - kMargin && sy < hgt - 1 - kMargin;
  };
  for (int r = 0; r < window.height; ++r) {
    const int v = window.y + r;
    const std::uint8_t* cur = current.ptr<std::uint8_t>(v) + window.x;
    std::uint16_t* out = diff.ptr<std::uint16_t>(r);
    // The homogeneous source of pixel (u, v) is linear in u along the row. Exact source
    // positions every kSegment pixels, linear in between (the homography's curvature over
    // 8 px is far below 0.01 px for ground motion between frames), in 16.16 fixed point;
    // a segment whose ends both lie inside the image needs no per-pixel checks (the
    // source image is convex).
    const double u0 = window.x;
    RowState st;
    st.px = h(0, 0) * u0 + h(0, 1) * v + h(0, 2);
    st.py = h(1, 0) * u0 + h(1, 1) * v + h(1, 2);
    st.pw = h(2, 0) * u0 + h(2, 1) * v + h(2, 2);
    const double dx = h(0, 0), dy = h(1, 0), dw = h(2, 0);
    st.sx = st.px / st.pw;
    st.sy = st.py / st.pw;
    st.fx = ToFixed(st.sx);
    st.fy = ToFixed(st.sy);
    // One segment's start, steps and end positions; advances along the row.
    int c_next = 0;
    const auto next_segment = [&]() {
      Segment g;
      g.c0 = c_next;
      g.len = std::min(kSegment, window.width - c_next);
      c_next += g.len;
      const double ex = st.px + dx * g.len, ey = st.py + dy * g.len, ew = st.pw + dw * g.len;
      g.sx = st.sx;
      g.sy = st.sy;
      g.sx1 = ex / ew;
      g.sy1 = ey / ew;
      g.fx = st.fx;
      g.fy = st.fy;
      // Per-pixel steps (x / 8 and x * 0.125 are the same double: no division on full
      // segments).
      const auto per_pixel = [&](double d) {
        return g.len == kSegment ? d * (1.0 / kSegment) : d / g.len;
      };
      g.dfx = ToFixed(per_pixel(g.sx1 - g.sx));
      g.dfy = ToFixed(per_pixel(g.sy1 - g.sy));
      st = RowState{ex, ey, ew, g.sx1, g.sy1, ToFixed(g.sx1), ToFixed(g.sy1)};
      return g;
    };
    // One segment by the eight-lane kernel or, failing that, the scalar code. A row's last,
    // shorter segment runs the kernel on padded copies (its lanes k < len sample at
    // fx + k dfx as the scalar loop does; the lanes past the row only read the previous
    // plane, and a segment whose lanes leave the plane takes the scalar code).
    const auto one_segment = [&](const Segment& g) {
#if CV_SIMD128
      if (kernel != DifferenceKernel::kScalar && g.len == kSegment &&
          DiffSegment(prev, step, w, hgt, cur + g.c0, out + g.c0, g.fx, g.fy, g.dfx, g.dfy))
        return;
      if (kernel != DifferenceKernel::kScalar && g.len < kSegment) {
        std::uint8_t cur_padded[kSegment] = {};
        std::uint16_t out_padded[kSegment];
        std::copy_n(cur + g.c0, g.len, cur_padded);
        if (DiffSegment(prev, step, w, hgt, cur_padded, out_padded, g.fx, g.fy, g.dfx, g.dfy)) {
          std::copy_n(out_padded, g.len, out + g.c0);
          return;
        }
      }
#endif
      std::int32_t fx = g.fx, fy = g.fy;
      const int c0 = g.c0, len = g.len;
      const double lx = g.sx + (g.sx1 - g.sx) * (len - 1) / len;
      const double ly = g.sy + (g.sy1 - g.sy) * (len - 1) / len;
      if (inside(g.sx, g.sy) && inside(lx, ly)) {
        for (int k = 0; k < len; ++k, fx += g.dfx, fy += g.dfy)
          out[c0 + k] = DiffAt(prev, step, cur[c0 + k], fx, fy);
      } else {
        for (int k = 0; k < len; ++k, fx += g.dfx, fy += g.dfy) {
          const double x = fx / 65536.0, y = fy / 65536.0;
          out[c0 + k] = x >= 0 && y >= 0 && x <= w - 1 && y <= hgt - 1
                            ? DiffAtEdge(prev, step, w, hgt, cur[c0 + k], fx, fy)
                            : std::uint16_t{0};
        }
      }
    };
    while (c_next < window.width) {
#if ROUGHSCAN_DIFFERENCE_AVX2
      // Pairs of full segments, sixteen pixels per step, where the processor has AVX2.
      if (wide && window.width - c_next >= 2 * kSegment) {
        const int pairs = std::min(kChunkPairs, (window.width - c_next) / (2 * kSegment));
        Segment segs[2 * kChunkPairs];
        bool refused[kChunkPairs];
        DiffPairsAvx2(st, dx, dy, dw, c_next, pairs, prev, step, w, hgt, cur, out, segs, refused);
        for (int i = 0; i < pairs; ++i)
          if (refused[i]) {
            one_segment(segs[2 * i]);
            one_segment(segs[2 * i + 1]);
          }
        c_next += 2 * kSegment * pairs;
        continue;
      }
      // A row's last 9-15 pixels: one pair (a full segment and a shorter one).
      const int rest = window.width - c_next;
      if (wide && rest > kSegment) {
        const Segment a = next_segment(), b = next_segment();
        if (!DiffTailAvx2(prev, step, w, hgt, cur + a.c0, out + a.c0, rest, a, b)) {
          one_segment(a);
          one_segment(b);
        }
        continue;
      }
#endif
      one_segment(next_segment());
    }
  }
}

}  // namespace roughscan::core
