#include "hw/laser_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace roughscan::hw {

std::vector<double> FindStripeColumns(const cv::Mat& bgr, const cv::Mat& background,
                                      double min_peak_levels,
                                      const core::StripeExtractorOptions& options) {
  const int rows = bgr.rows, cols = bgr.cols;
  const bool diff = !background.empty();
  // The stripe signal: red minus the laser-off red, or minus the mean of green and blue,
  // clipped at zero like the measurement's frame difference; and each row's peak.
  cv::Mat signal(rows, cols, CV_32FC1);
  std::vector<float> peak(static_cast<std::size_t>(rows), 0.0f);
  for (int r = 0; r < rows; ++r) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    const cv::Vec3b* bg = diff ? background.ptr<cv::Vec3b>(r) : nullptr;
    float* out = signal.ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      const float s = diff ? static_cast<float>(row[c][2]) - static_cast<float>(bg[c][2])
                           : static_cast<float>(row[c][2]) - 0.5f * (row[c][0] + row[c][1]);
      out[c] = std::max(s, 0.0f);
      peak[static_cast<std::size_t>(r)] = std::max(peak[static_cast<std::size_t>(r)], out[c]);
    }
  }
  // The measurement's extractor on it (core/measure/stripe_extractor.hpp).
  std::vector<double> col_px(static_cast<std::size_t>(rows));
  std::vector<float> confidence(static_cast<std::size_t>(rows));
  core::ExtractStripe(signal, 0, options, col_px, confidence);
  // Rows whose peak is too weak to be the stripe have none.
  for (int r = 0; r < rows; ++r)
    if (peak[static_cast<std::size_t>(r)] < min_peak_levels)
      col_px[static_cast<std::size_t>(r)] = std::numeric_limits<double>::quiet_NaN();
  return col_px;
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
  // Plane through the centroid with the normal of least spread: the eigenvector of the
  // smallest eigenvalue of the 3x3 scatter S = sum (p - c)(p - c)^T (the last right singular
  // vector of the centred points; OpenCV's symmetric solver, about a second of compile time
  // where Eigen's JacobiSVD of a dynamic matrix took twenty).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  cv::Matx33d scatter = cv::Matx33d::zeros();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - centroid;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) scatter(i, j) += d[i] * d[j];
  }
  cv::Matx31d eigenvalues;
  cv::Matx33d eigenvectors;  // rows, in descending order of eigenvalue
  cv::eigen(scatter, eigenvalues, eigenvectors);
  Eigen::Vector3d normal =
      Eigen::Vector3d(eigenvectors(2, 0), eigenvectors(2, 1), eigenvectors(2, 2)).normalized();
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
