// One captured image and the state of the sensor head when it was taken. Every backend
// (simulator, real camera, recording) produces these; the core never asks where from.
#pragma once

#include <cstdint>
#include <limits>

#include <opencv2/core.hpp>

#include "core/base/choice.hpp"

namespace roughscan::core {

// How the camera delivered a frame before it was decoded to BGR (sensor.camera.pixel_format
// in the simulator; the negotiated V4L2 format, or the file type, on the real camera):
// rgb, full colour at every pixel; yuyv, 4:2:2 (one chroma pair per two pixels of a row);
// mjpeg, JPEG with 4:2:0 chroma (one chroma pair per 2 x 2 pixels, quantised in 8 x 8
// blocks). The stripe signal follows it (processing.stripe_signal: auto).
enum class PixelFormat { kRgb, kYuyv, kMjpeg };
inline constexpr ChoiceTable<PixelFormat, 3> kPixelFormatNames{
    {{PixelFormat::kRgb, "rgb"}, {PixelFormat::kYuyv, "yuyv"}, {PixelFormat::kMjpeg, "mjpeg"}}};
constexpr const auto& ChoiceNames(PixelFormat) { return kPixelFormatNames; }

struct Frame {
  cv::Mat bgr;             // CV_8UC3, OpenCV channel order (blue, green, red)
  std::int64_t index = 0;  // frame number since the start of the stream
  double time_s = 0.0;     // capture time (middle of the exposure)
  bool laser_on = true;
  double pan_rad = 0.0;  // pan/tilt unit angles; 0, 0 is the measuring pose
  double tilt_rad = 0.0;
  double exposure_s = 0.0;  // 0 when the backend does not know
  double gain = 1.0;
  double laser_power_mw = 0.0;  // the laser's power for this frame; 0 when not known
  // The exposure meter's stripe contrast of this frame (core::MeterStripe: the median row's
  // peak above its median in robust standard deviations); NaN when not metered.
  double stripe_contrast = std::numeric_limits<double>::quiet_NaN();
  PixelFormat pixel_format = PixelFormat::kRgb;  // how the camera delivered it
};

}  // namespace roughscan::core
