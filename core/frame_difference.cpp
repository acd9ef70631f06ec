#include "core/frame_difference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace roughscan::core {

namespace {
constexpr int kSegment = 8;  // pixels between exact homography evaluations
}  // namespace

void ExtractChannel(const cv::Mat& bgr, int channel, const cv::Rect& rect, cv::Mat& plane) {
  for (int r = rect.y; r < rect.y + rect.height; ++r) {
    const std::uint8_t* src = bgr.ptr<std::uint8_t>(r) + 3 * rect.x + channel;
    std::uint8_t* dst = plane.ptr<std::uint8_t>(r) + rect.x;
    for (int c = 0; c < rect.width; ++c) dst[c] = src[3 * c];
  }
}

void RedDifference(const cv::Mat& current, const cv::Mat& previous, const cv::Rect& window,
                   const Eigen::Matrix3d& h, cv::Mat& diff) {
  if (current.type() != CV_8UC1 || previous.type() != CV_8UC1 || current.size() != previous.size())
    throw std::invalid_argument("red difference: expected two 8-bit planes of one size");
  diff.create(window.height, window.width, CV_32FC1);
  const int w = previous.cols, hgt = previous.rows;
  const bool pure_shift = h(2, 0) == 0 && h(2, 1) == 0 && h(0, 1) == 0 && h(1, 0) == 0 &&
                          h(0, 0) == h(2, 2) && h(1, 1) == h(2, 2);
  for (int r = 0; r < window.height; ++r) {
    const int v = window.y + r;
    const std::uint8_t* cur = current.ptr<std::uint8_t>(v) + window.x;
    float* out = diff.ptr<float>(r);
    // Homogeneous source of pixel (u, v) is linear in u along the row: p = p0 + u * du.
    const double u0 = window.x;
    double px = h(0, 0) * u0 + h(0, 1) * v + h(0, 2);
    double py = h(1, 0) * u0 + h(1, 1) * v + h(1, 2);
    double pw = h(2, 0) * u0 + h(2, 1) * v + h(2, 2);
    const double dx = h(0, 0), dy = h(1, 0), dw = h(2, 0);
    if (pure_shift) {
      // A constant shift: one bilinear weight pair for the whole row.
      const double sx = px / pw - u0, sy = py / pw;
      const double fy = std::floor(sy), fx = std::floor(sx);
      const int y0 = static_cast<int>(fy), ix = static_cast<int>(fx);
      const float ay = static_cast<float>(sy - fy), ax = static_cast<float>(sx - fx);
      const bool rows_ok = y0 >= 0 && y0 + 1 < hgt;
      const std::uint8_t* a = rows_ok ? previous.ptr<std::uint8_t>(y0) : nullptr;
      const std::uint8_t* b = rows_ok ? previous.ptr<std::uint8_t>(y0 + 1) : nullptr;
      for (int c = 0; c < window.width; ++c) {
        const int x0 = window.x + c + ix;
        float value = 0.0f;
        if (rows_ok && x0 >= 0 && x0 + 1 < w) {
          const float top = a[x0] + ax * (a[x0 + 1] - a[x0]);
          const float bot = b[x0] + ax * (b[x0 + 1] - b[x0]);
          value = std::max(0.0f, cur[c] - (top + ay * (bot - top)));
        }
        out[c] = value;
      }
      continue;
    }
    // General homography: exact source positions every kSegment pixels, linear in
    // between (the homography's curvature over 8 px is far below 0.01 px here), in 16.16
    // fixed point; segments whose ends both lie inside the image need no per-pixel checks.
    double sx0 = px / pw, sy0 = py / pw;
    for (int c0 = 0; c0 < window.width; c0 += kSegment) {
      const int len = std::min(kSegment, window.width - c0);
      const double ex = px + dx * len, ey = py + dy * len, ew = pw + dw * len;
      const double sx1 = ex / ew, sy1 = ey / ew;
      const bool inside = sx0 >= 0 && sy0 >= 0 && sx1 >= 0 && sy1 >= 0 && sx0 < w - 1 &&
                          sx1 < w - 1 && sy0 < hgt - 1 && sy1 < hgt - 1;
      if (inside) {
        std::int32_t fx = static_cast<std::int32_t>(sx0 * 65536.0);
        std::int32_t fy = static_cast<std::int32_t>(sy0 * 65536.0);
        const std::int32_t dfx = static_cast<std::int32_t>((sx1 - sx0) * 65536.0 / len);
        const std::int32_t dfy = static_cast<std::int32_t>((sy1 - sy0) * 65536.0 / len);
        for (int k = 0; k < len; ++k, fx += dfx, fy += dfy) {
          const int x0 = std::min(fx >> 16, w - 2), y0 = std::min(fy >> 16, hgt - 2);
          const float ax = static_cast<float>(fx & 0xffff) * (1.0f / 65536.0f);
          const float ay = static_cast<float>(fy & 0xffff) * (1.0f / 65536.0f);
          const std::uint8_t* a = previous.ptr<std::uint8_t>(y0) + x0;
          const std::uint8_t* b = a + previous.step[0];
          const float top = a[0] + ax * (a[1] - a[0]);
          const float bot = b[0] + ax * (b[1] - b[0]);
          out[c0 + k] = std::max(0.0f, cur[c0 + k] - (top + ay * (bot - top)));
        }
      } else {
        for (int k = 0; k < len; ++k) {
          const double t = static_cast<double>(k) / len;
          const double sx = sx0 + t * (sx1 - sx0), sy = sy0 + t * (sy1 - sy0);
          float value = 0.0f;
          if (sx >= 0 && sy >= 0 && sx < w - 1 && sy < hgt - 1) {
            const int x0 = static_cast<int>(sx), y0 = static_cast<int>(sy);
            const float ax = static_cast<float>(sx - x0), ay = static_cast<float>(sy - y0);
            const std::uint8_t* a = previous.ptr<std::uint8_t>(y0) + x0;
            const std::uint8_t* b = a + previous.step[0];
            const float top = a[0] + ax * (a[1] - a[0]);
            const float bot = b[0] + ax * (b[1] - b[0]);
            value = std::max(0.0f, cur[c0 + k] - (top + ay * (bot - top)));
          }
          out[c0 + k] = value;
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
