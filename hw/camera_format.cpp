#include "hw/camera_format.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>

#include <opencv2/videoio.hpp>  // the CAP_PROP_ constants

#include "hw/camera.hpp"
#include "io/media.hpp"

namespace roughscan::hw {

namespace {

// One candidate format as the device took it.
struct FormatTrial {
  CameraFormatRequest format = CameraFormatRequest::kYuyv;
  NegotiatedCapture got;
  bool format_taken = false;  // the driver reports the asked FOURCC back
  bool mode_given = false;    // ... at the asked size and >= 95 % of the asked rate
};

int FourccOfRequest(CameraFormatRequest format) {
  return FourccCode(format == CameraFormatRequest::kMjpeg ? "MJPG" : "YUYV");
}

// Sets format, size and rate in that order and reads them back.
FormatTrial TryFormat(io::VideoCapture& capture, CameraFormatRequest format,
                      const CaptureMode& asked) {
  FormatTrial t;
  t.format = format;
  const int want = FourccOfRequest(format);
  capture.set(cv::CAP_PROP_FOURCC, want);
  capture.set(cv::CAP_PROP_FRAME_WIDTH, asked.width_px);
  capture.set(cv::CAP_PROP_FRAME_HEIGHT, asked.height_px);
  capture.set(cv::CAP_PROP_FPS, asked.fps);
  t.got.fourcc = static_cast<int>(capture.get(cv::CAP_PROP_FOURCC));
  t.got.pixel_format = PixelFormatOfFourcc(t.got.fourcc);
  t.got.mode.width_px = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH));
  t.got.mode.height_px = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  const double fps = capture.get(cv::CAP_PROP_FPS);
  t.got.mode.fps = fps > 0 ? fps : asked.fps;  // a driver that reports no rate: as asked
  t.format_taken = t.got.fourcc == want;
  t.mode_given = t.format_taken && t.got.mode.width_px == asked.width_px &&
                 t.got.mode.height_px == asked.height_px && t.got.mode.fps >= 0.95 * asked.fps;
  return t;
}

std::string Rate(double fps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", fps);
  return buf;
}

std::string OfferedList(const std::vector<std::string>& offered) {
  if (offered.empty()) return "none listed";
  std::string s;
  for (const auto& f : offered) s += (s.empty() ? "" : ", ") + f;
  return s;
}

}  // namespace

int FourccCode(const char* letters) {
  return static_cast<int>(static_cast<unsigned char>(letters[0]) |
                          static_cast<unsigned>(static_cast<unsigned char>(letters[1])) << 8 |
                          static_cast<unsigned>(static_cast<unsigned char>(letters[2])) << 16 |
                          static_cast<unsigned>(static_cast<unsigned char>(letters[3])) << 24);
}

std::string FourccLetters(int fourcc) {
  std::string name(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((static_cast<unsigned>(fourcc) >> (8 * i)) & 0xff);
    name[i] = std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  return name;
}

std::vector<std::string> ListV4l2Formats(const std::string& device_path) {
  std::vector<std::string> formats;
  const int fd = ::open(device_path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return formats;
  // VIDIOC_ENUM_FMT answers index 0, 1, ... until EINVAL.
  for (unsigned index = 0; index < 64; ++index) {
    v4l2_fmtdesc desc{};
    desc.index = index;
    desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    int rc;
    do rc = ::ioctl(fd, VIDIOC_ENUM_FMT, &desc);
    while (rc < 0 && errno == EINTR);
    if (rc < 0) break;
    formats.push_back(FourccLetters(static_cast<int>(desc.pixelformat)));
  }
  ::close(fd);
  return formats;
}

NegotiatedCapture NegotiateCaptureFormat(io::VideoCapture& capture, CameraFormatRequest request,
                                         const CaptureMode& asked, const std::string& device,
                                         const std::vector<std::string>& offered,
                                         std::vector<std::string>& report) {
  // The candidates in order of preference; an explicit request has one.
  std::vector<CameraFormatRequest> candidates;
  if (request == CameraFormatRequest::kAuto)
    candidates = {CameraFormatRequest::kYuyv, CameraFormatRequest::kMjpeg};
  else
    candidates = {request};
  std::vector<FormatTrial> trials;
  for (CameraFormatRequest c : candidates) {
    trials.push_back(TryFormat(capture, c, asked));
    if (trials.back().mode_given) break;
  }
  // The choice: the first trial that gives the mode, else the first the format was taken in,
  // else (auto only) whatever the driver kept after the last one.
  const FormatTrial* chosen = nullptr;
  for (const auto& t : trials)
    if (t.mode_given) {
      chosen = &t;
      break;
    }
  if (!chosen)
    for (const auto& t : trials)
      if (t.format_taken) {
        chosen = &t;
        break;
      }
  const std::string asked_name(core::ChoiceName(request));
  if (!chosen && request != CameraFormatRequest::kAuto)
    throw CameraError("hardware.camera.pixel_format: " + device + " refuses '" + asked_name +
                          "' (it offers " + OfferedList(offered) + "; the driver gave " +
                          FourccLetters(trials.back().got.fourcc) + ")",
                      false, false);
  NegotiatedCapture result = chosen ? chosen->got : trials.back().got;
  // The device holds the last trial's settings: go back to the chosen one if it was earlier.
  if (chosen && chosen != &trials.back()) result = TryFormat(capture, chosen->format, asked).got;
  report.push_back("pixel format: asked " + asked_name + ", device gives " +
                   FourccLetters(result.fourcc) + " (" +
                   std::string(core::ChoiceName(result.pixel_format)) + ")" +
                   (chosen ? "" : "; it offers " + OfferedList(offered)));
  report.push_back("size: asked " + std::to_string(asked.width_px) + "x" +
                   std::to_string(asked.height_px) + ", device gives " +
                   std::to_string(result.mode.width_px) + "x" +
                   std::to_string(result.mode.height_px));
  report.push_back(std::abs(result.mode.fps - asked.fps) > 0.05 * asked.fps
                       ? "frame rate: asked " + Rate(asked.fps) + " 1/s, device reports " +
                             Rate(result.mode.fps) + " 1/s"
                       : "frame rate: " + Rate(asked.fps) + " 1/s");
  return result;
}

}  // namespace roughscan::hw
