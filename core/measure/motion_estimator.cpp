#include "core/measure/motion_estimator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include <opencv2/core/hal/intrin.hpp>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define ROUGHSCAN_MOTION_AVX2 1
#else
#define ROUGHSCAN_MOTION_AVX2 0
#endif

namespace roughscan::core {

namespace {

constexpr int kMinCoarsePatch = 12;  // smallest patch side on the coarsest level
constexpr int kCoarseRange = 10;     // search half-range the coarsest level should need
constexpr int kCandidates = 3;       // coarse minima refined to full resolution
// Bytes readable past each search region's last column: SadGridAvx2 loads 16-byte rows
// from up to 20 bytes beyond it (the results of those offsets are discarded).
constexpr int kRegionPadBytes = 32;
// Widest patch SadGridAvx2 takes: one patch row's SAD must fit its 16-bit lanes.
constexpr int kMaxGridPatchWidth = 65535 / 255;

// Sum of absolute differences of `a` (patch) against `b` at offset (ox, oy); sixteen
// pixels at a time where the row allows (psadbw on x86, its NEON counterpart on ARM).
std::uint32_t Sad(const cv::Mat& a, const cv::Mat& b, int ox, int oy) {
  std::uint32_t s = 0;
  for (int r = 0; r < a.rows; ++r) {
    const std::uint8_t* pa = a.ptr<std::uint8_t>(r);
    const std::uint8_t* pb = b.ptr<std::uint8_t>(r + oy) + ox;
    std::uint32_t row = 0;
    int c = 0;
#if CV_SIMD128
    for (; c + 16 <= a.cols; c += 16)
      row += cv::v_reduce_sad(cv::v_load(pa + c), cv::v_load(pb + c));
#endif
    for (; c < a.cols; ++c) row += static_cast<std::uint32_t>(std::abs(pa[c] - pb[c]));
    s += row;
  }
  return s;
}

// SAD of `a` against `b` at every offset (x0 + i, y0 + j), 0 <= i < nx, 0 <= j < ny, into
// out[j * nx + i]: the exhaustive search's cost surface, one call to Sad per offset (the
// reference SadGridAvx2 reproduces exactly).
void SadGridReference(const cv::Mat& a, const cv::Mat& b, int x0, int y0, int nx, int ny,
                      std::uint32_t* out) {
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) out[j * nx + i] = Sad(a, b, x0 + i, y0 + j);
}

#if ROUGHSCAN_MOTION_AVX2
// The same surface sixteen offsets at a time with AVX2 (checked at run time; the binary
// stays baseline x86-64), for patches of any width up to kMaxGridPatchWidth: Sad's 16-pixel
// rows leave a 12-pixel patch (the motion plan's smallest, kMinPatchCells) to scalar code.
// For offsets i0..i0+15 and a patch row, vmpsadbw sums |b[x + i + k] - a[4q + k]|, k < 4,
// for eight consecutive x per 128-bit lane (the low lane at i0, the high at i0 + 8), one
// instruction per 4-pixel quad q of the row; a row's last w mod 4 pixels add their
// absolute differences for the sixteen offsets directly. The 16-bit sums are widened to 32
// bits every `flush_rows` rows, before they could overflow. `b` must be readable
// kRegionPadBytes past the last column an offset reaches.
__attribute__((target("avx2"))) void SadGridAvx2(const cv::Mat& a, const cv::Mat& b, int x0, int y0,
                                                 int nx, int ny, std::uint32_t* out) {
  const int w = a.cols, quads = w / 4;
  const int flush_rows = std::max(1, 65535 / (255 * w));
  for (int j = 0; j < ny; ++j)
    for (int i0 = 0; i0 < nx; i0 += 16) {
      __m256i lo = _mm256_setzero_si256(), hi = _mm256_setzero_si256();  // 32-bit sums
      __m256i acc = _mm256_setzero_si256();                              // 16-bit sums
      const auto flush = [&]() __attribute__((target("avx2"))) {
        lo = _mm256_add_epi32(lo, _mm256_cvtepu16_epi32(_mm256_castsi256_si128(acc)));
        hi = _mm256_add_epi32(hi, _mm256_cvtepu16_epi32(_mm256_extracti128_si256(acc, 1)));
        acc = _mm256_setzero_si256();
      };
      int pending = 0;
      for (int r = 0; r < a.rows; ++r) {
        const std::uint8_t* pa = a.ptr<std::uint8_t>(r);
        const std::uint8_t* pb = b.ptr<std::uint8_t>(r + y0 + j) + x0 + i0;
        for (int q = 0; q < quads; ++q) {
          std::int32_t quad;
          std::memcpy(&quad, pa + 4 * q, 4);
          const __m256i rows = _mm256_inserti128_si256(
              _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pb + 4 * q))),
              _mm_loadu_si128(reinterpret_cast<const __m128i*>(pb + 4 * q + 8)), 1);
          acc = _mm256_add_epi16(acc, _mm256_mpsadbw_epu8(rows, _mm256_set1_epi32(quad), 0));
        }
        for (int c = 4 * quads; c < w; ++c) {
          const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pb + c));
          const __m128i p = _mm_set1_epi8(static_cast<char>(pa[c]));
          const __m128i d = _mm_sub_epi8(_mm_max_epu8(v, p), _mm_min_epu8(v, p));
          acc = _mm256_add_epi16(acc, _mm256_cvtepu8_epi16(d));
        }
        if (++pending == flush_rows) {
          flush();
          pending = 0;
        }
      }
      if (pending > 0) flush();
      alignas(32) std::uint32_t sums[16];
      _mm256_store_si256(reinterpret_cast<__m256i*>(sums), lo);
      _mm256_store_si256(reinterpret_cast<__m256i*>(sums + 8), hi);
      std::memcpy(out + j * nx + i0, sums, sizeof(std::uint32_t) * std::min(16, nx - i0));
    }
}
#endif

