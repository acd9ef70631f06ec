#include "core/navigation/traversability_map.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/survey/survey.hpp"

namespace roughscan::core {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(TraversabilityMapTest, PoseTransformsRoundTrip) {
  const Pose2 pose{1.0, -2.0, 30 * kDeg};
  const Eigen::Vector2d w = WorldFromRobot(pose, {1.5, 0.0});
  EXPECT_NEAR(w.x(), 1.0 + 1.5 * std::cos(30 * kDeg), 1e-12);
  EXPECT_NEAR(w.y(), -2.0 + 1.5 * std::sin(30 * kDeg), 1e-12);
  const Eigen::Vector2d r = RobotFromWorld(pose, w);
  EXPECT_NEAR(r.x(), 1.5, 1e-12);
  EXPECT_NEAR(r.y(), 0.0, 1e-12);
}

TEST(TraversabilityMapTest, SurveyWritesRegionBeliefsAtTheirGroundPositions) {
  // A mosaic split by the ground line y = 0 (robot frame): left half region 0, right 1.
  const Calibration c = DefaultCalibration();
  std::vector<SurveyView> views;
  for (double t : SurveyTilts(c, 15 * kDeg))
    views.push_back({cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)), 0, t});
  Mosaic m;
  MosaicBuilder(c).Build(views, m);
  Segmentation seg;
  seg.labels.create(m.bgr.size(), CV_32SC1);
  for (int v = 0; v < m.bgr.rows; ++v)
    for (int u = 0; u < m.bgr.cols; ++u) {
      Eigen::Vector3d p;
      seg.labels.at<std::int32_t>(v, u) = (m.GroundPoint(u, v, p) && p.y() > 0) ? 0 : 1;
    }
  seg.regions.resize(2);
  std::vector<RegionBelief> beliefs(2);
  beliefs[0].traversability = 0.9;
  beliefs[1].traversability = 0.1;
  TraversabilityMap map(-5, -5, 5, 5, {.resolution_m = 0.05, .range_m = 3.0});
  // The robot at (2, 1) facing +y: robot left (+y_robot) is world -x.
  const Pose2 pose{2.0, 1.0, 90 * kDeg};
  EXPECT_GT(map.IntegrateSurvey(m, seg, beliefs, pose), 100);
  EXPECT_NEAR(map.TraversabilityAt({1.8, 2.5}), 0.9, 1e-6);   // 1.5 m ahead, 0.2 m left
  EXPECT_NEAR(map.TraversabilityAt({2.2, 2.5}), 0.1, 1e-6);   // 0.2 m right
  EXPECT_TRUE(std::isnan(map.TraversabilityAt({2.0, 0.0})));  // behind the robot
  EXPECT_TRUE(std::isnan(map.TraversabilityAt({2.0, 4.5})));  // beyond range
  // A laser measurement overrides, and a later survey leaves measured cells alone.
  map.ObserveMeasured({1.8, 2.5}, 90 * kDeg, 0.0, 0.0);
  map.IntegrateSurvey(m, seg, beliefs, pose);
  EXPECT_NEAR(map.TraversabilityAt({1.8, 2.5}), 0.0, 1e-6);
}

TEST(TraversabilityMapTest, RosMapExportHasOrientationAndThresholds) {
  TraversabilityMap map(-1.0, -0.5, 1.0, 0.5, {.resolution_m = 0.1});
  map.ObserveMeasured({0.95, 0.45}, 0.0, 0.0, 1.0);    // top-right cell: free
  map.ObserveMeasured({-0.95, -0.45}, 0.0, 0.0, 0.0);  // bottom-left cell: occupied
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "roughscan_map_test";
  std::filesystem::create_directories(dir);
  const std::string stem = (dir / "map").string();
  map.SaveRosMap(stem);
  const cv::Mat pgm = cv::imread(stem + ".pgm", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(pgm.type(), CV_8UC1);
  ASSERT_EQ(pgm.cols, 20);
  ASSERT_EQ(pgm.rows, 10);
  EXPECT_EQ(pgm.at<std::uint8_t>(0, 19), 255);  // row 0 is the largest y
  EXPECT_EQ(pgm.at<std::uint8_t>(9, 0), 0);
  EXPECT_EQ(pgm.at<std::uint8_t>(5, 5), 205);  // unknown
  std::ifstream ys(stem + ".yaml");
  std::stringstream text;
  text << ys.rdbuf();
  EXPECT_NE(text.str().find("image: map.pgm"), std::string::npos);
  EXPECT_NE(text.str().find("resolution: 0.1"), std::string::npos);
  EXPECT_NE(text.str().find("origin: [-1, -0.5, 0.0]"), std::string::npos);
  EXPECT_NE(text.str().find("free_thresh: 0.196"), std::string::npos);
  EXPECT_NE(text.str().find("occupied_thresh: 0.65"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::core
