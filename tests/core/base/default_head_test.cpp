// The default head's camera pose (core::DefaultCalibration, docs/geometry.md): at the
// defaults the documented 45-degree rotation 0.27 m up; with sensor.camera.height_m and
// look_down_deg a rigid pose whose optical axis meets the ground where trigonometry says,
// with image columns still running forward and the laser planes where they were.
#include <gtest/gtest.h>

#include <cmath>

#include "core/base/calibration.hpp"
#include "core/base/math.hpp"
#include "core/base/sensor_description.hpp"

namespace roughscan::core {
namespace {

TEST(DefaultHeadTest, DefaultCameraIsTheDocumentedFortyFiveDegreePose) {
  const Calibration c = DefaultCalibration();
  const double s = std::sqrt(0.5);
  Eigen::Matrix3d want;
  want.col(0) = Eigen::Vector3d(s, 0, s);
  want.col(1) = Eigen::Vector3d(0, -1, 0);
  want.col(2) = Eigen::Vector3d(s, 0, -s);
  EXPECT_LT((c.robot_from_camera.linear() - want).norm(), 1e-15);
  EXPECT_LT((c.robot_from_camera.translation() - Eigen::Vector3d(0, 0, 0.27)).norm(), 1e-15);
  // The description's defaults give the same head.
  const Calibration d = DefaultCalibrationFor(SensorDescription{});
  EXPECT_LT((d.robot_from_camera.matrix() - c.robot_from_camera.matrix()).norm(), 1e-15);
}

TEST(DefaultHeadTest, MovedCameraLooksDownAtTheGivenAngleFromTheGivenHeight) {
  SensorDescription sensor;
  sensor.camera.height_m = 0.40;
  sensor.camera.look_down_deg = 58.0;
  sensor.laser.ahead_m = 0.25;
  const Calibration c = DefaultCalibrationFor(sensor);
  const Eigen::Matrix3d r = c.robot_from_camera.linear();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  // The optical axis z_c from (0, 0, h) meets z = 0 at x = h / tan(58 deg).
  const Eigen::Vector3d origin = c.robot_from_camera.translation();
  const Eigen::Vector3d axis = r.col(2);
  EXPECT_NEAR(origin.z(), 0.40, 1e-15);
  const double t = -origin.z() / axis.z();
  EXPECT_NEAR(origin.x() + t * axis.x(), 0.40 / std::tan(DegToRad(58.0)), 1e-12);
  EXPECT_NEAR(origin.y() + t * axis.y(), 0.0, 1e-15);
  // Image columns (x_c) still run forward, rows (y_c) across to the right.
  EXPECT_GT(r.col(0).x(), 0.0);
  EXPECT_LT((r.col(1) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
  // The laser plane stays x = 0.25 m in the robot frame: a point on it, taken to the camera
  // frame, satisfies the plane's equation there.
  const Eigen::Vector3d on_plane_robot(0.25, 0.03, -0.01);
  const Eigen::Vector3d on_plane_camera = c.robot_from_camera.inverse() * on_plane_robot;
  EXPECT_NEAR(c.lasers[0].normal_camera.dot(on_plane_camera), c.lasers[0].offset_m, 1e-12);
}

}  // namespace
}  // namespace roughscan::core
