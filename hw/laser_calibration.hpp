// Laser plane calibration: the stripe on a flat plane at several known heights (a board
// on gauge blocks under the head). Each stripe pixel's ray meets its known plane in one 3D
// point; the light sheet is the least-squares plane through all of them (smallest singular
// vector of the centred points). The stripe is found per image row by the measurement's
// own extractor (core/measure/stripe_extractor.hpp), so that calibration and measurement
// locate the same stripe the same way, on the signal red minus the mean of green and blue
// (or red minus a laser-off background's red), clipped at zero as the measurement's frame
// difference is; sub-pixel by the extractor's centroid unless told otherwise.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"
#include "core/measure/stripe_extractor.hpp"

namespace roughscan::hw {

struct StripeView {
  cv::Mat bgr;                  // laser on
  cv::Mat background;           // laser off, same pose (may be empty)
  double plane_height_m = 0.0;  // robot-frame z of the flat plane
  std::string name;
};

// The calibration's extractor settings: sub-pixel by centroid (a plane fitted to whole
// pixel columns would carry their quantisation), no weak-row rejection (the minimum peak
// below decides which rows have a stripe).
inline core::StripeExtractorOptions CalibrationExtractorOptions() {
  core::StripeExtractorOptions options;
  options.extraction = core::Extraction::kCentroid;
  return options;
}

// Sub-pixel stripe column per row (NaN where the peak is below `min_peak_levels`).
std::vector<double> FindStripeColumns(
    const cv::Mat& bgr, const cv::Mat& background, double min_peak_levels = 20.0,
    const core::StripeExtractorOptions& options = CalibrationExtractorOptions());

struct LaserPlaneFit {
  core::LaserPlane plane;  // camera frame; normal oriented like `head`'s first laser
  double rms_residual_m = 0.0;
  int points = 0;
  std::vector<int> points_per_view;
};

// `head` provides the intrinsics (with distortion) and robot_from_camera. Needs points
// from at least two heights; throws std::runtime_error naming the view at fault.
LaserPlaneFit FitLaserPlane(const core::Calibration& head, const std::vector<StripeView>& views);

}  // namespace roughscan::hw
