// Two-frame differencing of the red channel inside the stripe window (the paper, §3.1):
// the previous frame, moved by the measured surface motion, is subtracted from the
// current one and the positive part kept,
//   D(u, v) = max(0, R_cur(u, v) - R_prev(H (u, v))),
// so the stationary laser stripe survives and the moving surface texture cancels.
// H maps a current pixel to where the same ground point was in the previous frame (a
// ground-plane homography, core/ground_motion.hpp; the identity for a fixed background
// image); R_prev is sampled bilinearly, and pixels whose source lies off the image are 0.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace roughscan::core {

// Which code computes RedDifference; all give the same bits (a test checks it). kBest takes
// the widest the processor runs: sixteen pixels per step with AVX2 (x86-64, checked at run
// time), eight with the 128-bit vectors of OpenCV's universal intrinsics (SSE2, NEON),
// scalar code at image borders. kVector128 leaves out AVX2; kScalar is the per-pixel
// reference (bench/pipeline_benchmark.cpp's baseline).
enum class DifferenceKernel { kBest, kVector128, kScalar };

// `current`, `previous`: CV_8UC1 red planes of the same size; `window` inside them
// (std::invalid_argument otherwise); `diff` receives CV_16UC1 of window size holding 256 D
// (8.8 fixed point, so sub-pixel peak fits keep 1/256 grey level), reallocated only when
// the size changes. Bilinear weights are 8-bit (1/256 px).
void RedDifference(const cv::Mat& current, const cv::Mat& previous, const cv::Rect& window,
                   const Eigen::Matrix3d& prev_from_cur, cv::Mat& diff,
                   DifferenceKernel kernel = DifferenceKernel::kBest);

// The red channel's exposure over a rectangle, gathered while a plane is extracted: its
// brightest red value and how many red values are saturated (255).
struct RedExposure {
  int max_red = 0;
  long long saturated = 0;
};

// Copies channel `channel` (0 blue, 1 green, 2 red) of a BGR image inside `rect` into
// `plane` at the same position (`plane`: CV_8UC1 of the image size; pixels outside `rect`
// are left as they are). With `exposure`, also measures the red channel inside `rect`.
void ExtractChannel(const cv::Mat& bgr, int channel, const cv::Rect& rect, cv::Mat& plane,
                    RedExposure* exposure = nullptr);

// The chroma plane max(0, R - G) of a BGR image inside `rect`, written like ExtractChannel.
void ExtractRedMinusGreen(const cv::Mat& bgr, const cv::Rect& rect, cv::Mat& plane,
                          RedExposure* exposure = nullptr);

}  // namespace roughscan::core
