// The calibration YAML written by `roughscan calibrate` must be readable by OpenCV's
// FileStorage, by a ROS camera_info reader (yaml-cpp, the layout of
// camera_calibration_parsers) and by core::LoadCalibration.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"

namespace roughscan::hw {
namespace {

TEST(CalibrationFileTest, RosOpenCvAndRoughscanReadersAgree) {
  core::Calibration c = core::DefaultCalibration();
  c.camera.fx_px = 451.25;
  c.camera.fy_px = 449.5;
  c.camera.cx_px = 161.2;
  c.camera.distortion = {-0.05, 0.01, 0.001, -0.002, 0};
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("roughscan_calib_" + std::to_string(::getpid()) + ".yaml"))
                               .string();
  core::SaveCalibration(path, c);

  // ROS camera_info reader: the keys and shapes camera_calibration_parsers expects.
  const YAML::Node ros = YAML::LoadFile(path);
  EXPECT_EQ(ros["image_width"].as<int>(), 320);
  EXPECT_EQ(ros["image_height"].as<int>(), 240);
  EXPECT_EQ(ros["camera_name"].as<std::string>(), "roughscan");
  EXPECT_EQ(ros["camera_matrix"]["rows"].as<int>(), 3);
  EXPECT_EQ(ros["camera_matrix"]["data"].size(), 9u);
  EXPECT_DOUBLE_EQ(ros["camera_matrix"]["data"][0].as<double>(), 451.25);
  EXPECT_DOUBLE_EQ(ros["camera_matrix"]["data"][2].as<double>(), 161.2);
  EXPECT_EQ(ros["distortion_model"].as<std::string>(), "plumb_bob");
  EXPECT_EQ(ros["distortion_coefficients"]["cols"].as<int>(), 5);
  EXPECT_DOUBLE_EQ(ros["distortion_coefficients"]["data"][0].as<double>(), -0.05);
  EXPECT_EQ(ros["rectification_matrix"]["data"].size(), 9u);
  EXPECT_EQ(ros["projection_matrix"]["rows"].as<int>(), 3);
  EXPECT_EQ(ros["projection_matrix"]["cols"].as<int>(), 4);
  EXPECT_DOUBLE_EQ(ros["projection_matrix"]["data"][5].as<double>(), 449.5);

  // OpenCV FileStorage.
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 320);
  std::vector<double> k;
  fs["camera_matrix"]["data"] >> k;
  ASSERT_EQ(k.size(), 9u);
  EXPECT_DOUBLE_EQ(k[4], 449.5);
  EXPECT_EQ(fs["lasers"].size(), 1u);

  // The pipeline's loader: exact round trip.
  const core::Calibration back = core::LoadCalibration(path);
  EXPECT_EQ(back.camera.fx_px, 451.25);
  EXPECT_EQ(back.camera.distortion, c.camera.distortion);
  EXPECT_TRUE(back.lasers[0].normal_camera.isApprox(c.lasers[0].normal_camera, 1e-15));
  EXPECT_DOUBLE_EQ(back.lasers[0].offset_m, c.lasers[0].offset_m);
  EXPECT_TRUE(back.robot_from_camera.matrix().isApprox(c.robot_from_camera.matrix(), 1e-15));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace roughscan::hw
