// Reading and writing frames through OpenImageIO (in io/media.hpp's module): 8-bit PNG
// (the default), or OpenEXR holding linear floats (value / 255, half precision, which
// keeps every 8-bit level).
// Every file written here is a function of its pixels alone: formats that record a date
// (OpenEXR and TIFF write `DateTime`) get SOURCE_DATE_EPOCH's, or the Unix epoch's when
// it is unset, never the wall clock, so a rerun gives the same bytes.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace roughscan::hw {

// Writes a CV_8UC3 BGR image; the format follows the extension (.png, .exr, .tif).
// Throws std::runtime_error naming the file.
void WriteFrameImage(const std::string& path, const cv::Mat& bgr);

// Writes `pixels` as they are (CV_8U, CV_16U or CV_32F, 1-4 channels, channel order as
// stored: pass RGB for colour files); the format follows the extension. Throws
// std::runtime_error naming the file.
void WriteImage(const std::string& path, const cv::Mat& pixels);

// The date written into image files: "YYYY:MM:DD HH:MM:SS" (UTC) of the environment's
// SOURCE_DATE_EPOCH (seconds since 1970) when it is a valid number, else "1970:01:01
// 00:00:00".
std::string ReproducibleDateTime();

// Reads any image OpenImageIO knows into CV_8UC3 BGR (grey is replicated, alpha dropped,
// float images are taken as value / 255 scaled back and rounded). Throws
// std::runtime_error naming the file.
cv::Mat ReadFrameImage(const std::string& path);

}  // namespace roughscan::hw
