// Stripe pixels to metres (the paper, §3.1). For image row v and sub-pixel stripe column u:
//   exact   the camera ray through the (undistorted) pixel meets the laser plane
//           n . X = d (camera frame) at X = (d / n . r) r, r = K^-1 (u, v, 1); the point in
//           the robot frame gives lateral = y, height = z.
//   linear  the paper's small-angle model: the stripe's displacement from where the plane
//           meets flat ground on that row is proportional to the height,
//           height = (u - u_ground(v)) * dz/du(v),  lateral = y_ground(v),
//           with u_ground, dz/du and y_ground taken from the exact model at height 0.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "core/base/calibration.hpp"
#include "core/base/choice.hpp"

namespace roughscan::core {

// processing.triangulation: exact ray/plane intersection or the small-angle linear model.
enum class TriangulationMode { kExact, kLinear };
inline constexpr ChoiceTable<TriangulationMode, 2> kTriangulationModeNames{
    {{TriangulationMode::kExact, "exact"}, {TriangulationMode::kLinear, "linear"}}};
constexpr const auto& ChoiceNames(TriangulationMode) { return kTriangulationModeNames; }

class Triangulator {
 public:
  // One laser plane (`stripe` indexes calibration.lasers) at the pan/tilt pose.
  Triangulator(const Calibration& calibration, int stripe, TriangulationMode mode,
               double pan_rad = 0.0, double tilt_rad = 0.0);

  // Robot-frame lateral position and height of the stripe point at (row, col_px); false
  // (and NaN) when the ray is parallel to the plane or meets it behind the camera.
  bool ToRobot(int row, double col_px, double& lateral_m, double& height_m) const;

  // The exact model's robot-frame point (x forward, y left, z up).
  bool ExactPoint(double row, double col_px, Eigen::Vector3d& robot) const;

  // Column where the plane's points at robot height `height_m` appear on `row`, found by
  // bisection over [-width, 2 width); NaN when that height is not seen on the row.
  double ColumnForHeight(int row, double height_m) const;

  // ColumnForHeight(row, heights_m[i]) into columns_m[i] for every i, bit for bit, with one
  // coarse scan of the row for all the heights (the scan's points do not depend on the
  // height; columns.size() must equal heights_m.size()).
  void ColumnsForHeights(int row, std::span<const double> heights_m,
                         std::span<double> columns) const;

  // ColumnForHeight(row, 0), tabulated at construction (NaN: height 0 not seen on the row).
  // GroundColumn is that column where the linear model's tables exist, NaN elsewhere.
  double ColumnForHeightZero(int row) const { return u_zero_[row]; }

  // Linear-mode tables (per row): ground column, height per pixel, lateral at the ground.
  double GroundColumn(int row) const { return u_ground_[row]; }
  double HeightPerPixel(int row) const { return dz_du_[row]; }

 private:
  Eigen::Vector3d Undistorted(double u, double v) const;  // normalised ray (x, y, 1)

  CameraIntrinsics camera_;
  bool distorted_ = false;
  Eigen::Vector3d normal_;
  double offset_m_ = 0.0;
  Eigen::Isometry3d robot_from_camera_;
  TriangulationMode mode_;
  std::vector<double> u_zero_, u_ground_, dz_du_, y_ground_;
};

}  // namespace roughscan::core
