#include "app/figure_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "app/sweep_store.hpp"
#include "io/png_write.hpp"

namespace roughscan::app {

namespace {

const cv::Scalar kInk(0, 0, 0), kPaper(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.45;

void Text(cv::Mat& m, const std::string& s, cv::Point at, double scale = kTextScale) {
  cv::putText(m, s, at, kFont, scale, kInk, 1, cv::LINE_AA);
}

// Ticks every metre along the bottom (x) and the left (y) edge of the image placed at
// `origin` in `canvas`, with labels in metres; then a 1 m scale bar at `bar`.
void DrawMetricAxes(cv::Mat& canvas, cv::Point origin, const cv::Size& image, const TopViewScale& s,
                    cv::Point bar) {
  const double px_per_m = 1.0 / s.metres_per_px;
  const double x1 = s.x0_m + image.width * s.metres_per_px;
  for (double x = std::ceil(s.x0_m); x <= x1; x += 1.0) {
    const int u = origin.x + static_cast<int>(std::lround((x - s.x0_m) * px_per_m));
    const int v = origin.y + image.height;
    cv::line(canvas, {u, v + 1}, {u, v + 5}, kInk, 1);
    Text(canvas, std::to_string(static_cast<int>(std::lround(x))), {u - 4, v + 18}, 0.4);
  }
  Text(canvas, "x [m]", {origin.x + image.width - 40, origin.y + image.height + 34}, 0.4);
  const double y1 = s.y0_m + image.height * s.metres_per_px;
  for (double y = std::ceil(s.y0_m); y <= y1; y += 1.0) {
    const int v = origin.y + image.height - static_cast<int>(std::lround((y - s.y0_m) * px_per_m));
    cv::line(canvas, {origin.x - 6, v}, {origin.x - 2, v}, kInk, 1);
    Text(canvas, std::to_string(static_cast<int>(std::lround(y))), {origin.x - 28, v + 4}, 0.4);
  }
  Text(canvas, "y [m]", {2, origin.y - 8}, 0.4);
  const int len = static_cast<int>(std::lround(px_per_m));
  cv::rectangle(canvas, {bar.x - len, bar.y}, {bar.x, bar.y + 6}, kInk, cv::FILLED);
  Text(canvas, "1 m", {bar.x + 6, bar.y + 7});
}

}  // namespace

// Layout: margin for the y ticks on the left, the title band above, below the image the
// x ticks (metric views), the legend swatches in one row and the scale bar.
cv::Mat FramedFigure(const cv::Mat& image, const std::string& title,
                     const std::vector<LegendEntry>& legend, const TopViewScale& scale) {
  const bool metric = scale.metres_per_px > 0.0;
  const int left = metric ? 40 : 8, top = metric ? 44 : 30, right = 8;
  const int below = (metric ? 40 : 8) + 24;
  int legend_px = left;
  for (const LegendEntry& e : legend) {
    int baseline = 0;
    legend_px += 30 + cv::getTextSize(e.label, kFont, kTextScale, 1, &baseline).width;
  }
  const int width = std::max({image.cols + left + right, legend_px + right, 480});
  cv::Mat canvas(image.rows + top + below, width, CV_8UC3, kPaper);
  image.copyTo(canvas(cv::Rect(left, top, image.cols, image.rows)));
  cv::rectangle(canvas, cv::Rect(left - 1, top - 1, image.cols + 2, image.rows + 2), kInk, 1);
  Text(canvas, title, {8, 20}, 0.5);
  // The legend row.
  int x = left;
  const int y = top + image.rows + (metric ? 40 : 8) + 6;
  for (const LegendEntry& e : legend) {
    cv::rectangle(canvas, cv::Rect(x, y, 12, 12), e.bgr, cv::FILLED);
    cv::rectangle(canvas, cv::Rect(x, y, 12, 12), kInk, 1);
    Text(canvas, e.label, {x + 16, y + 11});
    int baseline = 0;
    x += 16 + cv::getTextSize(e.label, kFont, kTextScale, 1, &baseline).width + 14;
  }
  // The scale bar in the title band's right end.
  if (metric) DrawMetricAxes(canvas, {left, top}, image.size(), scale, {width - 50, 10});
  return canvas;
}

void WritePngFile(const std::string& path, const cv::Mat& image) {
  const std::vector<unsigned char> png = io::EncodePng(image);
  WriteFileAtomic(path, std::string(png.begin(), png.end()));
}

}  // namespace roughscan::app
