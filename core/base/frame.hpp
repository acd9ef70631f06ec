// One captured image and the state of the sensor head when it was taken. Every backend
// (simulator, real camera, recording) produces these; the core never asks where from.
#pragma once

#include <cstdint>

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
};

}  // namespace roughscan::core
