// The pixel-format negotiation of the hw camera (hw/camera_format.hpp) against a scripted
// V4L2 device: a capture that offers a fixed list of modes per format and behaves as
// OpenCV's V4L2 backend does (a FOURCC the device lacks is refused and the old one kept; a
// size it lacks becomes the nearest it has in the current format; a rate is clamped to the
// mode's).
#include "hw/camera_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "hw/camera.hpp"
#include "io/media.hpp"  // io::VideoCapture

namespace roughscan::hw {
namespace {

struct DeviceMode {
  const char* fourcc;
  int width_px;
  int height_px;
  double max_fps;
};

class ScriptedCapture : public io::VideoCapture {
 public:
  explicit ScriptedCapture(std::vector<DeviceMode> modes) : modes_(std::move(modes)) {
    Select(FourccCode(modes_.front().fourcc), modes_.front().width_px, modes_.front().height_px);
    fps_ = current().max_fps;
  }
  bool open(const std::string&, int) override { return true; }
  bool open(int, int) override { return true; }
  bool isOpened() const override { return true; }
  bool read(cv::Mat&) override { return false; }
  double get(int property) const override {
    switch (property) {
      case cv::CAP_PROP_FOURCC:
        return static_cast<double>(static_cast<unsigned>(current_fourcc_));
      case cv::CAP_PROP_FRAME_WIDTH:
        return current().width_px;
      case cv::CAP_PROP_FRAME_HEIGHT:
        return current().height_px;
      case cv::CAP_PROP_FPS:
        return fps_;
      default:
        return 0.0;
    }
  }
  bool set(int property, double value) override {
    switch (property) {
      case cv::CAP_PROP_FOURCC: {
        const int fourcc = static_cast<int>(static_cast<unsigned>(value));
        for (const auto& m : modes_)
          if (FourccCode(m.fourcc) == fourcc) {
            Select(fourcc, current().width_px, current().height_px);
            return true;
          }
        return false;  // not offered: the old format stays
      }
      case cv::CAP_PROP_FRAME_WIDTH:
        Select(current_fourcc_, static_cast<int>(value), current().height_px);
        return true;
      case cv::CAP_PROP_FRAME_HEIGHT:
        Select(current_fourcc_, current().width_px, static_cast<int>(value));
        return true;
      case cv::CAP_PROP_FPS:
        fps_ = std::min(value, current().max_fps);
        return true;
      default:
        return false;
    }
  }

 private:
  const DeviceMode& current() const { return modes_[current_]; }
  // The mode of this format nearest to the asked size; the rate clamped to it.
  void Select(int fourcc, int w, int h) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < modes_.size(); ++i) {
      if (FourccCode(modes_[i].fourcc) != fourcc) continue;
      const double d = std::abs(modes_[i].width_px - w) + std::abs(modes_[i].height_px - h);
      if (d < best) {
        best = d;
        current_ = i;
      }
    }
    current_fourcc_ = fourcc;
    fps_ = std::min(fps_, current().max_fps);
  }
  std::vector<DeviceMode> modes_;
  std::size_t current_ = 0;
  int current_fourcc_ = 0;
  double fps_ = 0.0;
};

// A USB 2.0 webcam: YUYV at 1280 x 960 only at 5 1/s, MJPEG at 30 1/s; both at 640 x 480 30 1/s.
std::vector<DeviceMode> Usb2Webcam() {
  return {{"YUYV", 640, 480, 30.0},
          {"YUYV", 1280, 960, 5.0},
          {"MJPG", 640, 480, 30.0},
          {"MJPG", 1280, 960, 30.0}};
}

const CaptureMode k1280At10{1280, 960, 10.0};
const CaptureMode k640At10{640, 480, 10.0};

NegotiatedCapture Negotiate(ScriptedCapture& device, CameraFormatRequest request,
                            const CaptureMode& asked, std::vector<std::string>& report) {
  return NegotiateCaptureFormat(device, request, asked, "/dev/video9", {"YUYV", "MJPG"}, report);
}

