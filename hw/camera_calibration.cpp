#include "hw/camera_calibration.hpp"

#include <cstdio>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace roughscan::hw {

ChessboardSpec ParseBoardSize(const std::string& text, double square_m) {
  ChessboardSpec spec;
  int cols = 0, rows = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &cols, &rows, &tail) != 2 || cols < 2 || rows < 2)
    throw std::invalid_argument("board size must be COLSxROWS of inner corners (e.g. 9x6), got '" +
                                text + "'");
  if (!(square_m > 0)) throw std::invalid_argument("square size must be > 0 m");
  spec.inner_cols = cols;
  spec.inner_rows = rows;
  spec.square_m = square_m;
  return spec;
}

CameraCalibrationResult CalibrateCameraFromChessboards(const std::vector<cv::Mat>& images,
                                                       const std::vector<std::string>& names,
                                                       const ChessboardSpec& board) {
  CameraCalibrationResult result;
  if (images.empty()) throw std::runtime_error("camera calibration: no images given");
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  std::vector<cv::Point3f> object;
  for (int r = 0; r < board.inner_rows; ++r)
    for (int c = 0; c < board.inner_cols; ++c)
      object.emplace_back(static_cast<float>(c * board.square_m),
                          static_cast<float>(r * board.square_m), 0.f);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  cv::Size size;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string name = i < names.size() ? names[i] : "image " + std::to_string(i);
    cv::Mat grey;
    if (images[i].channels() == 3)
      cv::cvtColor(images[i], grey, cv::COLOR_BGR2GRAY);
    else
      grey = images[i];
    if (size.area() == 0) size = grey.size();
    if (grey.size() != size) {
      result.rejected.push_back(name + ": size differs from the first image");
      continue;
    }
    // Corners to a fraction of a pixel.
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(grey, pattern, corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      result.rejected.push_back(name + ": no " + std::to_string(board.inner_cols) + "x" +
                                std::to_string(board.inner_rows) + " chessboard found");
      continue;
    }
    cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
    image_points.push_back(std::move(corners));
    object_points.push_back(object);
  }
  if (image_points.size() < 3) {
    std::string why;
    for (const auto& r : result.rejected) why += "; " + r;
    throw std::runtime_error(
        "camera calibration: need at least 3 views with the chessboard, found " +
        std::to_string(image_points.size()) + why);
  }
  cv::Mat k, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  result.rms_reprojection_px = cv::calibrateCamera(object_points, image_points, size, k, dist,
                                                   rvecs, tvecs, cv::CALIB_FIX_K3);
  result.views_used = static_cast<int>(image_points.size());
  result.intrinsics.width_px = size.width;
  result.intrinsics.height_px = size.height;
  result.intrinsics.fx_px = k.at<double>(0, 0);
  result.intrinsics.fy_px = k.at<double>(1, 1);
  result.intrinsics.cx_px = k.at<double>(0, 2);
  result.intrinsics.cy_px = k.at<double>(1, 2);
  result.intrinsics.distortion.assign(dist.begin<double>(), dist.end<double>());
  result.intrinsics.distortion.resize(5, 0.0);
  return result;
}

}  // namespace roughscan::hw
