// One captured image and the state of the sensor head when it was taken. Every backend
// (simulator, real camera, recording) produces these; the core never asks where from.
#pragma once

#include <cstdint>
#include <limits>

#include <opencv2/core.hpp>

namespace roughscan::core {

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
};

}  // namespace roughscan::core
