#include "core/ground_rectifier.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/ground_motion.hpp"

namespace roughscan::core {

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
  for (int r = 0; r < rows_; ++r) {
    std::uint8_t* dst = out.ptr<std::uint8_t>(r);
    for (int col = 0; col < cols_; ++col) {
      const std::size_t i = static_cast<std::size_t>(r) * cols_ + col;
      const std::uint8_t* a = base + y0_[i] * step + 3 * x0_[i];
      const std::uint8_t* b = a + step;
      const std::uint32_t wx = ax_[i], wy = ay_[i];
      // Bilinear with weights in 1/256 (ample for a SAD search).
      const std::uint32_t top = a[0] * (256 - wx) + a[3] * wx;
      const std::uint32_t bot = b[0] * (256 - wx) + b[3] * wx;
      dst[col] = static_cast<std::uint8_t>((top * (256 - wy) + bot * wy + 32768) >> 16);
    }
  }
}

}  // namespace roughscan::core
