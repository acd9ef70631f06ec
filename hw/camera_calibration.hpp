// Intrinsic calibration from chessboard views (Zhang's method via OpenCV): corners by
// cv::findChessboardCorners refined with cv::cornerSubPix, then cv::calibrateCamera with
// k3 fixed at zero (the paper's lens shows little distortion; k1, k2, p1, p2 stay free).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"

namespace roughscan::hw {

struct ChessboardSpec {
  int inner_cols = 9;
  int inner_rows = 6;
  double square_m = 0.015;
};

// "9x6" -> {9, 6}; throws std::invalid_argument naming the text.
ChessboardSpec ParseBoardSize(const std::string& text, double square_m);

struct CameraCalibrationResult {
  core::CameraIntrinsics intrinsics;
  double rms_reprojection_px = 0.0;
  int views_used = 0;
  std::vector<std::string> rejected;  // "NAME: no chessboard found"
};

// `images` and `names` are parallel (names only label the report). Needs >= 3 views with
// the board found; throws std::runtime_error otherwise, listing the views it rejected.
CameraCalibrationResult CalibrateCameraFromChessboards(const std::vector<cv::Mat>& images,
                                                       const std::vector<std::string>& names,
                                                       const ChessboardSpec& board);

}  // namespace roughscan::hw
