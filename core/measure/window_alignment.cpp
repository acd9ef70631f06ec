#include "core/measure/window_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/measure/frame_difference.hpp"

namespace roughscan::core {

WindowAligner::WindowAligner(const cv::Rect& window, const WindowAlignmentOptions& options)
    : window_(window), options_(options) {
  if (options.range_px < 0 || options.stripe_guard_px < 0)
    throw std::invalid_argument("window alignment: range and stripe guard must be >= 0, got " +
                                std::to_string(options.range_px) + " and " +
                                std::to_string(options.stripe_guard_px));
  if (!(options.min_gain >= 0 && options.min_gain < 1))
    throw std::invalid_argument("window alignment: min_gain must be in [0, 1), got " +
                                std::to_string(options.min_gain));
  stripe_col_.assign(static_cast<std::size_t>(window.height), 0);
  prev_col_.assign(static_cast<std::size_t>(window.height), 0);
  prev_stripe_x_.assign(static_cast<std::size_t>(window.height), 0.0);
  cost_.assign(static_cast<std::size_t>(2 * options.range_px + 1), 0.0);
}

double WindowAligner::Cost(const cv::Mat& diff) const {
  std::uint64_t sum = 0, count = 0;
  const int guard = options_.stripe_guard_px;
  for (int r = 0; r < diff.rows; ++r) {
    const std::uint16_t* d = diff.ptr<std::uint16_t>(r);
    // The two stripes' columns, in order, each with its guard.
    int a = stripe_col_[static_cast<std::size_t>(r)], b = prev_col_[static_cast<std::size_t>(r)];
    if (a > b) std::swap(a, b);
    const int lo_a = std::clamp(a - guard, 0, diff.cols),
              hi_a = std::clamp(a + guard + 1, 0, diff.cols);
    const int lo_b = std::clamp(b - guard, hi_a, diff.cols),
              hi_b = std::clamp(b + guard + 1, hi_a, diff.cols);
    std::uint32_t row = 0;
    for (int c = 0; c < lo_a; ++c) row += d[c];
    for (int c = hi_a; c < lo_b; ++c) row += d[c];
    for (int c = hi_b; c < diff.cols; ++c) row += d[c];
    sum += row;
    count += static_cast<std::uint64_t>(diff.cols - (hi_a - lo_a) - (hi_b - lo_b));
  }
  return count > 0 ? static_cast<double>(sum) / (256.0 * static_cast<double>(count)) : 0.0;
}

WindowAlignment WindowAligner::Align(const cv::Mat& current, const cv::Mat& previous,
                                     Eigen::Matrix3d& prev_from_cur) {
  WindowAlignment out;
  const int range = options_.range_px;
  // The stripe's column on each row: the brightest current pixel.
  for (int r = 0; r < window_.height; ++r) {
    const std::uint8_t* row = current.ptr<std::uint8_t>(window_.y + r) + window_.x;
    stripe_col_[static_cast<std::size_t>(r)] =
        static_cast<int>(std::max_element(row, row + window_.width) - row);
  }
  // The previous stripe's column on each row: the brightest previous pixel on the row the
  // warp reads at the window's centre column.
  const double u0 = window_.x, u1 = window_.x + window_.width - 1.0;
  for (int r = 0; r < window_.height; ++r) {
    const double v = window_.y + r, uc = 0.5 * (u0 + u1);
    const double w = prev_from_cur(2, 0) * uc + prev_from_cur(2, 1) * v + prev_from_cur(2, 2);
    const double y = (prev_from_cur(1, 0) * uc + prev_from_cur(1, 1) * v + prev_from_cur(1, 2)) / w;
    const int pr = std::clamp(static_cast<int>(std::lround(y)), 0, previous.rows - 1);
    const std::uint8_t* row = previous.ptr<std::uint8_t>(pr);
    prev_stripe_x_[static_cast<std::size_t>(r)] =
        static_cast<double>(std::max_element(row, row + previous.cols) - row);
  }
  // C(s) for every integer shift, both stripes left out: the previous one at the window
  // column the shifted warp reads it from (the warp is linear along a row over a window).
  for (int s = -range; s <= range; ++s) {
    Eigen::Matrix3d shifted = prev_from_cur;
    shifted.row(0) += static_cast<double>(s) * prev_from_cur.row(2);
    for (int r = 0; r < window_.height; ++r) {
      const double v = window_.y + r;
      const auto source_x = [&](double u) {
        return (shifted(0, 0) * u + shifted(0, 1) * v + shifted(0, 2)) /
               (shifted(2, 0) * u + shifted(2, 1) * v + shifted(2, 2));
      };
      const double x0 = source_x(u0), x1 = source_x(u1);
      const double at =
          std::abs(x1 - x0) > 1e-9
              ? (prev_stripe_x_[static_cast<std::size_t>(r)] - x0) / (x1 - x0) * (u1 - u0)
              : -1e9;
      prev_col_[static_cast<std::size_t>(r)] =
          static_cast<int>(std::clamp(std::round(at), -1e6, 1e6));
    }
    RedDifference(current, previous, window_, shifted, diff_);
    cost_[static_cast<std::size_t>(s + range)] = Cost(diff_);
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
