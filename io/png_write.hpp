// PNG encoding through libpng alone (no OpenCV codec module, no OpenImageIO): the figures
// and the report's camera frame a run writes, so that a run which reads no image file does
// not load io/media.hpp's module. Deterministic: the bytes are a function of the pixels
// (no time chunk, fixed compression settings).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace roughscan::io {

// An 8-bit image (CV_8UC1 grey, CV_8UC3 BGR or CV_8UC4 BGRA, as OpenCV holds them) as PNG
// bytes. Throws std::invalid_argument for any other type or an empty image.
std::vector<unsigned char> EncodePng(const cv::Mat& image);

}  // namespace roughscan::io
