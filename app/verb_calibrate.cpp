// `roughscan calibrate camera IMAGES... --board 9x6 --square-m 0.015 --out CALIB.yaml`
// `roughscan calibrate laser IMAGES... --heights-m H1,H2,... --out CALIB.yaml`
// Both write one calibration YAML (core::SaveCalibration: ROS camera_info layout that
// OpenCV FileStorage also reads). `--calibration` starts from an existing file (the laser
// fit needs the camera's intrinsics and pose); without it the default head is the start.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/verbs.hpp"
#include "core/base/calibration.hpp"
#include "core/base/math.hpp"
#include "hw/camera_calibration.hpp"
#include "hw/image_io.hpp"
#include "hw/laser_calibration.hpp"

namespace roughscan::app {

namespace {

struct CalibrateArgs {
  std::vector<std::string> images;
  std::string out;
  std::string start;  // --calibration
  // camera
  std::string board = "9x6";
  double square_m = 0.015;
  // laser
  std::vector<double> heights_m;
  std::vector<std::string> backgrounds;
  int laser = 0;
};

cv::Mat ReadImage(const std::string& path) {
  try {
    return hw::ReadFrameImage(path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

core::Calibration StartingHead(const CalibrateArgs& args, int width_px, int height_px) {
  if (args.start.empty()) return core::DefaultCalibration(width_px, height_px);
  try {
    return core::LoadCalibration(args.start);
  } catch (const std::runtime_error& e) {
    throw InputError(std::string("--calibration: ") + e.what());
  }
}

int CalibrateCamera(const CalibrateArgs& args) {
  hw::ChessboardSpec board;
  try {
    board = hw::ParseBoardSize(args.board, args.square_m);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--board: ") + e.what());
  }
  std::vector<cv::Mat> images;
  for (const auto& p : args.images) images.push_back(ReadImage(p));
  hw::CameraCalibrationResult r;
  try {
    r = hw::CalibrateCameraFromChessboards(images, args.images, board);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  for (const auto& why : r.rejected)
    std::fprintf(stderr, "calibrate camera: skipped %s\n", why.c_str());
  core::Calibration head = StartingHead(args, r.intrinsics.width_px, r.intrinsics.height_px);
  if (!args.start.empty() && (head.camera.width_px != r.intrinsics.width_px ||
                              head.camera.height_px != r.intrinsics.height_px))
    throw InputError(
        "--calibration " + args.start + " is for a " + std::to_string(head.camera.width_px) + "x" +
        std::to_string(head.camera.height_px) + " px camera, the images are " +
        std::to_string(r.intrinsics.width_px) + "x" + std::to_string(r.intrinsics.height_px));
  head.camera = r.intrinsics;
  core::SaveCalibration(args.out, head);
  std::printf(
      "camera: fx %.2f px, fy %.2f px, cx %.2f px, cy %.2f px, k1 %.4f, k2 %.4f; "
      "rms reprojection %.3f px over %d views -> %s\n",
      r.intrinsics.fx_px, r.intrinsics.fy_px, r.intrinsics.cx_px, r.intrinsics.cy_px,
      r.intrinsics.distortion[0], r.intrinsics.distortion[1], r.rms_reprojection_px, r.views_used,
      args.out.c_str());
  return 0;
}

int CalibrateLaser(const CalibrateArgs& args) {
  if (args.heights_m.size() != args.images.size())
    throw InputError("calibrate laser: " + std::to_string(args.images.size()) + " images but " +
                     std::to_string(args.heights_m.size()) +
                     " heights in --heights-m (one per image)");
  if (!args.backgrounds.empty() && args.backgrounds.size() != args.images.size())
    throw InputError("calibrate laser: --backgrounds needs one laser-off image per image");
  std::vector<hw::StripeView> views;
  for (std::size_t i = 0; i < args.images.size(); ++i) {
    hw::StripeView v;
    v.bgr = ReadImage(args.images[i]);
    if (!args.backgrounds.empty()) v.background = ReadImage(args.backgrounds[i]);
    v.plane_height_m = args.heights_m[i];
    v.name = args.images[i];
    views.push_back(std::move(v));
  }
  core::Calibration head = StartingHead(args, views[0].bgr.cols, views[0].bgr.rows);
  if (args.laser < 0 || args.laser >= static_cast<int>(head.lasers.size()))
    throw InputError("--laser " + std::to_string(args.laser) + ": the calibration has " +
                     std::to_string(head.lasers.size()) + " laser planes");
  // The fit orients its normal like the plane it replaces.
  core::Calibration reference = head;
  std::swap(reference.lasers[0], reference.lasers[static_cast<std::size_t>(args.laser)]);
  hw::LaserPlaneFit fit;
  try {
    fit = hw::FitLaserPlane(reference, views);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  const core::LaserPlane old = head.lasers[static_cast<std::size_t>(args.laser)];
  head.lasers[static_cast<std::size_t>(args.laser)] = fit.plane;
  core::SaveCalibration(args.out, head);
  const double moved_deg =
      std::acos(std::clamp(old.normal_camera.dot(fit.plane.normal_camera), -1.0, 1.0)) * 180.0 /
      core::kPi;
  std::printf(
      "laser %d: normal (%.5f, %.5f, %.5f), offset %.5f m (camera frame); rms residual %.3f mm "
      "over %d points; moved %.3f deg from the start -> %s\n",
      args.laser, fit.plane.normal_camera.x(), fit.plane.normal_camera.y(),
      fit.plane.normal_camera.z(), fit.plane.offset_m, 1e3 * fit.rms_residual_m, fit.points,
      moved_deg, args.out.c_str());
  return 0;
}

}  // namespace

void AddCalibrateVerb(CLI::App& root, VerbAction& action) {
  CLI::App* cal =
      root.add_subcommand("calibrate", "Calibrate the camera (chessboard) or the laser plane");
  cal->require_subcommand(1);

  auto cam_args = std::make_shared<CalibrateArgs>();
  CLI::App* cam = cal->add_subcommand("camera", "Intrinsics from chessboard images");
  cam->add_option("images", cam_args->images, "chessboard images (3 or more views)")->required();
  cam->add_option("--board", cam_args->board, "inner corners COLSxROWS (default 9x6)");
  cam->add_option("--square-m", cam_args->square_m, "square size (m)")->check(CLI::PositiveNumber);
  cam->add_option("--calibration", cam_args->start,
                  "calibration YAML to start from (keeps its pose and lasers)");
  cam->add_option("--out", cam_args->out, "calibration YAML to write")->required();
  cam->callback(
      [cam_args, &action] { action = [cam_args] { return CalibrateCamera(*cam_args); }; });

  auto laser_args = std::make_shared<CalibrateArgs>();
  CLI::App* laser = cal->add_subcommand(
      "laser", "Laser plane from stripe images on a flat plane at known heights");
  laser->add_option("images", laser_args->images, "stripe images, laser on")->required();
  laser
      ->add_option("--heights-m", laser_args->heights_m,
                   "plane height above the ground for each image (m)")
      ->delimiter(',')
      ->required();
  laser->add_option("--backgrounds", laser_args->backgrounds, "laser-off images, one per image")
      ->delimiter(',');
  laser->add_option("--laser", laser_args->laser, "which laser plane to replace (default 0)");
  laser->add_option("--calibration", laser_args->start,
                    "calibration YAML with the camera (default: the default head)");
  laser->add_option("--out", laser_args->out, "calibration YAML to write")->required();
  laser->callback(
      [laser_args, &action] { action = [laser_args] { return CalibrateLaser(*laser_args); }; });
}

}  // namespace roughscan::app
