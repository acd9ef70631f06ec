#include "core/survey/mosaic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace roughscan::core {

namespace {

cv::Matx33d ToCv(const Eigen::Matrix3d& m) {
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m(r, c);
  return out;
}

Eigen::Matrix3d Intrinsics(double fx, double fy, double cx, double cy) {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

}  // namespace

bool Mosaic::GroundPoint(double u_px, double v_px, Eigen::Vector3d& robot_point) const {
  // Ray d = R_m K_m^-1 (u, v, 1) from the camera centre c; ground where c_z + t d_z = 0.
  const Eigen::Vector3d ray_camera((u_px - k_mosaic(0, 2)) / k_mosaic(0, 0),
                                   (v_px - k_mosaic(1, 2)) / k_mosaic(1, 1), 1.0);
  const Eigen::Vector3d d = robot_from_mosaic_camera.linear() * ray_camera;
  const Eigen::Vector3d c = robot_from_mosaic_camera.translation();
  if (d.z() >= -1e-9) return false;
  const double t = -c.z() / d.z();
  robot_point = c + t * d;
  return true;
}

bool Mosaic::PixelOf(const Eigen::Vector3d& robot_point, cv::Point2d& pixel) const {
  const Eigen::Vector3d p = robot_from_mosaic_camera.inverse() * robot_point;
  if (p.z() <= 1e-9) return false;
  pixel.x = k_mosaic(0, 0) * p.x() / p.z() + k_mosaic(0, 2);
  pixel.y = k_mosaic(1, 1) * p.y() / p.z() + k_mosaic(1, 2);
  return true;
}

MosaicBuilder::MosaicBuilder(const Calibration& calibration, const MosaicOptions& options)
    : calibration_(calibration), options_(options) {
  calibration_.Validate();
  if (options_.focal_px < 0)
    throw std::invalid_argument("MosaicOptions.focal_px must be >= 0, got " +
                                std::to_string(options_.focal_px));
  // Distance of every view pixel to the view centre: decides which view owns an overlap.
  const CameraIntrinsics& cam = calibration_.camera;
  distance_.create(cam.height_px, cam.width_px, CV_32FC1);
  for (int y = 0; y < cam.height_px; ++y)
    for (int x = 0; x < cam.width_px; ++x)
      distance_.at<float>(y, x) =
          static_cast<float>(std::hypot((x - cam.cx_px) / cam.fx_px, (y - cam.cy_px) / cam.fy_px));
}

void MosaicBuilder::Build(const std::vector<SurveyView>& views, Mosaic& mosaic) {
  if (views.empty()) throw std::invalid_argument("MosaicBuilder: no survey views");
  const CameraIntrinsics& cam = calibration_.camera;
  for (const SurveyView& v : views) {
    if (v.bgr.cols != cam.width_px || v.bgr.rows != cam.height_px || v.bgr.type() != CV_8UC3)
      throw std::invalid_argument("MosaicBuilder: view of " + std::to_string(v.bgr.cols) + "x" +
                                  std::to_string(v.bgr.rows) + " does not match the " +
                                  std::to_string(cam.width_px) + "x" +
                                  std::to_string(cam.height_px) + " CV_8UC3 calibration");
  }
  // Virtual camera: optical axis of the middle view (mean pan and tilt), upright.
  double pan = 0, tilt = 0;
  for (const SurveyView& v : views) {
    pan += v.pan_rad;
    tilt += v.tilt_rad;
  }
  pan /= views.size();
  tilt /= views.size();
  const Eigen::Isometry3d mid = RobotFromCameraAt(calibration_, pan, tilt);
  const Eigen::Vector3d axis = mid.linear().col(2);
  Eigen::Vector3d right = axis.cross(Eigen::Vector3d::UnitZ());
  if (right.norm() < 1e-6) right = -Eigen::Vector3d::UnitY();  // looking straight down
  right.normalize();
  const Eigen::Vector3d down = axis.cross(right).normalized();
  Eigen::Matrix3d robot_R_mosaic;
  robot_R_mosaic.col(0) = right;
  robot_R_mosaic.col(1) = down;
  robot_R_mosaic.col(2) = axis;
  mosaic.robot_from_mosaic_camera = Eigen::Isometry3d::Identity();
  mosaic.robot_from_mosaic_camera.linear() = robot_R_mosaic;
  mosaic.robot_from_mosaic_camera.translation() = mid.translation();

  // Homographies with a provisional principal point at 0, then the extent of all views.
  const double f = options_.focal_px > 0 ? options_.focal_px : cam.fx_px;
  const Eigen::Matrix3d k_view = Intrinsics(cam.fx_px, cam.fy_px, cam.cx_px, cam.cy_px);
  const Eigen::Matrix3d k_view_inv = k_view.inverse();
  std::vector<Eigen::Matrix3d> rotation_part;  // R_m^T R_i K^-1
  double u_lo = std::numeric_limits<double>::infinity(), v_lo = u_lo;
  double u_hi = -u_lo, v_hi = -u_lo;
  for (const SurveyView& v : views) {
    const Eigen::Matrix3d r_i = RobotFromCameraAt(calibration_, v.pan_rad, v.tilt_rad).linear();
    rotation_part.push_back(robot_R_mosaic.transpose() * r_i * k_view_inv);
    // Sample the view border to bound its footprint in the mosaic plane.
    for (int s = 0; s <= 16; ++s) {
      const double a = s / 16.0;
      const Eigen::Vector3d border[4] = {{a * (cam.width_px - 1), 0, 1},
                                         {a * (cam.width_px - 1), cam.height_px - 1.0, 1},
                                         {0, a * (cam.height_px - 1), 1},
                                         {cam.width_px - 1.0, a * (cam.height_px - 1), 1}};
      for (const Eigen::Vector3d& p : border) {
        const Eigen::Vector3d d = rotation_part.back() * p;
        if (d.z() <= 1e-6) continue;  // beyond 90 degrees from the virtual axis
        u_lo = std::min(u_lo, f * d.x() / d.z());
        u_hi = std::max(u_hi, f * d.x() / d.z());
        v_lo = std::min(v_lo, f * d.y() / d.z());
        v_hi = std::max(v_hi, f * d.y() / d.z());
      }
    }
  }
  u_lo = std::max(u_lo, -0.5 * options_.max_width_px);
  u_hi = std::min(u_hi, 0.5 * options_.max_width_px);
  v_lo = std::max(v_lo, -0.5 * options_.max_height_px);
  v_hi = std::min(v_hi, 0.5 * options_.max_height_px);
  const int width = static_cast<int>(std::ceil(u_hi - u_lo)) + 1;
  const int height = static_cast<int>(std::ceil(v_hi - v_lo)) + 1;
  const Eigen::Matrix3d k_m = Intrinsics(f, f, -std::floor(u_lo), -std::floor(v_lo));
  mosaic.k_mosaic = ToCv(k_m);

  // Warp each view; a pixel keeps the view in which it is nearest the image centre.
  mosaic.bgr.create(height, width, CV_8UC3);
  mosaic.bgr.setTo(cv::Scalar::all(0));
  mosaic.valid.create(height, width, CV_8UC1);
  mosaic.valid.setTo(0);
  best_distance_.create(height, width, CV_32FC1);
  best_distance_.setTo(std::numeric_limits<float>::infinity());
  mosaic.mosaic_from_view.clear();
  for (std::size_t i = 0; i < views.size(); ++i) {
    const cv::Matx33d h = ToCv(k_m * rotation_part[i]);
    mosaic.mosaic_from_view.push_back(h);
    cv::warpPerspective(views[i].bgr, warped_, h, mosaic.bgr.size(), cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT);
    cv::warpPerspective(distance_, warped_distance_, h, mosaic.bgr.size(), cv::INTER_NEAREST,
                        cv::BORDER_CONSTANT, cv::Scalar(std::numeric_limits<float>::infinity()));
    cv::compare(warped_distance_, best_distance_, mask_, cv::CMP_LT);
    warped_.copyTo(mosaic.bgr, mask_);
    warped_distance_.copyTo(best_distance_, mask_);
    mosaic.valid.setTo(255, mask_);
  }
}

}  // namespace roughscan::core
