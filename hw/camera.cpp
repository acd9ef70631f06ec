#include "hw/camera.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>  // the CAP_ constants (io/media.hpp holds the capture)

#include "hw/image_io.hpp"
#include "io/media.hpp"

namespace roughscan::hw {

namespace fs = std::filesystem;

namespace {

bool AllDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string DevicePath(const std::string& source) {
  return AllDigits(source) ? "/dev/video" + source : source;
}

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
         ext == ".tiff" || ext == ".exr" || ext == ".pgm" || ext == ".ppm";
}

std::string Format(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

}  // namespace

core::PixelFormat PixelFormatOfFourcc(int fourcc) {
  if (fourcc == FourccCode("MJPG") || fourcc == FourccCode("JPEG"))
    return core::PixelFormat::kMjpeg;
  if (fourcc == FourccCode("YUYV") || fourcc == FourccCode("YUY2")) return core::PixelFormat::kYuyv;
  return core::PixelFormat::kRgb;
}

core::PixelFormat PixelFormatOfFile(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" ? core::PixelFormat::kMjpeg : core::PixelFormat::kRgb;
}

CameraSourceKind ClassifyCameraSource(const std::string& source) {
  if (AllDigits(source) || source.rfind("/dev/video", 0) == 0) return CameraSourceKind::kDevice;
  if (source.find('%') != std::string::npos) return CameraSourceKind::kImagePattern;
  std::error_code ec;
  if (fs::is_directory(source, ec)) return CameraSourceKind::kImageDirectory;
  return CameraSourceKind::kVideoFile;
}

// The capture, made through the media module on first use (io/media.hpp): a camera that
// reads a directory of images never loads OpenCV's videoio.
struct LazyCapture {
  std::unique_ptr<io::VideoCapture> made;
  io::VideoCapture* operator->() {
    if (!made) made = io::media().NewVideoCapture();
    return made.get();
  }
  io::VideoCapture& operator*() { return *operator->(); }
};

struct Camera::Impl {
  CameraOptions options;
  CameraSourceKind kind = CameraSourceKind::kVideoFile;
  LazyCapture capture;
  std::vector<std::string> files;  // image directory
  std::size_t next_file = 0;
  std::vector<std::string> report;
  std::int64_t index = 0;
  double fps = 10.0;
  double exposure_s = 0.0;
  double gain = 1.0;
  double gain_unity = 1.0;
  bool exposure_settable = false;
  bool gain_settable = false;
  std::unique_ptr<core::ExposureController> exposure_loop;
  std::chrono::steady_clock::time_point start;
  cv::Mat raw;
  core::PixelFormat pixel_format = core::PixelFormat::kRgb;  // as the source delivers it

  // A video file's delivered format, from its codec's FOURCC.
  void ReadPixelFormat() {
    pixel_format = PixelFormatOfFourcc(static_cast<int>(capture->get(cv::CAP_PROP_FOURCC)));
  }

  // Sets a device property and reports what the driver did with it.
  bool SetChecked(int prop, double value, const char* name, const std::string& shown,
                  double shown_scale, const char* unit) {
    const bool accepted = capture->set(prop, value);
    const double back = capture->get(prop);
    if (!accepted) {
      report.push_back(std::string(name) + ": not supported by this device (set " + shown +
                       " refused)");
      return false;
    }
    if (std::abs(back - value) > 0.05 * std::max(std::abs(value), 1e-9)) {
      report.push_back(std::string(name) + ": asked " + shown + ", device reports " +
                       Format(back * shown_scale) + unit);
      return true;
    }
    report.push_back(std::string(name) + ": " + shown);
    return true;
  }

  void OpenDevice() {
    const std::string path = DevicePath(options.source);
    std::error_code ec;
    if (!fs::exists(path, ec))
      throw CameraError("camera " + path + ": no such device", true, false);
    const bool opened = AllDigits(options.source)
                            ? capture->open(std::stoi(options.source), cv::CAP_V4L2)
                            : capture->open(path, cv::CAP_V4L2);
    if (!opened) {
      // It exists: permission, another program streaming, or not a capture node.
      const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
      const bool permission = fd < 0 && errno == EACCES;
      if (fd >= 0) ::close(fd);
      throw CameraError("camera " + path + ": cannot open (" +
                            (permission ? "permission denied" : "busy, or not a capture device") +
                            ")",
                        false, !permission);
    }
    // Pixel format, size and rate (hardware.camera.pixel_format): the driver picks the
    // nearest mode it has, so each is read back and reported.
    const NegotiatedCapture got = NegotiateCaptureFormat(
        *capture, options.pixel_format, {options.width_px, options.height_px, options.fps}, path,
        ListV4l2Formats(path), report);
    fps = got.mode.fps;
    pixel_format = got.pixel_format;
    // Manual exposure: V4L2 exposure_auto = 1 is "manual"; exposure_absolute is in 100 us.
    const bool manual = capture->set(cv::CAP_PROP_AUTO_EXPOSURE, 1);
    if (!manual) report.push_back("auto exposure: cannot switch the device to manual exposure");
    exposure_settable = SetChecked(cv::CAP_PROP_EXPOSURE, options.exposure_s * 1e4, "exposure",
                                   Format(options.exposure_s * 1e3) + " ms", 0.1, " ms");
    const double device_gain = capture->get(cv::CAP_PROP_GAIN);
    gain_unity = options.gain_device_unity > 0 ? options.gain_device_unity
                 : device_gain > 0             ? device_gain
                                               : 1.0;
    gain_settable = SetChecked(cv::CAP_PROP_GAIN, options.gain * gain_unity, "gain",
                               Format(options.gain) + "x", 1.0 / gain_unity, "x");
    exposure_s = options.exposure_s;
    gain = options.gain;
    if (options.exposure_control.enabled && !exposure_settable && !gain_settable)
      report.push_back("exposure loop: disabled (neither exposure nor gain can be set)");
    else if (options.exposure_control.enabled)
      exposure_loop =
          std::make_unique<core::ExposureController>(options.exposure_control, 1.0 / fps);
  }

