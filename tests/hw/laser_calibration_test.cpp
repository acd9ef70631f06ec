#include "hw/laser_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/hw/calibration_target.hpp"

namespace roughscan::hw {
namespace {

// A head whose laser sheet is not where the default says: tilted 4 degrees about the
// robot's z axis and 3 degrees about y, 5 mm further ahead.
core::Calibration TrueHead() {
  core::Calibration head = core::DefaultCalibration();
  const Eigen::Matrix3d robot_R_camera = head.robot_from_camera.linear();
  const Eigen::Vector3d n_robot =
      (Eigen::AngleAxisd(4.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(3.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()) *
       Eigen::Vector3d::UnitX())
          .normalized();
  const Eigen::Vector3d point_robot(0.275, 0, 0);
  core::LaserPlane& laser = head.lasers[0];
  laser.normal_camera = robot_R_camera.transpose() * n_robot;
  laser.offset_m = laser.normal_camera.dot(head.robot_from_camera.inverse() * point_robot);
  return head;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 /
         std::numbers::pi;
}

TEST(LaserCalibrationTest, FitsTheSheetFromStripesAtKnownHeights) {
  const core::Calibration truth = TrueHead();
  std::vector<StripeView> views;
  for (double h : {0.0, 0.015, 0.03, 0.045, 0.06}) {
    StripeView v;
    v.bgr = testing::RenderStripeOnPlane(truth, 0, h);
    v.plane_height_m = h;
    v.name = "h=" + std::to_string(h);
    views.push_back(v);
  }
  // The fit starts from the default head (wrong sheet, right camera).
  const core::Calibration start = core::DefaultCalibration();
  const LaserPlaneFit fit = FitLaserPlane(start, views);
  const double angle = AngleDeg(fit.plane.normal_camera, truth.lasers[0].normal_camera);
  EXPECT_LT(angle, 0.5);
  EXPECT_NEAR(fit.plane.offset_m, truth.lasers[0].offset_m, 0.001);
  EXPECT_LT(fit.rms_residual_m, 0.0005);
  EXPECT_GT(fit.points, 5 * 200);
  // The default sheet is 5 degrees off: the fit really moved.
  EXPECT_GT(AngleDeg(start.lasers[0].normal_camera, truth.lasers[0].normal_camera), 4.0);
  std::printf("laser plane normal error %.4f deg, offset error %.4f mm, rms %.4f mm, %d points\n",
              angle, 1e3 * (fit.plane.offset_m - truth.lasers[0].offset_m),
              1e3 * fit.rms_residual_m, fit.points);
}

TEST(LaserCalibrationTest, StripeColumnsMatchTheRenderedSheet) {
  // On the ground plane the true stripe column on each row is where the ray meets both
  // the plane z = 0 and the sheet; compare the peak finder with it.
  const core::Calibration head = core::DefaultCalibration();
  const cv::Mat image = testing::RenderStripeOnPlane(head, 0, 0.0);
  const std::vector<double> cols = FindStripeColumns(image, cv::Mat());
  const core::CameraIntrinsics& k = head.camera;
  // The ground line x = 0.27, z = 0 in robot frame: project its points.
  int checked = 0;
  for (double y = -0.08; y <= 0.08; y += 0.01) {
    const Eigen::Vector3d p_c = head.robot_from_camera.inverse() * Eigen::Vector3d(0.27, y, 0);
    const double u = k.fx_px * p_c.x() / p_c.z() + k.cx_px;
    const double v = k.fy_px * p_c.y() / p_c.z() + k.cy_px;
    const int row = static_cast<int>(std::lround(v));
    if (row < 0 || row >= k.height_px) continue;
    // The row's true column differs from u by the slope of the line times (row - v).
    const Eigen::Vector3d q_c =
        head.robot_from_camera.inverse() * Eigen::Vector3d(0.27, y + 1e-4, 0);
    const double du_dv =
        (k.fx_px * q_c.x() / q_c.z() + k.cx_px - u) / (k.fy_px * q_c.y() / q_c.z() + k.cy_px - v);
    EXPECT_NEAR(cols[static_cast<std::size_t>(row)], u + du_dv * (row - v), 0.05) << "row " << row;
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(LaserCalibrationTest, OneHeightIsNotEnough) {
  const core::Calibration head = core::DefaultCalibration();
  StripeView v{testing::RenderStripeOnPlane(head, 0, 0.0), cv::Mat(), 0.0, "a.png"};
  EXPECT_THROW(FitLaserPlane(head, {v, v}), std::runtime_error);
  StripeView dark{cv::Mat(240, 320, CV_8UC3, cv::Scalar(50, 50, 50)), cv::Mat(), 0.01, "dark.png"};
  try {
    FitLaserPlane(head, {v, dark});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "dark.png: stripe found on only 0 rows (need 10)");
  }
}

}  // namespace
}  // namespace roughscan::hw
