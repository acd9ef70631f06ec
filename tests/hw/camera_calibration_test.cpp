#include "hw/camera_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/hw/calibration_target.hpp"

namespace roughscan::hw {
namespace {

// Views of the board from a spread of angles (what a careful user takes): board centre
// 0.30-0.40 m in front of the camera, tilted up to about 30 degrees about x and y.
std::vector<cv::Mat> RenderViews(const core::CameraIntrinsics& camera,
                                 const testing::ChessboardTarget& board, int n,
                                 std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> tilt(-0.5, 0.5), roll(-0.3, 0.3), dist(0.30, 0.40),
      shift(-0.02, 0.02);
  const Eigen::Vector3d centre_board((board.inner_cols - 1) * board.square_m / 2,
                                     (board.inner_rows - 1) * board.square_m / 2, 0);
  std::vector<cv::Mat> images;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d camera_from_board = Eigen::Isometry3d::Identity();
    camera_from_board.linear() = (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(roll(rng), Eigen::Vector3d::UnitZ()))
                                     .toRotationMatrix();
    camera_from_board.translation() = Eigen::Vector3d(shift(rng), shift(rng), dist(rng)) -
                                      camera_from_board.linear() * centre_board;
    images.push_back(testing::RenderChessboard(camera, camera_from_board, board, 4));
  }
  return images;
}

TEST(CameraCalibrationTest, RecoversThePaperCameraFromRenderedViews) {
  // The truth: the paper's 320x240 camera with f = 450 px, principal point off-centre.
  core::CameraIntrinsics truth;
  truth.cx_px = 163.0;
  truth.cy_px = 117.0;
  const testing::ChessboardTarget board;  // 9x6 inner corners, 15 mm squares
  const std::vector<cv::Mat> views = RenderViews(truth, board, 14, 2026);
  const std::vector<std::string> names(views.size(), "view");
  const CameraCalibrationResult r = CalibrateCameraFromChessboards(
      views, names, {board.inner_cols, board.inner_rows, board.square_m});
  EXPECT_GE(r.views_used, 10);
  EXPECT_LT(r.rms_reprojection_px, 0.2);
  EXPECT_LT(std::abs(r.intrinsics.fx_px / truth.fx_px - 1.0), 0.01) << r.intrinsics.fx_px;
  EXPECT_LT(std::abs(r.intrinsics.fy_px / truth.fy_px - 1.0), 0.01) << r.intrinsics.fy_px;
  EXPECT_NEAR(r.intrinsics.cx_px, truth.cx_px, 3.0);
  EXPECT_NEAR(r.intrinsics.cy_px, truth.cy_px, 3.0);
  EXPECT_EQ(r.intrinsics.width_px, 320);
  std::printf(
      "focal error: fx %.3f %% fy %.3f %%, principal point error (%.2f, %.2f) px, rms %.3f px\n",
      100 * (r.intrinsics.fx_px / truth.fx_px - 1), 100 * (r.intrinsics.fy_px / truth.fy_px - 1),
      r.intrinsics.cx_px - truth.cx_px, r.intrinsics.cy_px - truth.cy_px, r.rms_reprojection_px);
}

TEST(CameraCalibrationTest, TooFewBoardsIsAClearError) {
  core::CameraIntrinsics camera;
  cv::Mat blank(240, 320, CV_8UC3, cv::Scalar(128, 128, 128));
  try {
    CalibrateCameraFromChessboards({blank, blank}, {"a.png", "b.png"}, {9, 6, 0.015});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "camera calibration: need at least 3 views with the chessboard, found 0; a.png: no "
              "9x6 chessboard found; b.png: no 9x6 chessboard found");
  }
  EXPECT_THROW(ParseBoardSize("9by6", 0.01), std::invalid_argument);
  EXPECT_EQ(ParseBoardSize("7x5", 0.02).inner_rows, 5);
}

}  // namespace
}  // namespace roughscan::hw
