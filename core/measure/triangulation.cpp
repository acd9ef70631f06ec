#include "core/measure/triangulation.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/base/math.hpp"

namespace roughscan::core {

namespace {
using core::kNaN;  // core/base/math.hpp
}  // namespace

Triangulator::Triangulator(const Calibration& c, int stripe, TriangulationMode mode, double pan_rad,
                           double tilt_rad)
    : camera_(c.camera), mode_(mode) {
  if (stripe < 0 || stripe >= static_cast<int>(c.lasers.size()))
    throw std::invalid_argument("triangulation: stripe " + std::to_string(stripe) +
                                " but the calibration has " + std::to_string(c.lasers.size()) +
                                " laser plane(s)");
  for (double k : camera_.distortion) distorted_ = distorted_ || k != 0.0;
  normal_ = c.lasers[stripe].normal_camera;
  offset_m_ = c.lasers[stripe].offset_m;
  robot_from_camera_ = RobotFromCameraAt(c, pan_rad, tilt_rad);
  // Linear model tables from the exact model around height 0 (central difference of 1 px).
  const int rows = camera_.height_px;
  u_zero_.assign(rows, kNaN);
  u_ground_.assign(rows, kNaN);
  dz_du_.assign(rows, kNaN);
  y_ground_.assign(rows, kNaN);
  for (int r = 0; r < rows; ++r) {
    const double u0 = ColumnForHeight(r, 0.0);
    u_zero_[r] = u0;
    if (!std::isfinite(u0)) continue;
    Eigen::Vector3d a, b, g;
    if (!ExactPoint(r, u0 - 0.5, a) || !ExactPoint(r, u0 + 0.5, b) || !ExactPoint(r, u0, g))
      continue;
    u_ground_[r] = u0;
    dz_du_[r] = b.z() - a.z();
    y_ground_[r] = g.y();
  }
}

// Normalised undistorted ray for a pixel: inverts the OpenCV (k1, k2, p1, p2, k3) model by
// fixed-point iteration (converges in a few steps for moderate distortion).
Eigen::Vector3d Triangulator::Undistorted(double u, double v) const {
  const double xd = (u - camera_.cx_px) / camera_.fx_px;
  const double yd = (v - camera_.cy_px) / camera_.fy_px;
  if (!distorted_) return Eigen::Vector3d(xd, yd, 1.0);
  const auto& d = camera_.distortion;
  const double k1 = d.size() > 0 ? d[0] : 0, k2 = d.size() > 1 ? d[1] : 0;
  const double p1 = d.size() > 2 ? d[2] : 0, p2 = d.size() > 3 ? d[3] : 0;
  const double k3 = d.size() > 4 ? d[4] : 0;
  double x = xd, y = yd;
  for (int it = 0; it < 20; ++it) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return Eigen::Vector3d(x, y, 1.0);
}

bool Triangulator::ExactPoint(double row, double col_px, Eigen::Vector3d& robot) const {
  const Eigen::Vector3d ray = Undistorted(col_px, row);
  const double denom = normal_.dot(ray);
  if (std::abs(denom) < 1e-12) return false;
  const double s = offset_m_ / denom;
  if (!(s > 0)) return false;
  robot = robot_from_camera_ * (s * ray);
  return true;
}

bool Triangulator::ToRobot(int row, double col_px, double& lateral_m, double& height_m) const {
  lateral_m = height_m = kNaN;
  if (!std::isfinite(col_px) || row < 0 || row >= camera_.height_px) return false;
  if (mode_ == TriangulationMode::kLinear) {
    if (!std::isfinite(u_ground_[row])) return false;
    height_m = (col_px - u_ground_[row]) * dz_du_[row];
    lateral_m = y_ground_[row];
    return true;
  }
  Eigen::Vector3d p;
  if (!ExactPoint(row, col_px, p)) return false;
  lateral_m = p.y();
  height_m = p.z();
  return true;
}

double Triangulator::ColumnForHeight(int row, double height_m) const {
  double column = kNaN;
  ColumnsForHeights(row, {&height_m, 1}, {&column, 1});
  return column;
}

void Triangulator::ColumnsForHeights(int row, std::span<const double> heights_m,
                                     std::span<double> columns) const {
  // Height along the row as a function of the column: h(u) = z of the exact point, NaN
  // where the ray misses the plane. For each height, the first sign change of
  // h(u) - height between two finite points of a coarse scan over [-width, 2 width), then
  // bisection; the scan's h(u) serve every height.
  const double w = camera_.width_px;
  const auto z = [&](double u) {
    Eigen::Vector3d p;
    return ExactPoint(row, u, p) ? p.z() : kNaN;
  };
  constexpr int kSteps = 96;
  double scan_z[kSteps + 1];
  double scan_u[kSteps + 1];
  for (int i = 0; i <= kSteps; ++i) {
    scan_u[i] = i == 0 ? -w : -w + 3 * w * i / kSteps;
    scan_z[i] = z(scan_u[i]);
  }
  for (std::size_t k = 0; k < heights_m.size(); ++k) {
    const double height_m = heights_m[k];
    columns[k] = kNaN;
    double fa = scan_z[0] - height_m;
    for (int i = 1; i <= kSteps; ++i) {
      const double fb = scan_z[i] - height_m;
      if (std::isfinite(fa) && std::isfinite(fb) && (fa <= 0) != (fb <= 0)) {
        // Bisection, at most 60 halvings. Once lo and hi are neighbouring doubles the
        // midpoint is one of them and neither moves again (f(lo) keeps lo's sign, f(hi)
        // the other), so stopping there gives the same column as the 60 halvings.
        double lo = scan_u[i - 1], hi = scan_u[i], flo = fa;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          if (mid == lo || mid == hi) break;
          const double fm = z(mid) - height_m;
          if (!std::isfinite(fm)) break;
          if ((fm <= 0) == (flo <= 0)) {
            lo = mid;
            flo = fm;
          } else {
            hi = mid;
          }
        }
        columns[k] = 0.5 * (lo + hi);
        break;
      }
      fa = fb;
    }
  }
}

}  // namespace roughscan::core
