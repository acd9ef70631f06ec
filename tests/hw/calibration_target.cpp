#include "tests/hw/calibration_target.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace roughscan::hw::testing {

namespace {

// Camera-frame ray direction through image point (u, v) of an ideal pinhole.
Eigen::Vector3d RayThrough(const core::CameraIntrinsics& k, double u, double v) {
  return Eigen::Vector3d((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0);
}

unsigned char ToByte(double v) {
  return static_cast<unsigned char>(std::lround(std::clamp(v, 0.0, 255.0)));
}

}  // namespace

std::vector<cv::Point3f> ChessboardCorners(const ChessboardTarget& board) {
  std::vector<cv::Point3f> corners;
  for (int r = 0; r < board.inner_rows; ++r)
    for (int c = 0; c < board.inner_cols; ++c)
      corners.emplace_back(static_cast<float>(c * board.square_m),
                           static_cast<float>(r * board.square_m), 0.0f);
  return corners;
}

cv::Mat RenderChessboard(const core::CameraIntrinsics& camera,
                         const Eigen::Isometry3d& camera_from_board, const ChessboardTarget& board,
                         int supersample) {
  if (supersample < 1) throw std::invalid_argument("supersample must be >= 1");
  // The board plane in camera coordinates: points X with n.X = d.
  const Eigen::Vector3d n = camera_from_board.linear().col(2);
  const Eigen::Vector3d origin = camera_from_board.translation();
  const double d = n.dot(origin);
  const Eigen::Isometry3d board_from_camera = camera_from_board.inverse();
  // Squares: the inner corners are at integer multiples of square_m, so the squares run
  // from -1 to inner_cols (columns) and -1 to inner_rows (rows) in square units.
  const double x0 = -board.square_m, x1 = board.inner_cols * board.square_m;
  const double y0 = -board.square_m, y1 = board.inner_rows * board.square_m;
  cv::Mat image(camera.height_px, camera.width_px, CV_8UC3);
  const double inv = 1.0 / (supersample * supersample);
  for (int v = 0; v < camera.height_px; ++v) {
    for (int u = 0; u < camera.width_px; ++u) {
      double sum = 0.0;
      // Box filter over the pixel: sample offsets (k + 0.5) / S - 0.5.
      for (int sv = 0; sv < supersample; ++sv) {
        for (int su = 0; su < supersample; ++su) {
          const double pu = u + (su + 0.5) / supersample - 0.5;
          const double pv = v + (sv + 0.5) / supersample - 0.5;
          const Eigen::Vector3d ray = RayThrough(camera, pu, pv);
          const double denom = n.dot(ray);
          double level = 128.0;  // background
          if (std::abs(denom) > 1e-12) {
            const double t = d / denom;
            if (t > 0) {
              const Eigen::Vector3d p = board_from_camera * (t * ray);
              const double bx = p.x(), by = p.y();
              if (bx >= x0 - board.margin_m && bx <= x1 + board.margin_m &&
                  by >= y0 - board.margin_m && by <= y1 + board.margin_m) {
                level = 235.0;
                if (bx >= x0 && bx < x1 && by >= y0 && by < y1) {
                  const long i = static_cast<long>(std::floor(bx / board.square_m));
                  const long j = static_cast<long>(std::floor(by / board.square_m));
                  if (((i + j) & 1L) == 0) level = 20.0;
                }
              }
            }
          }
          sum += level;
        }
      }
      const unsigned char b = ToByte(sum * inv);
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(b, b, b);
    }
  }
  return image;
}

cv::Mat RenderStripeOnPlane(const core::Calibration& calibration, int laser, double height_m,
                            const StripeTargetOptions& options) {
  if (laser < 0 || laser >= static_cast<int>(calibration.lasers.size()))
    throw std::invalid_argument("laser index " + std::to_string(laser) + " out of range");
  if (options.supersample < 1) throw std::invalid_argument("supersample must be >= 1");
  const core::CameraIntrinsics& k = calibration.camera;
  const core::LaserPlane& plane = calibration.lasers[static_cast<std::size_t>(laser)];
  const Eigen::Matrix3d robot_R_camera = calibration.robot_from_camera.linear();
  const Eigen::Vector3d camera_in_robot = calibration.robot_from_camera.translation();
  const int s = options.supersample;
  const double inv = 1.0 / (s * s);
  const double two_sigma2 = 2.0 * options.stripe_sigma_m * options.stripe_sigma_m;
  cv::Mat image(k.height_px, k.width_px, CV_8UC3);
  for (int v = 0; v < k.height_px; ++v) {
    for (int u = 0; u < k.width_px; ++u) {
      double red = 0.0, grey = 0.0;
      for (int sv = 0; sv < s; ++sv) {
        for (int su = 0; su < s; ++su) {
          const Eigen::Vector3d ray_c =
              RayThrough(k, u + (su + 0.5) / s - 0.5, v + (sv + 0.5) / s - 0.5);
          // Hit of the camera ray with z = height in the robot frame, back in camera
          // coordinates: X_c = t * ray_c with t = (h - c_z) / (R ray_c)_z.
          const double dz = (robot_R_camera * ray_c).z();
          if (std::abs(dz) < 1e-12) continue;
          const double t = (height_m - camera_in_robot.z()) / dz;
          if (t <= 0) continue;
          const Eigen::Vector3d x_c = t * ray_c;
          // Distance of the lit point from the light sheet; Gaussian cross-section.
          const double dist = plane.normal_camera.dot(x_c) - plane.offset_m;
          grey += options.ambient_level;
          red += options.ambient_level +
                 options.stripe_peak_level * std::exp(-dist * dist / two_sigma2);
        }
      }
      const unsigned char g = ToByte(grey * inv);
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(g, g, ToByte(red * inv));
    }
  }
  return image;
}

}  // namespace roughscan::hw::testing
