#include "core/survey/mosaic.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "core/survey/survey.hpp"

namespace roughscan::core {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Renders the flat ground z = 0 with a checkerboard (10 cm squares) as the camera at
// (pan, tilt) sees it: an independent, analytic view to mosaic.
cv::Mat RenderGround(const Calibration& c, double pan, double tilt) {
  const Eigen::Isometry3d robot_from_camera = RobotFromCameraAt(c, pan, tilt);
  cv::Mat img(c.camera.height_px, c.camera.width_px, CV_8UC3, cv::Scalar(255, 200, 150));
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const Eigen::Vector3d ray((u - c.camera.cx_px) / c.camera.fx_px,
                                (v - c.camera.cy_px) / c.camera.fy_px, 1.0);
      const Eigen::Vector3d d = robot_from_camera.linear() * ray;
      if (d.z() >= 0) continue;  // sky
      const Eigen::Vector3d p =
          robot_from_camera.translation() - robot_from_camera.translation().z() / d.z() * d;
      const bool dark =
          (static_cast<int>(std::floor(p.x() / 0.1)) + static_cast<int>(std::floor(p.y() / 0.1))) &
          1;
      img.at<cv::Vec3b>(v, u) = dark ? cv::Vec3b(40, 60, 80) : cv::Vec3b(160, 190, 210);
    }
  return img;
}

TEST(MosaicTest, SurveyTiltsRunFromMeasuringPoseToHorizontal) {
  const Calibration c = DefaultCalibration();
  const std::vector<double> tilts = SurveyTilts(c, 15 * kDeg);
  ASSERT_EQ(tilts.size(), 4u);  // 0, 15, 30, 45 degrees: the default head looks 45 down
  EXPECT_NEAR(tilts[1], 15 * kDeg, 1e-12);
  EXPECT_NEAR(tilts.back(), 45 * kDeg, 1e-9);
  const Eigen::Vector3d axis = RobotFromCameraAt(c, 0, tilts.back()).linear().col(2);
  EXPECT_NEAR(axis.z(), 0.0, 1e-9);
}

TEST(MosaicTest, MosaicOfGroundViewsMatchesTheGroundItShows) {
  const Calibration c = DefaultCalibration();
  std::vector<SurveyView> views;
  for (double t : SurveyTilts(c, 15 * kDeg)) views.push_back({RenderGround(c, 0, t), 0, t});
  Mosaic m;
  MosaicBuilder builder(c);
  builder.Build(views, m);
  ASSERT_GT(m.bgr.rows, m.bgr.cols);  // upright: taller than wide
  // Every valid mosaic pixel on the ground shows the checker colour of its flat-earth point
  // (tolerating pixels near a square's edge, where interpolation mixes the two).
  int checked = 0, agree = 0;
  for (int v = 0; v < m.bgr.rows; v += 3)
    for (int u = 0; u < m.bgr.cols; u += 3) {
      if (!m.valid.at<std::uint8_t>(v, u)) continue;
      Eigen::Vector3d p;
      if (!m.GroundPoint(u, v, p) || p.head<2>().norm() > 2.5) continue;
      const double fx = p.x() / 0.1 - std::floor(p.x() / 0.1);
      const double fy = p.y() / 0.1 - std::floor(p.y() / 0.1);
      if (std::min({fx, 1 - fx, fy, 1 - fy}) < 0.2) continue;
      const bool dark =
          (static_cast<int>(std::floor(p.x() / 0.1)) + static_cast<int>(std::floor(p.y() / 0.1))) &
          1;
      const cv::Vec3b px = m.bgr.at<cv::Vec3b>(v, u);
      ++checked;
      agree += dark == (px[2] < 145);
    }
  ASSERT_GT(checked, 2000);
  EXPECT_GT(static_cast<double>(agree) / checked, 0.98);
  // Forward is up: the ground 1.5 m ahead is above the ground 0.3 m ahead; left is left.
  cv::Point2d near, far, left;
  ASSERT_TRUE(m.PixelOf({0.3, 0, 0}, near));
  ASSERT_TRUE(m.PixelOf({1.5, 0, 0}, far));
  ASSERT_TRUE(m.PixelOf({1.5, 0.3, 0}, left));
  EXPECT_LT(far.y, near.y);
  EXPECT_LT(left.x, far.x);
}

TEST(MosaicTest, GroundPointAndPixelOfRoundTrip) {
  const Calibration c = DefaultCalibration();
  std::vector<SurveyView> views;
  for (double t : SurveyTilts(c, 15 * kDeg))
    views.push_back({cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)), 0, t});
  Mosaic m;
  MosaicBuilder(c).Build(views, m);
  for (double x : {0.2, 0.8, 1.5, 3.0})
    for (double y : {-0.4, 0.0, 0.25}) {
      cv::Point2d px;
      ASSERT_TRUE(m.PixelOf({x, y, 0}, px));
      Eigen::Vector3d back;
      ASSERT_TRUE(m.GroundPoint(px.x, px.y, back));
      EXPECT_NEAR(back.x(), x, 1e-9);
      EXPECT_NEAR(back.y(), y, 1e-9);
    }
  // Above the horizon there is no ground.
  Eigen::Vector3d p;
  EXPECT_FALSE(m.GroundPoint(m.bgr.cols / 2.0, 0.0, p));
  EXPECT_THROW(MosaicBuilder(c).Build({}, m), std::invalid_argument);
}

// A head that records what the survey asks of it.
class RecordingHead : public SensorHead {
 public:
  bool Capture(Frame& frame) override {
    frame.bgr = cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(captures_++));
    frame.laser_on = laser_;
    frame.tilt_rad = tilt_;
    return true;
  }
  Status SetLaser(bool on) override {
    laser_ = on;
    log_.push_back(on ? "laser on" : "laser off");
    return Status::Ok();
  }
  Status SetPanTilt(double pan, double tilt) override {
    tilt_ = tilt;
    log_.push_back("tilt " + std::to_string(static_cast<int>(std::lround(tilt / kDeg))) + " pan " +
                   std::to_string(static_cast<int>(std::lround(pan / kDeg))));
    return Status::Ok();
  }
  const Calibration& calibration() const override { return calibration_; }
  std::vector<std::string> log_;
  int captures_ = 0;

 private:
  Calibration calibration_ = DefaultCalibration();
  bool laser_ = true;
  double tilt_ = 0;
};

TEST(MosaicTest, SurveyStepsTiltWithLaserOffAndRestores) {
  RecordingHead head;
  Survey survey(head, {.settle_frames = 1});
  std::vector<SurveyView> views;
  ASSERT_TRUE(survey.Run(views).ok);
  ASSERT_EQ(views.size(), 4u);
  const std::vector<std::string> expected = {"laser off",     "tilt 0 pan 0",  "tilt 15 pan 0",
                                             "tilt 30 pan 0", "tilt 45 pan 0", "tilt 0 pan 0",
                                             "laser on"};
  EXPECT_EQ(head.log_, expected);
  EXPECT_EQ(head.captures_, 8);                       // one settle frame before each kept image
  EXPECT_EQ(views[2].bgr.at<cv::Vec3b>(0, 0)[0], 5);  // the kept (second) frame of step 3
  EXPECT_NEAR(views[3].tilt_rad, 45 * kDeg, 1e-9);
}

}  // namespace
}  // namespace roughscan::core
