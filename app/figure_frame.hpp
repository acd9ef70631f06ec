// A frame around an image figure that OpenCV draws (the navigation figures, issue 20): a
// title band above, and below it a legend (colour swatches with labels) and, for a
// top view in metres, axis ticks every metre and a 1 m scale bar. The image itself is left
// as it is, so what was measured is not resampled.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace roughscan::app {

struct LegendEntry {
  cv::Scalar bgr;
  std::string label;
};

// Metric geometry of a top view: pixel (0, rows - 1) is world (x0_m, y0_m); a pixel is
// metres_per_px wide and high; x to the right, y up.
struct TopViewScale {
  double x0_m = 0.0, y0_m = 0.0;
  double metres_per_px = 0.0;  // 0: not a metric view (no ticks, no scale bar)
};

// `image` (CV_8UC3) with the title above and the legend, ticks and scale bar below.
cv::Mat FramedFigure(const cv::Mat& image, const std::string& title,
                     const std::vector<LegendEntry>& legend, const TopViewScale& scale = {});

// `image` (8-bit grey, BGR or BGRA) as a PNG file (io/png_write.hpp, no image module),
// written like the run's other files (WriteFileAtomic: a temporary file renamed into place).
// Throws std::runtime_error naming the file.
void WritePngFile(const std::string& path, const cv::Mat& image);

}  // namespace roughscan::app
