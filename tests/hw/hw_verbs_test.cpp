// The hardware verbs end to end through the `roughscan` binary: exit codes (2 and one
// line for an absent or busy device), the PTU verb against the pty emulator, calibration
// files from rendered images, and a hw-backend recording (camera = a video file) replayed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include <opencv2/videoio.hpp>

#include "core/base/calibration.hpp"
#include "hw/image_io.hpp"
#include "hw/recording.hpp"
#include "hw/serial_port.hpp"
#include "tests/hw/calibration_target.hpp"
#include "tests/hw/ptu_emulator.hpp"

namespace roughscan::hw {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string output;  // stdout + stderr
};

Result Roughscan(const std::string& args) {
  const std::string cmd = std::string(ROUGHSCAN_EXE) + " " + args + " 2>&1";
  Result r;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path Tmp(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("roughscan_verbs_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

TEST(HwVerbsTest, AbsentDevicesExitTwoWithOneLine) {
  Result r = Roughscan("hw ptu --port /dev/roughscan_absent info");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.output,
            "roughscan: error: pan/tilt unit: /dev/roughscan_absent: cannot open serial port (No "
            "such file or directory)\n");
  r = Roughscan("hw camera --device /dev/video97 --frames 3 --out " + Tmp("cam").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.output, "roughscan: error: camera /dev/video97: no such device\n");
  r = Roughscan("record --backend hw --set hardware.camera.device=/dev/video97 --out " +
                Tmp("rec").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.output, "roughscan: error: backend 'hw': camera /dev/video97: no such device\n");
  EXPECT_EQ(Roughscan("hw list").code, 0);
}

TEST(HwVerbsTest, PtuVerbTalksToTheEmulatorAndReportsBusyAndLimits) {
  testing::PtuEmulator emu(Tmp("ptu").string());
  Result r = Roughscan("hw ptu --port " + emu.path() + " goto -30 10");
  ASSERT_EQ(r.code, 0) << r.output;
  // Whole counts: -30 deg = -583.36 -> -583 counts of 185.1428" = -29.983 deg; 10 deg =
  // 388.89 -> 389 counts of 92.5714" = 10.003 deg.
  EXPECT_NE(r.output.find("position: pan -29.983 deg, tilt 10.003 deg"), std::string::npos)
      << r.output;
  EXPECT_EQ(emu.pan_counts(), std::lround(-30 * 3600 / testing::PtuEmulator::kPanArcsecPerCount));
  r = Roughscan("hw ptu --port " + emu.path() + " info");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("pan: 185.1428 arc-seconds per count, limits -3090 .. 3090 counts"),
            std::string::npos)
      << r.output;
  r = Roughscan("hw ptu --port " + emu.path() + " goto 200 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("pan 200.00 deg is outside the unit's limits"), std::string::npos)
      << r.output;
  // Busy: another process holds the port.
  SerialPort holder;
  holder.Open(emu.path(), 9600);
  r = Roughscan("hw ptu --port " + emu.path() + " info");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("serial port is busy"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(HwVerbsTest, CalibrateCameraAndLaserWriteOneLoadableFile) {
  const fs::path dir = Tmp("calib");
  fs::create_directories(dir);
  // Chessboard views of the paper's camera, then stripes of a tilted sheet.
  core::CameraIntrinsics camera;
  const testing::ChessboardTarget board;
  std::string images;
  const Eigen::Vector3d centre((board.inner_cols - 1) * board.square_m / 2,
                               (board.inner_rows - 1) * board.square_m / 2, 0);
  for (int i = 0; i < 8; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = (Eigen::AngleAxisd(0.4 * std::sin(i * 1.3), Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(0.4 * std::cos(i * 0.9), Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
    pose.translation() = Eigen::Vector3d(0, 0, 0.33 + 0.01 * i) - pose.linear() * centre;
    const std::string name = (dir / ("board" + std::to_string(i) + ".png")).string();
    WriteFrameImage(name, testing::RenderChessboard(camera, pose, board));
    images += " " + name;
  }
  const std::string calib = (dir / "head.yaml").string();
  Result r =
      Roughscan("calibrate camera" + images + " --board 9x6 --square-m 0.015 --out " + calib);
  ASSERT_EQ(r.code, 0) << r.output;
  core::Calibration loaded = core::LoadCalibration(calib);
  EXPECT_LT(std::abs(loaded.camera.fx_px / 450.0 - 1), 0.01) << loaded.camera.fx_px;

  core::Calibration truth = core::DefaultCalibration();
  const Eigen::Vector3d n_robot =
      Eigen::AngleAxisd(3.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()) *
      Eigen::Vector3d::UnitX();
  truth.lasers[0].normal_camera = truth.robot_from_camera.linear().transpose() * n_robot;
  truth.lasers[0].offset_m = truth.lasers[0].normal_camera.dot(truth.robot_from_camera.inverse() *
                                                               Eigen::Vector3d(0.27, 0, 0));
  std::string stripes;
  for (int i = 0; i < 4; ++i) {
    const std::string name = (dir / ("stripe" + std::to_string(i) + ".png")).string();
    WriteFrameImage(name, testing::RenderStripeOnPlane(truth, 0, 0.02 * i));
    stripes += " " + name;
  }
  r = Roughscan("calibrate laser" + stripes + " --heights-m 0,0.02,0.04,0.06 --calibration " +
                calib + " --out " + calib);
  ASSERT_EQ(r.code, 0) << r.output;
  loaded = core::LoadCalibration(calib);
  const double angle_deg =
      std::acos(std::min(1.0, loaded.lasers[0].normal_camera.dot(truth.lasers[0].normal_camera))) *
      180 / std::numbers::pi;
  EXPECT_LT(angle_deg, 0.5);
  EXPECT_LT(std::abs(loaded.camera.fx_px / 450.0 - 1), 0.01);  // the camera part was kept
  r = Roughscan("calibrate laser" + stripes + " --heights-m 0,0.02 --out " + calib);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("4 images but 2 heights"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(HwVerbsTest, HwBackendOnAVideoFileRecordsAndReplays) {
  const fs::path dir = Tmp("hwrec");
  fs::create_directories(dir);
  // A short lossless video stands in for the camera.
  const std::string video = (dir / "cam.avi").string();
  {
    cv::VideoWriter w(video, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 10.0,
                      cv::Size(320, 240));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 5; ++i) w.write(cv::Mat(240, 320, CV_8UC3, cv::Scalar(40 + i, 50, 60)));
  }
  const fs::path rec = dir / "rec";
  Result r = Roughscan("record --backend hw --set hardware.camera.device=" + video +
                       " --frames 10 --out " + rec.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("recorded 5 frames (hw backend)"), std::string::npos) << r.output;
  const Recording recording = ReadRecording(rec.string());
  ASSERT_EQ(recording.frames.size(), 5u);
  EXPECT_EQ(ReadFrameImage((rec / recording.frames[4].file).string()).at<cv::Vec3b>(0, 0)[0], 44);
  r = Roughscan(std::string("run ") + ROUGHSCAN_SOURCE_DIR +
                "/scenarios/quickstart.yaml --backend replay:" + rec.string() +
                " --no-figures --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "report.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::hw
