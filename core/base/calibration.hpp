// Geometry of the sensor head: pinhole camera, laser plane(s), and where the camera sits
// on the robot. The simulator renders with it and the core triangulates with it, so a run
// with the shipped file is perfectly calibrated; a user swaps in `roughscan calibrate`
// output for a real head.
//
// Frames (docs/design.md naming: a_from_b maps coordinates in b to coordinates in a):
//   camera: OpenCV convention, x right (image columns), y down (image rows), z optical axis.
//   robot:  x forward, y left, z up; origin on the nominal ground plane below the camera.
//   docs/geometry.md derives the default numbers.
// The default head (DefaultCalibration) has the camera rolled so that image columns run
// along the direction of travel and image rows across it: the laser stripe, perpendicular
// to travel, then crosses every row, and its column on each row encodes the height.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace roughscan::core {

struct CameraIntrinsics {
  int width_px = 320;
  int height_px = 240;
  double fx_px = 450.0;
  double fy_px = 450.0;
  double cx_px = 159.5;
  double cy_px = 119.5;
  // OpenCV distortion (k1, k2, p1, p2, k3); zeros for the paper's camera.
  std::vector<double> distortion = {0, 0, 0, 0, 0};
};

// A plane of laser light in camera coordinates: points X with normal.dot(X) == offset_m.
struct LaserPlane {
  Eigen::Vector3d normal_camera{1, 0, 0};  // unit length
  double offset_m = 0.0;
  // Where the light comes from (camera frame, on the plane) and the fan's central ray
  // (unit, in the plane). The core does not need them; the simulator lights with them.
  Eigen::Vector3d source_camera{0, 0, 0};
  Eigen::Vector3d central_ray_camera{0, 0, 1};
};

struct Calibration {
  CameraIntrinsics camera;
  std::vector<LaserPlane> lasers{LaserPlane{}};  // one per stripe, at pan = tilt = 0
  // Camera pose on the robot at pan = tilt = 0 (the measuring pose).
  Eigen::Isometry3d robot_from_camera = Eigen::Isometry3d::Identity();
  // Pan/tilt: camera pose at angles (pan, tilt) is
  //   robot_from_ptu_base * Rz(pan) * Ry(-tilt) * ptu_from_camera
  // with ptu_from_camera = robot_from_ptu_base^-1 * robot_from_camera at zero angles.
  Eigen::Isometry3d robot_from_ptu_base = Eigen::Isometry3d::Identity();

  // Throws std::invalid_argument naming the field when the geometry is unusable.
  void Validate() const;
};

// The default head, chosen so that one pixel of stripe displacement is about 1.2 mm of
// height as in the paper (§3.1): camera 0.27 m above ground looking 45 degrees down at a
// vertical laser plane 0.27 m ahead of it. `stripes` parallel planes are spaced
// `stripe_spacing_m` apart along the travel direction, the first `laser_ahead_m` ahead of
// the camera (the camera keeps its pose: only where its view meets the planes changes).
// `camera_height_m` and `camera_down_rad` (the optical axis below horizontal) move the
// camera for studies of the head's geometry (docs/roughness.md, "Occlusion bias"); the
// laser sources stay 0.5 m above the ground.
inline constexpr double kDefaultCameraHeightM = 0.27;  // docs/geometry.md: 1.2 mm per pixel
inline constexpr double kDefaultCameraDownRad = 0.25 * 3.14159265358979323846;  // 45 degrees
Calibration DefaultCalibration(int width_px = 320, int height_px = 240, double focal_px = 450.0,
                               int stripes = 1, double stripe_spacing_m = 0.08,
                               double laser_ahead_m = 0.27,
                               double camera_height_m = kDefaultCameraHeightM,
                               double camera_down_rad = kDefaultCameraDownRad);

// Reads/writes a calibration YAML (OpenCV FileStorage; see docs/hardware.md, "Calibration"). Load
// throws std::runtime_error naming the file and the missing or bad field.
Calibration LoadCalibration(const std::string& path);
void SaveCalibration(const std::string& path, const Calibration& calibration);

// Camera pose on the robot at the given pan/tilt angles.
Eigen::Isometry3d RobotFromCameraAt(const Calibration& calibration, double pan_rad,
                                    double tilt_rad);

}  // namespace roughscan::core
