#include "core/measure/stripe_window.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/measure/triangulation.hpp"

namespace roughscan::core {

namespace {
constexpr int kMarginPx = 3;            // room for the sub-pixel neighbourhood at the window edges
constexpr double kMinPlaneGapPx = 1.0;  // closer ground columns: the stripes coincide

// CheckPlanesApart on the planes' exact triangulators (their ground-level columns).
void CheckGroundColumnsApart(const std::vector<Triangulator>& planes, int rows) {
  const int n = static_cast<int>(planes.size());
  for (int a = 0; a < n; ++a) {
    const Triangulator& ta = planes[a];
    for (int b = a + 1; b < n; ++b) {
      const Triangulator& tb = planes[b];
      // d(r) = u_a(r) - u_b(r) on the rows where both meet the ground: it must keep one
      // sign and stay at least kMinPlaneGapPx from 0 on every row.
      int sign = 0;
      for (int r = 0; r < rows; ++r) {
        const double d = ta.GroundColumn(r) - tb.GroundColumn(r);
        if (!std::isfinite(d)) continue;
        const int s = d > 0 ? 1 : -1;
        if (std::abs(d) < kMinPlaneGapPx || (sign != 0 && s != sign))
          throw std::invalid_argument(
              "laser planes " + std::to_string(a) + " and " + std::to_string(b) +
              (std::abs(d) < kMinPlaneGapPx ? " coincide" : " cross") + " inside the image (row " +
              std::to_string(r) + ": ground columns " + std::to_string(ta.GroundColumn(r)) +
              " and " + std::to_string(tb.GroundColumn(r)) + ")");
        sign = s;
      }
    }
  }
}

// One exact triangulator per laser plane of the calibration.
std::vector<Triangulator> ExactTriangulators(const Calibration& c, double pan_rad,
                                             double tilt_rad) {
  std::vector<Triangulator> planes;
  planes.reserve(c.lasers.size());
  for (int p = 0; p < static_cast<int>(c.lasers.size()); ++p)
    planes.emplace_back(c, p, TriangulationMode::kExact, pan_rad, tilt_rad);
  return planes;
}

}  // namespace

void CheckPlanesApart(const Calibration& c, double pan_rad, double tilt_rad) {
  CheckGroundColumnsApart(ExactTriangulators(c, pan_rad, tilt_rad), c.camera.height_px);
}

std::vector<cv::Rect> AutoStripeWindows(const Calibration& c, double max_height_m, double pan_rad,
                                        double tilt_rad) {
  const int width = c.camera.width_px, height = c.camera.height_px;
  const int planes = static_cast<int>(c.lasers.size());
  // Each plane's triangulator is built once: its ground table gives the columns of height
  // 0, one scan per row the columns of -max_height_m and +max_height_m.
  const std::vector<Triangulator> triangulators = ExactTriangulators(c, pan_rad, tilt_rad);
  std::vector<double> lo(planes, 1e300), hi(planes, -1e300), ground(planes, 0.0);
  const double extremes_m[2] = {-max_height_m, max_height_m};
  for (int p = 0; p < planes; ++p) {
    const Triangulator& tri = triangulators[p];
    int ground_rows = 0;
    for (int r = 0; r < height; ++r) {
      double extreme_columns[2];
      tri.ColumnsForHeights(r, extremes_m, extreme_columns);
      for (double u : {extreme_columns[0], tri.ColumnForHeightZero(r), extreme_columns[1]}) {
        if (!std::isfinite(u)) continue;
        lo[p] = std::min(lo[p], u);
        hi[p] = std::max(hi[p], u);
      }
      // Ground-level columns count only inside the image: a plane whose ground line lies
      // beyond the image edge is never seen on level ground.
      const double u0 = tri.GroundColumn(r);
      if (std::isfinite(u0) && u0 >= 0.0 && u0 <= width - 1.0) {
        ground[p] += u0;
        ++ground_rows;
      }
    }
    if (ground_rows == 0 || !(hi[p] >= lo[p]))
      throw std::invalid_argument("stripe window: laser plane " + std::to_string(p) +
                                  " does not meet the ground inside the image");
    ground[p] /= ground_rows;
  }
  CheckGroundColumnsApart(triangulators, height);
  // Cut overlapping neighbours at the midpoint of their mean ground columns.
  std::vector<int> order(planes);
  for (int p = 0; p < planes; ++p) order[p] = p;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return ground[a] < ground[b]; });
  for (int i = 0; i + 1 < planes; ++i) {
    const int a = order[i], b = order[i + 1];
    if (hi[a] + kMarginPx >= lo[b] - kMarginPx) {
      const double mid = 0.5 * (ground[a] + ground[b]);
      hi[a] = std::min(hi[a], mid - kMarginPx - 1.0);
      lo[b] = std::max(lo[b], mid + kMarginPx + 1.0);
    }
  }
  std::vector<cv::Rect> windows(planes);
  for (int p = 0; p < planes; ++p) {
    const int x0 = std::clamp(static_cast<int>(std::floor(lo[p])) - kMarginPx, 0, width - 1);
    const int x1 = std::clamp(static_cast<int>(std::ceil(hi[p])) + kMarginPx, 0, width - 1);
    windows[p] = cv::Rect(x0, 0, std::max(3, x1 - x0 + 1), height) & cv::Rect(0, 0, width, height);
  }
  return windows;
}

cv::Rect ParseStripeWindow(const std::string& text, cv::Size size) {
  int x = 0, y = 0, w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &x, &y, &w, &h, &tail) != 4 || w <= 0 || h <= 0)
    throw std::invalid_argument("stripe window must be x,y,w,h in pixels, got '" + text + "'");
  const cv::Rect r = cv::Rect(x, y, w, h) & cv::Rect({0, 0}, size);
  if (r.width < 3 || r.height < 1)
    throw std::invalid_argument(
        "stripe window '" + text + "' leaves less than 3x1 pixels inside the " +
        std::to_string(size.width) + "x" + std::to_string(size.height) + " image");
  return r;
}

}  // namespace roughscan::core
