#include "hw/laser_calibration.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

namespace roughscan::hw {

std::vector<double> FindStripeColumns(const cv::Mat& bgr, const cv::Mat& background,
                                      double min_peak_levels) {
  std::vector<double> cols(static_cast<std::size_t>(bgr.rows),
                           std::numeric_limits<double>::quiet_NaN());
  const bool diff = !background.empty();
  std::vector<double> signal(static_cast<std::size_t>(bgr.cols));
  for (int r = 0; r < bgr.rows; ++r) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    const cv::Vec3b* bg = diff ? background.ptr<cv::Vec3b>(r) : nullptr;
    // Redness: red minus the laser-off red, or minus the mean of green and blue.
    int best = -1;
    double peak = -1e9;
    for (int c = 0; c < bgr.cols; ++c) {
      const double s = diff ? static_cast<double>(row[c][2]) - bg[c][2]
                            : static_cast<double>(row[c][2]) - 0.5 * (row[c][0] + row[c][1]);
      signal[static_cast<std::size_t>(c)] = s;
      if (s > peak) {
        peak = s;
        best = c;
      }
    }
    if (best < 0 || peak < min_peak_levels) continue;
    // Centroid of the connected samples above half the peak.
    double sw = 0.0, swc = 0.0;
    for (int c = best; c >= 0 && signal[static_cast<std::size_t>(c)] > 0.5 * peak; --c) {
      sw += signal[static_cast<std::size_t>(c)];
      swc += signal[static_cast<std::size_t>(c)] * c;
    }
    for (int c = best + 1; c < bgr.cols && signal[static_cast<std::size_t>(c)] > 0.5 * peak; ++c) {
      sw += signal[static_cast<std::size_t>(c)];
      swc += signal[static_cast<std::size_t>(c)] * c;
    }
    cols[static_cast<std::size_t>(r)] = swc / sw;
  }
  return cols;
}

LaserPlaneFit FitLaserPlane(const core::Calibration& head, const std::vector<StripeView>& views) {
  const core::CameraIntrinsics& k = head.camera;
  const cv::Matx33d camera_matrix(k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1);
  const cv::Mat distortion(k.distortion, true);
  const Eigen::Matrix3d robot_R_camera = head.robot_from_camera.linear();
  const Eigen::Vector3d camera_in_robot = head.robot_from_camera.translation();
  LaserPlaneFit fit;
  std::vector<Eigen::Vector3d> points;
  std::set<double> heights;
  for (const StripeView& view : views) {
    if (view.bgr.empty() || view.bgr.type() != CV_8UC3)
      throw std::runtime_error(view.name + ": not a colour image");
    if (view.bgr.cols != k.width_px || view.bgr.rows != k.height_px)
      throw std::runtime_error(view.name + ": image is " + std::to_string(view.bgr.cols) + "x" +
                               std::to_string(view.bgr.rows) + " but the camera calibration is " +
                               std::to_string(k.width_px) + "x" + std::to_string(k.height_px));
    const std::vector<double> cols = FindStripeColumns(view.bgr, view.background);
    // Pixels -> undistorted normalised rays.
    std::vector<cv::Point2d> pixels, rays;
    for (int r = 0; r < static_cast<int>(cols.size()); ++r)
      if (std::isfinite(cols[static_cast<std::size_t>(r)]))
        pixels.emplace_back(cols[static_cast<std::size_t>(r)], r);
    if (pixels.size() < 10)
      throw std::runtime_error(view.name + ": stripe found on only " +
                               std::to_string(pixels.size()) + " rows (need 10)");
    cv::undistortPoints(pixels, rays, camera_matrix, distortion);
    // Each ray meets the known plane z = h (robot frame): t = (h - c_z) / (R ray)_z.
    int used = 0;
    for (const cv::Point2d& n : rays) {
      const Eigen::Vector3d ray(n.x, n.y, 1.0);
      const double dz = (robot_R_camera * ray).z();
      if (std::abs(dz) < 1e-9) continue;
      const double t = (view.plane_height_m - camera_in_robot.z()) / dz;
      if (t <= 0) continue;
      points.push_back(t * ray);
      ++used;
    }
    fit.points_per_view.push_back(used);
    heights.insert(view.plane_height_m);
  }
  if (heights.size() < 2)
    throw std::runtime_error(
        "laser calibration: need stripe images at two or more different heights");
  // Plane through the centroid with the normal of least spread.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::MatrixXd centred(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    centred.row(static_cast<Eigen::Index>(i)) = (points[i] - centroid).transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  Eigen::Vector3d normal = svd.matrixV().col(2).normalized();
  const Eigen::Vector3d reference =
      head.lasers.empty() ? Eigen::Vector3d::UnitX() : head.lasers[0].normal_camera;
  if (normal.dot(reference) < 0) normal = -normal;
  fit.plane.normal_camera = normal;
  fit.plane.offset_m = normal.dot(centroid);
  double ss = 0.0;
  for (const auto& p : points) ss += std::pow(normal.dot(p) - fit.plane.offset_m, 2);
  fit.rms_residual_m = std::sqrt(ss / static_cast<double>(points.size()));
  fit.points = static_cast<int>(points.size());
  // Keep the head's laser source and fan direction, moved onto the fitted plane.
  if (!head.lasers.empty()) {
    const core::LaserPlane& old = head.lasers[0];
    fit.plane.source_camera =
        old.source_camera - (normal.dot(old.source_camera) - fit.plane.offset_m) * normal;
    Eigen::Vector3d ray = old.central_ray_camera - normal.dot(old.central_ray_camera) * normal;
    fit.plane.central_ray_camera = ray.norm() > 1e-9 ? ray.normalized() : old.central_ray_camera;
  }
  return fit;
}

}  // namespace roughscan::hw
