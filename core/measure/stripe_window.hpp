// The stripe search window (the paper's Fig. 2 rectangle): where each laser stripe can
// appear. "auto" derives it from the calibration: on every row, the columns where the
// laser plane's points at robot heights -max_height_m and +max_height_m appear, bounded
// over all rows, widened by a margin for sub-pixel neighbourhoods and clipped to the image.
// With several planes whose windows would overlap, neighbouring windows are cut at the
// midpoint of their ground-level columns, so each window holds one stripe.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"

namespace roughscan::core {

// One window per laser plane. Throws std::invalid_argument when a plane is never seen, or
// when two planes coincide or cross inside the image (CheckPlanesApart).
std::vector<cv::Rect> AutoStripeWindows(const Calibration& calibration, double max_height_m,
                                        double pan_rad = 0.0, double tilt_rad = 0.0);

// Throws std::invalid_argument naming the two planes and the row when two laser planes'
// ground-level columns come within 1 px of each other or change order on some image row
// (the planes coincide or cross in the field of view: their stripes cannot be told apart).
void CheckPlanesApart(const Calibration& calibration, double pan_rad = 0.0, double tilt_rad = 0.0);

// "x,y,w,h" in pixels, clipped to the image; throws std::invalid_argument naming the text
// when it does not parse or leaves less than 3 x 1 pixels inside the image.
cv::Rect ParseStripeWindow(const std::string& text, cv::Size image_size);

}  // namespace roughscan::core
