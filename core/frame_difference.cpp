#include "core/frame_difference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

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

void ExtractChannel(const cv::Mat& bgr, int channel, const cv::Rect& rect, cv::Mat& plane) {
  for (int r = rect.y; r < rect.y + rect.height; ++r) {
    const std::uint8_t* src = bgr.ptr<std::uint8_t>(r) + 3 * rect.x + channel;
    std::uint8_t* dst = plane.ptr<std::uint8_t>(r) + rect.x;
    for (int c = 0; c < rect.width; ++c) dst[c] = src[3 * c];
  }
}

void ExtractRedMinusGreen(const cv::Mat& bgr, const cv::Rect& rect, cv::Mat& plane) {
  for (int r = rect.y; r < rect.y + rect.height; ++r) {
    const std::uint8_t* src = bgr.ptr<std::uint8_t>(r) + 3 * rect.x;
    std::uint8_t* dst = plane.ptr<std::uint8_t>(r) + rect.x;
    for (int c = 0; c < rect.width; ++c) {
      const int d = src[3 * c + 2] - src[3 * c + 1];
      dst[c] = static_cast<std::uint8_t>(d > 0 ? d : 0);
    }
  }
}

void RedDifference(const cv::Mat& current, const cv::Mat& previous, const cv::Rect& window,
                   const Eigen::Matrix3d& h, cv::Mat& diff) {
  if (current.type() != CV_8UC1 || previous.type() != CV_8UC1 || current.size() != previous.size())
    throw std::invalid_argument("red difference: expected two 8-bit planes of one size");
  diff.create(window.height, window.width, CV_16UC1);
  const int w = previous.cols, hgt = previous.rows;
  const std::uint8_t* prev = previous.data;
  const std::size_t step = previous.step[0];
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
    double px = h(0, 0) * u0 + h(0, 1) * v + h(0, 2);
    double py = h(1, 0) * u0 + h(1, 1) * v + h(1, 2);
    double pw = h(2, 0) * u0 + h(2, 1) * v + h(2, 2);
    const double dx = h(0, 0), dy = h(1, 0), dw = h(2, 0);
    double sx0 = px / pw, sy0 = py / pw;
    for (int c0 = 0; c0 < window.width; c0 += kSegment) {
      const int len = std::min(kSegment, window.width - c0);
      const double ex = px + dx * len, ey = py + dy * len, ew = pw + dw * len;
      const double sx1 = ex / ew, sy1 = ey / ew;
      std::int32_t fx = ToFixed(sx0), fy = ToFixed(sy0);
      const std::int32_t dfx = ToFixed((sx1 - sx0) / len), dfy = ToFixed((sy1 - sy0) / len);
      const double lx = sx0 + (sx1 - sx0) * (len - 1) / len,
                   ly = sy0 + (sy1 - sy0) * (len - 1) / len;
      if (inside(sx0, sy0) && inside(lx, ly)) {
        for (int k = 0; k < len; ++k, fx += dfx, fy += dfy)
          out[c0 + k] = DiffAt(prev, step, cur[c0 + k], fx, fy);
      } else {
        for (int k = 0; k < len; ++k, fx += dfx, fy += dfy) {
          const double x = fx / 65536.0, y = fy / 65536.0;
          out[c0 + k] = x >= 0 && y >= 0 && x <= w - 1 && y <= hgt - 1
                            ? DiffAtEdge(prev, step, w, hgt, cur[c0 + k], fx, fy)
                            : std::uint16_t{0};
        }
      }
      px = ex;
      py = ey;
      pw = ew;
      sx0 = sx1;
      sy0 = sy1;
    }
  }
}

}  // namespace roughscan::core
