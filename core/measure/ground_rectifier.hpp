// A bird's-eye resampling of the ground around one point: a grid of square cells on the
// nominal ground plane z = 0 (robot frame; grid columns along x, forward; rows along y,
// left), each filled by bilinear interpolation of one image channel at the pixel where the
// camera sees that ground point. In this view a translation of the ground is a pure shift
// of the grid — perspective no longer stretches the texture patch between frames — so the
// SAD search of core/motion_estimator.hpp measures the robot's travel directly, in cells.
// The pixel positions and weights are computed once; Rectify is a gather, no allocation.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"

namespace roughscan::core {

class GroundRectifier {
 public:
  // `centre_m`: robot-frame ground point (x, y) at the grid centre; `cell_m`: cell side;
  // `cols` cells along x, `rows` along y. Throws std::invalid_argument when a cell's
  // pixel falls outside the image.
  GroundRectifier(const Calibration& calibration, Eigen::Vector2d centre_m, double cell_m, int cols,
                  int rows);

  // Fills `out` (CV_8UC1, rows x cols; allocated on the first call only) from channel
  // `channel` of the 8-bit BGR `image`.
  void Rectify(const cv::Mat& bgr, int channel, cv::Mat& out) const;

  // Ground point (robot frame, z = 0) of cell (col, row).
  Eigen::Vector2d CellCentre(double col, double row) const;
  // Image bounding box of all the cells' pixels.
  const cv::Rect& image_footprint() const { return footprint_; }
  double cell_m() const { return cell_m_; }
  cv::Size size() const { return {cols_, rows_}; }

 private:
  Eigen::Vector2d centre_m_;
  double cell_m_;
  int cols_, rows_;
  cv::Size image_size_;
  cv::Rect footprint_;
  std::vector<int> x0_, y0_;            // top-left source pixel per cell
  std::vector<std::uint16_t> ax_, ay_;  // bilinear weights of the right / lower pixel, /256
};

}  // namespace roughscan::core