// 2x2 box downsample of `src` into `dst` (dst already sized floor(src / 2)).
void Downsample(const cv::Mat& src, cv::Mat& dst) {
  for (int r = 0; r < dst.rows; ++r) {
    const std::uint8_t* a = src.ptr<std::uint8_t>(2 * r);
    const std::uint8_t* b = src.ptr<std::uint8_t>(2 * r + 1);
    std::uint8_t* d = dst.ptr<std::uint8_t>(r);
    for (int c = 0; c < dst.cols; ++c)
      d[c] =
          static_cast<std::uint8_t>((a[2 * c] + a[2 * c + 1] + b[2 * c] + b[2 * c + 1] + 2) >> 2);
  }
}

// Equiangular sub-pixel offset of a SAD minimum from its neighbours.
double VFit(double minus, double centre, double plus) {
  const double denom = 2.0 * (std::max(minus, plus) - centre);
  if (!(denom > 0)) return 0.0;
  return std::clamp((minus - plus) / denom, -0.5, 0.5);
}

}  // namespace

MotionEstimator::MotionEstimator(cv::Size image_size, cv::Rect patch, int range_u_px,
                                 int range_v_px, bool vector_kernel)
    : size_(image_size), patch_(patch), range_u_(range_u_px), range_v_(range_v_px) {
  if (patch.width < 4 || patch.height < 4 || (patch & cv::Rect({0, 0}, image_size)) != patch)
    throw std::invalid_argument("motion estimator: patch " + std::to_string(patch.width) + "x" +
                                std::to_string(patch.height) + " at " + std::to_string(patch.x) +
                                "," + std::to_string(patch.y) + " must lie inside the image");
  if (range_u_px < 0 || range_v_px < 0)
    throw std::invalid_argument("motion estimator: search ranges must be >= 0");
  // Enough levels that the coarsest search is small, while the coarsest patch keeps texture.
  levels_ = 0;
  while (std::max(range_u_, range_v_) >> levels_ > kCoarseRange &&
         std::min(patch.width, patch.height) >> (levels_ + 1) >= kMinCoarsePatch)
    ++levels_;
  // Search region in the previous frame: the patch grown by the ranges, clipped to the
  // image, with the patch's offset inside it a multiple of 2^levels so that every pyramid
  // level holds the zero-motion position exactly.
  const int align = 1 << levels_;
  const int off_x = std::min(range_u_, patch.x) / align * align;
  const int off_y = std::min(range_v_, patch.y) / align * align;
  const int end_x = std::min(image_size.width, patch.x + patch.width + range_u_);
  const int end_y = std::min(image_size.height, patch.y + patch.height + range_v_);
  const cv::Rect region(patch.x - off_x, patch.y - off_y, end_x - (patch.x - off_x),
                        end_y - (patch.y - off_y));
  cur_.resize(levels_ + 1);
  prev_.resize(levels_ + 1);
  prev_origin_.resize(levels_ + 1);
  prev_storage_.resize(levels_ + 1);
  // Each search region is a view of wider storage, kRegionPadBytes readable past its rows.
  const auto region_at = [&](int l, int rows, int cols) {
    prev_storage_[l] = cv::Mat::zeros(rows, cols + kRegionPadBytes, CV_8UC1);
    prev_[l] = prev_storage_[l](cv::Rect(0, 0, cols, rows));
  };
  cur_[0].create(patch.height, patch.width, CV_8UC1);
  region_at(0, region.height, region.width);
  prev_origin_[0] = region.tl();
  for (int l = 1; l <= levels_; ++l) {
    cur_[l].create(cur_[l - 1].rows / 2, cur_[l - 1].cols / 2, CV_8UC1);
    region_at(l, prev_[l - 1].rows / 2, prev_[l - 1].cols / 2);
    // Level-l pixel (c, r) averages level-(l-1) pixels (2c, 2r)..(2c+1, 2r+1).
    prev_origin_[l] = prev_origin_[l - 1];
  }
  // The coarsest level's cost surface, at most (2 ru + 1) x (2 rv + 1) offsets.
  const int ru = (range_u_ + (1 << levels_) - 1) >> levels_;
  const int rv = (range_v_ + (1 << levels_) - 1) >> levels_;
  costs_.resize(static_cast<std::size_t>(2 * ru + 1) * (2 * rv + 1));
#if ROUGHSCAN_MOTION_AVX2
  vector_kernel_ =
      vector_kernel && cur_[levels_].cols <= kMaxGridPatchWidth && __builtin_cpu_supports("avx2");
#else
  vector_kernel_ = false;
  (void)vector_kernel;
#endif
}

