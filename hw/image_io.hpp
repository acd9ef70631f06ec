// Reading and writing frames through OpenImageIO: 8-bit PNG (the default), or OpenEXR
// holding linear floats (value / 255, half precision, which keeps every 8-bit level).
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace roughscan::hw {

// Writes a CV_8UC3 BGR image; the format follows the extension (.png, .exr, .tif).
// Throws std::runtime_error naming the file.
void WriteFrameImage(const std::string& path, const cv::Mat& bgr);

// Reads any image OpenImageIO knows into CV_8UC3 BGR (grey is replicated, alpha dropped,
// float images are taken as value / 255 scaled back and rounded). Throws
// std::runtime_error naming the file.
cv::Mat ReadFrameImage(const std::string& path);

}  // namespace roughscan::hw
