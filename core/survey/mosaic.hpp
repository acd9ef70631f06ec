// A mosaic of the survey views (paper §4.1, Fig. 5a). The pan/tilt unit turns the camera
// about its optical centre, so views taken at known angles are related by pure rotations:
// a robot-frame direction d appears at pixel p_i ~ K R_i^T d in view i (R_i = robot_R_camera
// at that view's angles), and at p_m ~ K_m R_m^T d in the mosaic's virtual camera, so
//   mosaic_from_view_i = K_m R_m^T R_i K^-1        (a homography; OpenCV warpPerspective).
// The virtual camera looks along the middle view's optical axis and is upright: mosaic
// columns run to the robot's right and rows downward, so the ground just measured is at
// the bottom and the far field at the top, as in the paper's figure. Each mosaic pixel
// takes the view in which it lies nearest that view's image centre.
// Flat earth (§4.2): GroundPoint intersects a mosaic pixel's ray with the plane z = 0 of
// the robot frame.
#pragma once

#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"

namespace roughscan::core {

struct SurveyView {
  cv::Mat bgr;  // CV_8UC3
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};

struct MosaicOptions {
  double focal_px = 0.0;    // virtual focal length; 0: the camera's fx
  int max_width_px = 2000;  // the extent is clipped to this size around the middle view
  int max_height_px = 2000;
};

struct Mosaic {
  cv::Mat bgr;           // CV_8UC3
  cv::Mat valid;         // CV_8UC1, 255 where some view covers the pixel
  cv::Matx33d k_mosaic;  // virtual intrinsics
  Eigen::Isometry3d robot_from_mosaic_camera = Eigen::Isometry3d::Identity();
  std::vector<cv::Matx33d> mosaic_from_view;  // one homography per view

  // Robot-frame point where the ray of mosaic pixel (u, v) meets the ground plane z = 0;
  // false when the ray does not descend (at or above the horizon).
  bool GroundPoint(double u_px, double v_px, Eigen::Vector3d& robot_point) const;
  // Mosaic pixel of a robot-frame point; false when it is behind the virtual camera.
  bool PixelOf(const Eigen::Vector3d& robot_point, cv::Point2d& pixel) const;
};

// Builds mosaics; keeps its warp buffers between calls.
class MosaicBuilder {
 public:
  explicit MosaicBuilder(const Calibration& calibration, const MosaicOptions& options = {});
  // Throws std::invalid_argument when there is no view or a view's size differs from the
  // calibration's image size.
  void Build(const std::vector<SurveyView>& views, Mosaic& mosaic);

 private:
  Calibration calibration_;
  MosaicOptions options_;
  cv::Mat warped_, distance_, warped_distance_, best_distance_, mask_;
};

}  // namespace roughscan::core
