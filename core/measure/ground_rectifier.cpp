#include "core/measure/ground_rectifier.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/measure/ground_motion.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define ROUGHSCAN_RECTIFY_AVX2 1
#else
#define ROUGHSCAN_RECTIFY_AVX2 0
#endif

namespace roughscan::core {

namespace {

// One cell's bilinear value, weights in 1/256 (ample for a SAD search): `a` is the top-left
// source byte, a[3] its right neighbour (BGR: three bytes per pixel), `b` the row below.
inline std::uint8_t Bilinear(const std::uint8_t* a, std::size_t step, std::uint32_t wx,
                             std::uint32_t wy) {
  const std::uint8_t* b = a + step;
  const std::uint32_t top = a[0] * (256 - wx) + a[3] * wx;
  const std::uint32_t bot = b[0] * (256 - wx) + b[3] * wx;
  return static_cast<std::uint8_t>((top * (256 - wy) + bot * wy + 32768) >> 16);
}

#if ROUGHSCAN_RECTIFY_AVX2
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
// Eight cells at a time with AVX2 (checked at run time), the same integer arithmetic as
// Bilinear lane for lane: one 32-bit gather per source row fetches bytes a[0..3], of which
// a[0] (low byte) and a[3] (high byte) are the two neighbours. Byte offsets are
// y0 step + 3 x0 (the caller checks they fit 32 bits). Returns the first cell not done.
__attribute__((target("avx2"))) int RectifyRowAvx2(const std::uint8_t* base, std::size_t step,
                                                   const int* x0, const int* y0,
                                                   const std::uint16_t* ax, const std::uint16_t* ay,
                                                   int n, std::uint8_t* dst) {
  const __m256i step32 = _mm256_set1_epi32(static_cast<int>(step)), three = _mm256_set1_epi32(3);
  const __m256i w256 = _mm256_set1_epi32(256), low = _mm256_set1_epi32(255);
  const __m256i half = _mm256_set1_epi32(32768);
  const auto load8 = [](const void* p) __attribute__((target("avx2"))) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  };
  int c = 0;
  for (; c + 8 <= n; c += 8) {
    const __m256i off = _mm256_add_epi32(_mm256_mullo_epi32(load8(y0 + c), step32),
                                         _mm256_mullo_epi32(load8(x0 + c), three));
    const __m256i wx =
        _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(ax + c)));
    const __m256i wy =
        _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(ay + c)));
    const __m256i ga = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), off, 1);
    const __m256i gb = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base + step), off, 1);
    const __m256i vx = _mm256_sub_epi32(w256, wx), vy = _mm256_sub_epi32(w256, wy);
    const __m256i top = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_and_si256(ga, low), vx),
                                         _mm256_mullo_epi32(_mm256_srli_epi32(ga, 24), wx));
    const __m256i bot = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_and_si256(gb, low), vx),
                                         _mm256_mullo_epi32(_mm256_srli_epi32(gb, 24), wx));
    const __m256i v = _mm256_srli_epi32(
        _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(top, vy), _mm256_mullo_epi32(bot, wy)),
                         half),
        16);
    const __m128i w16 = _mm_packus_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + c), _mm_packus_epi16(w16, w16));
  }
  return c;
}
#pragma GCC diagnostic pop
#endif

}  // namespace

GroundRectifier::GroundRectifier(const Calibration& c, Eigen::Vector2d centre_m, double cell_m,
                                 int cols, int rows)
    : centre_m_(centre_m),
      cell_m_(cell_m),
      cols_(cols),
      rows_(rows),
      image_size_(c.camera.width_px, c.camera.height_px) {
  if (cols < 1 || rows < 1 || !(cell_m > 0))
    throw std::invalid_argument("ground rectifier: grid must have cells and cell_m > 0");
  const GroundMotion ground(c);
  const std::size_t n = static_cast<std::size_t>(cols) * rows;
  x0_.resize(n);
  y0_.resize(n);
  ax_.resize(n);
  ay_.resize(n);
  int umin = image_size_.width, vmin = image_size_.height, umax = -1, vmax = -1;
  for (int r = 0; r < rows; ++r)
    for (int col = 0; col < cols; ++col) {
      const Eigen::Vector2d g = CellCentre(col, r);
      Eigen::Vector2d px;
      if (!ground.Project(Eigen::Vector3d(g.x(), g.y(), 0.0), px) || !(px.x() >= 0) ||
          !(px.y() >= 0) || !(px.x() < image_size_.width - 1) || !(px.y() < image_size_.height - 1))
        throw std::invalid_argument("ground rectifier: ground point (" + std::to_string(g.x()) +
                                    ", " + std::to_string(g.y()) + ") m is outside the image");
      const std::size_t i = static_cast<std::size_t>(r) * cols + col;
      x0_[i] = static_cast<int>(px.x());  // >= 0, so truncation is the floor
      y0_[i] = static_cast<int>(px.y());
      ax_[i] = static_cast<std::uint16_t>(std::lround((px.x() - x0_[i]) * 256.0));
      ay_[i] = static_cast<std::uint16_t>(std::lround((px.y() - y0_[i]) * 256.0));
      umin = std::min(umin, x0_[i]);
      vmin = std::min(vmin, y0_[i]);
      umax = std::max(umax, x0_[i] + 1);
      vmax = std::max(vmax, y0_[i] + 1);
    }
  footprint_ = cv::Rect(umin, vmin, umax - umin + 1, vmax - vmin + 1);
}

Eigen::Vector2d GroundRectifier::CellCentre(double col, double row) const {
  return centre_m_ + cell_m_ * Eigen::Vector2d(col - 0.5 * (cols_ - 1), row - 0.5 * (rows_ - 1));
}

void GroundRectifier::Rectify(const cv::Mat& bgr, int channel, cv::Mat& out) const {
  if (bgr.type() != CV_8UC3 || bgr.size() != image_size_)
    throw std::invalid_argument(
        "ground rectifier: expected an 8-bit BGR image of the calibrated size");
  out.create(rows_, cols_, CV_8UC1);
  const std::uint8_t* base = bgr.data + channel;
  const std::size_t step = bgr.step[0];
#if ROUGHSCAN_RECTIFY_AVX2
  // The gathers take 32-bit byte offsets: the image must be smaller than 2 GB.
  const bool wide = __builtin_cpu_supports("avx2") &&
                    static_cast<double>(step) * image_size_.height < 2147483647.0;
#endif
  for (int r = 0; r < rows_; ++r) {
    std::uint8_t* dst = out.ptr<std::uint8_t>(r);
    const std::size_t i0 = static_cast<std::size_t>(r) * cols_;
    int col = 0;
#if ROUGHSCAN_RECTIFY_AVX2
    if (wide) col = RectifyRowAvx2(base, step, &x0_[i0], &y0_[i0], &ax_[i0], &ay_[i0], cols_, dst);
#endif
    for (; col < cols_; ++col) {
      const std::size_t i = i0 + col;
      dst[col] = Bilinear(base + y0_[i] * step + 3 * x0_[i], step, ax_[i], ay_[i]);
    }
  }
}

}  // namespace roughscan::core
