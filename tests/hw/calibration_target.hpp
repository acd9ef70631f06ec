// Calibration images with known truth, rendered analytically through the pinhole model of
// core::Calibration (exact ray/plane intersection, box-filtered over a grid of
// sub-pixel samples, like a sensor pixel integrating light):
//   - a chessboard on a plane at a known pose (for `roughscan calibrate camera`);
//   - the laser stripe on a flat horizontal plane at a known height (for `roughscan
//     calibrate laser`), with a Gaussian stripe cross-section of known thickness.
// The tests of hw/camera_calibration and hw/laser_calibration compare the fits with the
// geometry these were rendered from. A test helper (core geometry only, no simulator):
// hw and its tests depend on no sim/ source.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"

namespace roughscan::hw::testing {

struct ChessboardTarget {
  int inner_cols = 9;       // inner corners along the board's x
  int inner_rows = 6;       // inner corners along the board's y
  double square_m = 0.015;  // edge of one square
  double margin_m = 0.015;  // white border around the squares
};

// Board frame: the first inner corner at the origin, x along the columns, y along the
// rows, the board in z = 0. Returns the inner corners in that frame, row by row (the
// order cv::findChessboardCorners reports them for an upright view).
std::vector<cv::Point3f> ChessboardCorners(const ChessboardTarget& board);

// A grey (level 128) background with the board in front of it. `supersample`^2 samples per
// pixel; the image is CV_8UC3 with black squares at level 20 and white at 235.
cv::Mat RenderChessboard(const core::CameraIntrinsics& camera,
                         const Eigen::Isometry3d& camera_from_board, const ChessboardTarget& board,
                         int supersample = 4);

struct StripeTargetOptions {
  double ambient_level = 60.0;       // grey level of the plane without the laser
  double stripe_peak_level = 150.0;  // added to red at the centre of the stripe
  double stripe_sigma_m = 0.0015;    // Gaussian half-thickness of the light sheet
  int supersample = 4;
};

// The plane z = height_m of the robot frame (calibration.robot_from_camera at pan = tilt =
// 0) lit by laser plane `laser` of `calibration`; pixels whose ray misses the plane stay
// black. Distortion is not applied (the rendered camera is an ideal pinhole).
cv::Mat RenderStripeOnPlane(const core::Calibration& calibration, int laser, double height_m,
                            const StripeTargetOptions& options = {});

}  // namespace roughscan::hw::testing