  bool ReadDevice(core::Frame& frame) {
    if (!capture->read(raw) || raw.empty())
      throw CameraError("camera " + DevicePath(options.source) + ": stopped delivering frames",
                        true, false);
    frame.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    frame.exposure_s = exposure_s;
    frame.gain = gain;
    ToBgr(raw, frame.bgr);
    // The head's exposure loop: meter this frame (the channels that carry an image),
    // command the next one; only what changed is sent to the driver.
    if (exposure_loop) {
      core::ExposureMeasurement m = core::MeterFrame(frame.bgr, core::ImageChannels(frame.bgr),
                                                     exposure_loop->config().max_saturated);
      m.laser_on = frame.laser_on;  // set by the head before the read (hw/sensor_head.cpp)
      frame.stripe_contrast = m.stripe_contrast;
      const core::ExposureSetting next = exposure_loop->Update(m, {exposure_s, gain});
      if (exposure_settable && next.exposure_s != exposure_s &&
          capture->set(cv::CAP_PROP_EXPOSURE, next.exposure_s * 1e4))
        exposure_s = next.exposure_s;
      if (gain_settable && next.gain != gain &&
          capture->set(cv::CAP_PROP_GAIN, next.gain * gain_unity))
        gain = next.gain;
    }
    return true;
  }

  static void ToBgr(const cv::Mat& in, cv::Mat& out) {
    if (in.type() == CV_8UC3) {
      in.copyTo(out);
    } else if (in.type() == CV_8UC1) {
      cv::cvtColor(in, out, cv::COLOR_GRAY2BGR);
    } else if (in.type() == CV_8UC4) {
      cv::cvtColor(in, out, cv::COLOR_BGRA2BGR);
    } else {
      in.convertTo(out, CV_8U);
      if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
    }
  }
};

Camera::Camera() : impl_(std::make_unique<Impl>()) {}
Camera::~Camera() = default;

void Camera::Open(const CameraOptions& options) {
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.options = options;
  m.kind = ClassifyCameraSource(options.source);
  m.fps = options.fps;
  m.start = std::chrono::steady_clock::now();
  std::error_code ec;
  switch (m.kind) {
    case CameraSourceKind::kDevice:
      m.OpenDevice();
      break;
    case CameraSourceKind::kVideoFile:
      if (!fs::exists(options.source, ec))
        throw CameraError(options.source + ": no such video file", true, false);
      if (!m.capture->open(options.source, cv::CAP_FFMPEG))
        throw CameraError(options.source + ": cannot decode this video file", false, false);
      if (m.capture->get(cv::CAP_PROP_FPS) > 0) m.fps = m.capture->get(cv::CAP_PROP_FPS);
      m.ReadPixelFormat();
      break;
    case CameraSourceKind::kImagePattern:
      if (!m.capture->open(options.source, cv::CAP_IMAGES))
        throw CameraError(options.source + ": no images match this pattern", true, false);
      m.pixel_format = PixelFormatOfFile(options.source);
      break;
    case CameraSourceKind::kImageDirectory:
      for (const auto& entry : fs::directory_iterator(options.source))
        if (entry.is_regular_file() && IsImageFile(entry.path()))
          m.files.push_back(entry.path().string());
      std::sort(m.files.begin(), m.files.end());
      if (m.files.empty())
        throw CameraError(options.source + ": directory holds no images", true, false);
      break;
  }
}

bool Camera::Read(core::Frame& frame) {
  Impl& m = *impl_;
  switch (m.kind) {
    case CameraSourceKind::kDevice:
      m.ReadDevice(frame);
      break;
    case CameraSourceKind::kVideoFile:
    case CameraSourceKind::kImagePattern:
      if (!m.capture->read(m.raw) || m.raw.empty()) return false;
      Impl::ToBgr(m.raw, frame.bgr);
      break;
    case CameraSourceKind::kImageDirectory:
      if (m.next_file >= m.files.size()) return false;
      m.pixel_format = PixelFormatOfFile(m.files[m.next_file]);
      frame.bgr = ReadFrameImage(m.files[m.next_file++]);
      break;
  }
  frame.pixel_format = m.pixel_format;
  // Files know no time or exposure: the nominal frame period stands in for the clock.
  if (m.kind != CameraSourceKind::kDevice) {
    frame.time_s = static_cast<double>(m.index) / m.fps;
    frame.exposure_s = 0.0;
    frame.gain = 1.0;
  }
  frame.index = m.index++;
  return true;
}

CameraSourceKind Camera::kind() const { return impl_->kind; }
const std::vector<std::string>& Camera::control_report() const { return impl_->report; }
int Camera::width_px() const {
  if (impl_->kind == CameraSourceKind::kImageDirectory) return 0;
  return static_cast<int>(impl_->capture->get(cv::CAP_PROP_FRAME_WIDTH));
}
int Camera::height_px() const {
  if (impl_->kind == CameraSourceKind::kImageDirectory) return 0;
  return static_cast<int>(impl_->capture->get(cv::CAP_PROP_FRAME_HEIGHT));
}
double Camera::fps() const { return impl_->fps; }
double Camera::exposure_s() const { return impl_->exposure_s; }
double Camera::gain() const { return impl_->gain; }

}  // namespace roughscan::hw
