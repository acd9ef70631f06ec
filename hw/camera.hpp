// The real camera, or a stand-in for it: an OpenCV VideoCapture on a V4L2 device (index
// "0" or "/dev/video0"), a video file (read through FFmpeg), an image sequence (a printf
// pattern "dir/frame_%06d.png", or a directory of images in name order). Pixel format
// (hw/camera_format.hpp), size, rate, manual exposure and gain are set on devices and each
// set() is checked: what the driver refuses or changes is reported, not assumed. The head's
// automatic exposure/gain loop (core/measure/exposure_control.hpp, the same the simulated camera
// runs) runs here, on our side of the driver. Each frame says how the source delivered it
// (core::PixelFormat: the device's negotiated FOURCC, the video's codec, or the image file type),
// which picks the stripe signal under processing.stripe_signal: auto.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/base/frame.hpp"
#include "core/measure/exposure_control.hpp"
#include "hw/camera_format.hpp"

namespace roughscan::hw {

// A camera that cannot be used: `absent` (no such device/file) or `busy` (it exists but
// cannot be opened, typically another program streams from it).
class CameraError : public std::runtime_error {
 public:
  CameraError(const std::string& message, bool absent, bool busy)
      : std::runtime_error(message), absent_(absent), busy_(busy) {}
  bool absent() const { return absent_; }
  bool busy() const { return busy_; }

 private:
  bool absent_;
  bool busy_;
};

enum class CameraSourceKind { kDevice, kVideoFile, kImagePattern, kImageDirectory };

// How a source string is read: digits or /dev/video* are devices, a '%' makes a printf
// pattern, an existing directory is an image sequence, anything else a video file.
CameraSourceKind ClassifyCameraSource(const std::string& source);

// How frames of a capture FOURCC were delivered: MJPG/JPEG are mjpeg (JPEG, 4:2:0 chroma),
// YUYV/YUY2 yuyv (4:2:2); anything else counts as full colour (rgb).
core::PixelFormat PixelFormatOfFourcc(int fourcc);
// An image file's: .jpg/.jpeg (any case) mjpeg, other formats rgb.
core::PixelFormat PixelFormatOfFile(const std::string& path);

struct CameraOptions {
  std::string source = "0";
  int width_px = 320;
  int height_px = 240;
  double fps = 10.0;
  // Devices only (files deliver what they hold): hw/camera_format.hpp.
  CameraFormatRequest pixel_format = CameraFormatRequest::kAuto;
  // Manual start values; with exposure_control.enabled the loop moves them from here.
  double exposure_s = 0.005;
  double gain = 1.0;
  // Device units of gain that mean a factor of 1 (0: the device's value at open, or 1).
  double gain_device_unity = 0.0;
  core::ExposureControlConfig exposure_control;
};

class Camera {
 public:
  Camera();
  ~Camera();
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  // Opens the source; throws CameraError naming it.
  void Open(const CameraOptions& options);
  // The next frame (index, time, exposure, gain filled; laser/pan/tilt left to the head).
  // Returns false at the end of a file or sequence; throws CameraError when a device
  // stops delivering.
  bool Read(core::Frame& frame);

  CameraSourceKind kind() const;
  // One line per control: what was asked, what the device reports, or that it is
  // unsupported. Empty for files.
  const std::vector<std::string>& control_report() const;
  int width_px() const;
  int height_px() const;
  double fps() const;
  double exposure_s() const;
  double gain() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roughscan::hw
