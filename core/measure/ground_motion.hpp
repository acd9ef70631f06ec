// Flat-ground geometry of the camera at one pan/tilt pose: back-projection of pixels onto
// the nominal ground plane z = 0 (robot frame), and the image motion that a translation of
// the ground implies. Used to turn the texture patch's measured shift into the shift at
// any other pixel (perspective makes it vary across the image) and into the homography the
// frame difference warps with.
//   Ground plane in camera coordinates: n_c . X = d,  n_c = R_rc^T e_z,  d = -e_z . T_rc.
//   A ground point at X now was at X + delta before (delta = -R_rc^T t for a ground motion t
//   in the robot frame), and X + delta = (I + delta n_c^T / d) X on the plane, so
//   prev_from_cur = K (I + delta n_c^T / d) K^-1.
// Lens distortion is ignored here (the shift and warp are local); triangulation handles it.
#pragma once

#include <Eigen/Geometry>

#include "core/base/calibration.hpp"

namespace roughscan::core {

class GroundMotion {
 public:
  GroundMotion(const Calibration& calibration, double pan_rad = 0.0, double tilt_rad = 0.0);

  // Robot-frame ground point seen at pixel (u, v); false when the ray does not reach the
  // ground in front of the camera.
  bool BackProject(double u_px, double v_px, Eigen::Vector3d& ground) const;
  // Pixel of a robot-frame point; false when behind the camera.
  bool Project(const Eigen::Vector3d& robot, Eigen::Vector2d& pixel) const;

  // The ground translation t (robot frame; ground points move by t between the frames)
  // for which the point seen at `pixel` now was at `pixel + shift` in the previous frame.
  bool GroundShift(const Eigen::Vector2d& pixel, const Eigen::Vector2d& shift,
                   Eigen::Vector3d& t) const;
  // Homography from a current pixel to the same ground point's previous pixel.
  Eigen::Matrix3d PrevFromCur(const Eigen::Vector3d& t) const;
  // Image displacement (current - previous) of the ground point seen at `prev_pixel` in
  // the previous frame.
  Eigen::Vector2d ImageShift(const Eigen::Vector2d& prev_pixel, const Eigen::Vector3d& t) const;
  // Image displacement (pixels per metre) of the ground at `pixel` per metre of forward
  // robot motion (ground moving by -x): the travel direction as seen in the image.
  Eigen::Vector2d PixelsPerMetreForward(const Eigen::Vector2d& pixel) const;

 private:
  Eigen::Matrix3d k_, k_inv_;
  Eigen::Isometry3d robot_from_camera_;
  Eigen::Vector3d normal_camera_;
  double offset_m_;
};

}  // namespace roughscan::core