TEST(CameraFormatTest, FourccLettersRoundTrip) {
  for (const char* f : {"YUYV", "MJPG", "GREY", "BA81"}) EXPECT_EQ(FourccLetters(FourccCode(f)), f);
  EXPECT_EQ(FourccCode("MJPG"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'));
  EXPECT_EQ(FourccLetters(0x01020304), "????");
}

// auto takes uncompressed YUYV where the device gives it at the asked size and rate.
TEST(CameraFormatTest, AutoTakesYuyvWhereItGivesTheMode) {
  ScriptedCapture device(Usb2Webcam());
  std::vector<std::string> report;
  const NegotiatedCapture got = Negotiate(device, CameraFormatRequest::kAuto, k640At10, report);
  EXPECT_EQ(FourccLetters(got.fourcc), "YUYV");
  EXPECT_EQ(got.pixel_format, core::PixelFormat::kYuyv);
  EXPECT_EQ(got.mode.width_px, 640);
  EXPECT_DOUBLE_EQ(got.mode.fps, 10.0);
  ASSERT_EQ(report.size(), 3u);
  EXPECT_EQ(report[0], "pixel format: asked auto, device gives YUYV (yuyv)");
  EXPECT_EQ(report[1], "size: asked 640x480, device gives 640x480");
  EXPECT_EQ(report[2], "frame rate: 10 1/s");
}

// ... and MJPEG where YUYV would cost the rate (5 of 10 1/s at 1280 x 960): the device is
// left in the MJPEG mode, as the last trial set it.
TEST(CameraFormatTest, AutoFallsBackToMjpegWhenYuyvCannotKeepTheRate) {
  ScriptedCapture device(Usb2Webcam());
  std::vector<std::string> report;
  const NegotiatedCapture got = Negotiate(device, CameraFormatRequest::kAuto, k1280At10, report);
  EXPECT_EQ(FourccLetters(got.fourcc), "MJPG");
  EXPECT_EQ(got.pixel_format, core::PixelFormat::kMjpeg);
  EXPECT_EQ(got.mode.width_px, 1280);
  EXPECT_DOUBLE_EQ(got.mode.fps, 10.0);
  EXPECT_EQ(FourccLetters(static_cast<int>(device.get(cv::CAP_PROP_FOURCC))), "MJPG");
  EXPECT_DOUBLE_EQ(device.get(cv::CAP_PROP_FPS), 10.0);
  EXPECT_EQ(report[0], "pixel format: asked auto, device gives MJPG (mjpeg)");
}

// When neither gives the mode, auto goes back to the first format the device took (YUYV at
// its slower rate), and the device is set to it again, not left at the last trial.
TEST(CameraFormatTest, AutoReturnsToTheFirstTakenFormatWhenNoneGivesTheMode) {
  ScriptedCapture device({{"YUYV", 1280, 960, 5.0}, {"MJPG", 1280, 960, 7.5}});
  std::vector<std::string> report;
  const NegotiatedCapture got = Negotiate(device, CameraFormatRequest::kAuto, k1280At10, report);
  EXPECT_EQ(FourccLetters(got.fourcc), "YUYV");
  EXPECT_DOUBLE_EQ(got.mode.fps, 5.0);
  EXPECT_EQ(FourccLetters(static_cast<int>(device.get(cv::CAP_PROP_FOURCC))), "YUYV");
  EXPECT_DOUBLE_EQ(device.get(cv::CAP_PROP_FPS), 5.0);
  EXPECT_EQ(report[2], "frame rate: asked 10 1/s, device reports 5 1/s");
}

// A device with neither (a grey sensor): auto keeps the driver's format and says what the
// device offers.
TEST(CameraFormatTest, AutoKeepsTheDriversFormatWhenNeitherIsOffered) {
  ScriptedCapture device({{"GREY", 1280, 960, 30.0}});
  std::vector<std::string> report;
  const NegotiatedCapture got = NegotiateCaptureFormat(device, CameraFormatRequest::kAuto,
                                                       k1280At10, "/dev/video9", {"GREY"}, report);
  EXPECT_EQ(FourccLetters(got.fourcc), "GREY");
  EXPECT_EQ(got.pixel_format, core::PixelFormat::kRgb);
  EXPECT_EQ(report[0], "pixel format: asked auto, device gives GREY (rgb); it offers GREY");
}

// An explicit request insists: MJPEG at 640 x 480 though YUYV would give the mode too, and
// YUYV at 1280 x 960 at the slower rate the device has (reported, not refused).
TEST(CameraFormatTest, AnExplicitRequestIsKeptEvenWhereAutoWouldChooseOtherwise) {
  {
    ScriptedCapture device(Usb2Webcam());
    std::vector<std::string> report;
    const NegotiatedCapture got = Negotiate(device, CameraFormatRequest::kMjpeg, k640At10, report);
    EXPECT_EQ(got.pixel_format, core::PixelFormat::kMjpeg);
    EXPECT_EQ(report[0], "pixel format: asked mjpeg, device gives MJPG (mjpeg)");
  }
  {
    ScriptedCapture device(Usb2Webcam());
    std::vector<std::string> report;
    const NegotiatedCapture got = Negotiate(device, CameraFormatRequest::kYuyv, k1280At10, report);
    EXPECT_EQ(got.pixel_format, core::PixelFormat::kYuyv);
    EXPECT_DOUBLE_EQ(got.mode.fps, 5.0);
    EXPECT_EQ(report[2], "frame rate: asked 10 1/s, device reports 5 1/s");
  }
}

// A format the device refuses stops the open with one line naming the key, the device, the
// format asked and the formats the device lists.
TEST(CameraFormatTest, ARefusedFormatNamesTheKeyAndTheOfferedFormats) {
  ScriptedCapture device({{"YUYV", 1280, 960, 10.0}});
  std::vector<std::string> report;
  try {
    NegotiateCaptureFormat(device, CameraFormatRequest::kMjpeg, k1280At10, "/dev/video9", {"YUYV"},
                           report);
    FAIL() << "a refused format was accepted";
  } catch (const CameraError& e) {
    EXPECT_STREQ(e.what(),
                 "hardware.camera.pixel_format: /dev/video9 refuses 'mjpeg' (it offers YUYV; "
                 "the driver gave YUYV)");
    EXPECT_FALSE(e.absent());
    EXPECT_FALSE(e.busy());
  }
  try {
    NegotiateCaptureFormat(device, CameraFormatRequest::kMjpeg, k1280At10, "/dev/video9", {},
                           report);
    FAIL() << "a refused format was accepted";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("(it offers none listed;"), std::string::npos) << e.what();
  }
}

// A node that is not a V4L2 device lists no formats (the ioctl fails), and a missing one too.
TEST(CameraFormatTest, ANodeThatIsNoCameraListsNoFormats) {
  EXPECT_TRUE(ListV4l2Formats("/dev/null").empty());
  EXPECT_TRUE(ListV4l2Formats("/nonexistent/video0").empty());
}

}  // namespace
}  // namespace roughscan::hw
