#include "core/measure/ground_motion.hpp"

#include <cmath>

namespace roughscan::core {

GroundMotion::GroundMotion(const Calibration& c, double pan_rad, double tilt_rad) {
  k_ << c.camera.fx_px, 0, c.camera.cx_px, 0, c.camera.fy_px, c.camera.cy_px, 0, 0, 1;
  k_inv_ = k_.inverse();
  robot_from_camera_ = RobotFromCameraAt(c, pan_rad, tilt_rad);
  normal_camera_ = robot_from_camera_.linear().transpose() * Eigen::Vector3d::UnitZ();
  offset_m_ = -robot_from_camera_.translation().z();
}

bool GroundMotion::BackProject(double u_px, double v_px, Eigen::Vector3d& ground) const {
  const Eigen::Vector3d ray = k_inv_ * Eigen::Vector3d(u_px, v_px, 1.0);
  const double denom = normal_camera_.dot(ray);
  if (std::abs(denom) < 1e-12) return false;
  const double s = offset_m_ / denom;
  if (!(s > 0)) return false;
  ground = robot_from_camera_ * (s * ray);
  return true;
}

bool GroundMotion::Project(const Eigen::Vector3d& robot, Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d p = k_ * (robot_from_camera_.inverse() * robot);
  if (!(p.z() > 1e-12)) return false;
  pixel = p.head<2>() / p.z();
  return true;
}

bool GroundMotion::GroundShift(const Eigen::Vector2d& pixel, const Eigen::Vector2d& shift,
                               Eigen::Vector3d& t) const {
  Eigen::Vector3d now, before;
  if (!BackProject(pixel.x(), pixel.y(), now) ||
      !BackProject(pixel.x() + shift.x(), pixel.y() + shift.y(), before))
    return false;
  t = now - before;
  return true;
}

Eigen::Matrix3d GroundMotion::PrevFromCur(const Eigen::Vector3d& t) const {
  const Eigen::Vector3d delta = -(robot_from_camera_.linear().transpose() * t);
  const Eigen::Matrix3d m =
      Eigen::Matrix3d::Identity() + delta * normal_camera_.transpose() / offset_m_;
  return k_ * m * k_inv_;
}

Eigen::Vector2d GroundMotion::ImageShift(const Eigen::Vector2d& prev_pixel,
                                         const Eigen::Vector3d& t) const {
  Eigen::Vector3d before;
  Eigen::Vector2d now;
  if (!BackProject(prev_pixel.x(), prev_pixel.y(), before) || !Project(before + t, now))
    return Eigen::Vector2d(std::nan(""), std::nan(""));
  return now - prev_pixel;
}

Eigen::Vector2d GroundMotion::PixelsPerMetreForward(const Eigen::Vector2d& pixel) const {
  const double step_m = 1e-3;
  return ImageShift(pixel, Eigen::Vector3d(-step_m, 0, 0)) / step_m;
}

}  // namespace roughscan::core