MotionEstimate MotionEstimator::Estimate(const cv::Mat& previous, const cv::Mat& current) {
  MotionEstimate est;
  if (previous.size() != size_ || current.size() != size_ || previous.type() != CV_8UC1 ||
      current.type() != CV_8UC1)
    throw std::invalid_argument("motion estimator: expected two 8-bit single-channel images of " +
                                std::to_string(size_.width) + "x" + std::to_string(size_.height));
  // Pyramids of the patch and of the search region (no allocation: sizes fixed above).
  current(patch_).copyTo(cur_[0]);
  previous(cv::Rect(prev_origin_[0], prev_[0].size())).copyTo(prev_[0]);
  for (int l = 1; l <= levels_; ++l) {
    Downsample(cur_[l - 1], cur_[l]);
    Downsample(prev_[l - 1], prev_[l]);
  }
  // Offsets are those of the patch's top-left inside prev_[l]; the zero-motion offset is
  // (patch.tl - region.tl) / 2^l, exact on every level by the region's alignment.
  const cv::Point zero0 = patch_.tl() - prev_origin_[0];
  const auto zero_at = [&](int l) { return cv::Point(zero0.x >> l, zero0.y >> l); };
  const auto fits = [&](int l, int ox, int oy) {
    return ox >= 0 && oy >= 0 && ox + cur_[l].cols <= prev_[l].cols &&
           oy + cur_[l].rows <= prev_[l].rows;
  };
  // Coarsest level: exhaustive over the range, keeping the kCandidates best offsets
  // (texture can alias on a coarse level, so a runner-up may be the true match).
  struct Candidate {
    std::uint32_t sad = std::numeric_limits<std::uint32_t>::max();
    int du = 0, dv = 0;  // level-l pixels relative to zero motion
  };
  std::array<Candidate, kCandidates> cands{};
  {
    const int l = levels_;
    const int ru = (range_u_ + (1 << l) - 1) >> l, rv = (range_v_ + (1 << l) - 1) >> l;
    const cv::Point z = zero_at(l);
    // The offsets whose patch stays inside the region: [du0, du1] x [dv0, dv1].
    const int du0 = std::max(-ru, -z.x), du1 = std::min(ru, prev_[l].cols - cur_[l].cols - z.x);
    const int dv0 = std::max(-rv, -z.y), dv1 = std::min(rv, prev_[l].rows - cur_[l].rows - z.y);
    if (du1 < du0 || dv1 < dv0) return est;
    const int nx = du1 - du0 + 1, ny = dv1 - dv0 + 1;
#if ROUGHSCAN_MOTION_AVX2
    if (vector_kernel_)
      SadGridAvx2(cur_[l], prev_[l], z.x + du0, z.y + dv0, nx, ny, costs_.data());
    else
#endif
      SadGridReference(cur_[l], prev_[l], z.x + du0, z.y + dv0, nx, ny, costs_.data());
    // In raster order, as the candidates' ties are broken: the first of equal SADs wins.
    for (int dv = dv0; dv <= dv1; ++dv)
      for (int du = du0; du <= du1; ++du) {
        const std::uint32_t s = costs_[(dv - dv0) * nx + (du - du0)];
        if (s >= cands.back().sad) continue;
        // Insert in order of SAD.
        int k = kCandidates - 1;
        while (k > 0 && s < cands[k - 1].sad) {
          cands[k] = cands[k - 1];
          --k;
        }
        cands[k] = Candidate{s, du, dv};
      }
    if (cands[0].sad == std::numeric_limits<std::uint32_t>::max()) return est;
  }
  // Finer levels: double and refine within ±1, each candidate; keep the best at level 0.
  Candidate best_final;
  for (Candidate cand : cands) {
    if (cand.sad == std::numeric_limits<std::uint32_t>::max()) continue;
    bool lost = false;
    for (int l = levels_ - 1; l >= 0 && !lost; --l) {
      const cv::Point z = zero_at(l);
      const int cu = 2 * cand.du, cv0 = 2 * cand.dv;
      Candidate next;
      for (int dv = cv0 - 1; dv <= cv0 + 1; ++dv)
        for (int du = cu - 1; du <= cu + 1; ++du) {
          if (std::abs(du) > range_u_ || std::abs(dv) > range_v_) continue;
          if (!fits(l, z.x + du, z.y + dv)) continue;
          const std::uint32_t s = Sad(cur_[l], prev_[l], z.x + du, z.y + dv);
          if (s < next.sad) next = Candidate{s, du, dv};
        }
      lost = next.sad == std::numeric_limits<std::uint32_t>::max();
      cand = next;
    }
    if (!lost && cand.sad < best_final.sad) best_final = cand;
  }
  if (best_final.sad == std::numeric_limits<std::uint32_t>::max()) return est;
  const int best_du = best_final.du, best_dv = best_final.dv;
  // Sub-pixel: V fit along each axis at full resolution.
  const cv::Point z = zero_at(0);
  const auto sad_at = [&](int du, int dv) {
    return fits(0, z.x + du, z.y + dv)
               ? static_cast<double>(Sad(cur_[0], prev_[0], z.x + du, z.y + dv))
               : std::numeric_limits<double>::quiet_NaN();
  };
  const double s0 = sad_at(best_du, best_dv);
  const double su_m = sad_at(best_du - 1, best_dv), su_p = sad_at(best_du + 1, best_dv);
  const double sv_m = sad_at(best_du, best_dv - 1), sv_p = sad_at(best_du, best_dv + 1);
  // A zero SAD is an exact integer match (identical texture): no sub-pixel offset, which
  // the V fit would otherwise read from the texture's asymmetry.
  const bool exact = s0 == 0.0;
  est.du_px =
      best_du + (!exact && std::isfinite(su_m) && std::isfinite(su_p) ? VFit(su_m, s0, su_p) : 0.0);
  est.dv_px =
      best_dv + (!exact && std::isfinite(sv_m) && std::isfinite(sv_p) ? VFit(sv_m, s0, sv_p) : 0.0);
  est.sad_per_px = s0 / static_cast<double>(patch_.area());
  est.ok = true;
  return est;
}

}  // namespace roughscan::core
