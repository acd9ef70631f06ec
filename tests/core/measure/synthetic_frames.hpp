// Analytic test frames for the measuring core (tests and benchmarks): the default head
// looking at flat textured ground that has moved forward by `travel_m`, with a laser stripe
// whose true column on each row is that of the laser plane meeting a known height profile
// z(y). The stripe is a Gaussian line of known width, so sub-pixel truth is exact.
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"
#include "core/measure/ground_motion.hpp"
#include "core/measure/triangulation.hpp"

namespace roughscan::core::testing {

// Grey texture of the ground at world point (x, y): incommensurate sinusoids (periods 6 to
// 37 mm, several directions) — band-limited so the image is not aliased, aperiodic enough
// that a patch matches in one place only. Range about 30..150.
inline double GroundTexture(double x, double y) {
  constexpr double kTwoPi = 6.283185307179586;
  struct Wave {
    double kx, ky, period_m, amp, phase;
  };
  static constexpr Wave kWaves[] = {{1.0, 0.0, 0.0371, 16, 0.0},   {0.8, 0.6, 0.0233, 14, 1.1},
                                    {-0.3, 0.95, 0.0179, 12, 2.3}, {0.6, -0.8, 0.0127, 11, 0.7},
                                    {0.95, 0.31, 0.0089, 9, 4.1},  {-0.7, 0.71, 0.0067, 7, 5.2},
                                    {0.2, 0.98, 0.0293, 10, 3.3},  {0.99, -0.1, 0.0151, 9, 1.9}};
  double t = 90;
  for (const Wave& w : kWaves)
    t += w.amp * std::sin(kTwoPi * (w.kx * x + w.ky * y) / w.period_m + w.phase);
  return t;
}

struct StripeSpec {
  std::function<double(double)> height_of_lateral = [](double) { return 0.0; };
  double sigma_px = 1.2;     // Gaussian stripe width
  double amplitude = 140.0;  // added to the red channel
};

// True stripe column on `row` for the profile z(y) (NaN when not found): bisection on
// g(u) = z_plane(u) - z(y_plane(u)) near the ground column.
inline double TrueStripeColumn(const Triangulator& tri, int row,
                               const std::function<double(double)>& z_of_y) {
  const double u0 = tri.GroundColumn(row);
  if (!std::isfinite(u0)) return std::nan("");
  const auto g = [&](double u) {
    Eigen::Vector3d p;
    if (!tri.ExactPoint(row, u, p)) return std::nan("");
    return p.z() - z_of_y(p.y());
  };
  double lo = u0 - 200, hi = u0 + 200;
  double glo = g(lo);
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double gm = g(mid);
    if ((gm <= 0) == (glo <= 0)) {
      lo = mid;
      glo = gm;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// Renders the frame with the robot `travel_m` forward of the origin. `columns` receives
// the true stripe column per row of laser plane 0 when non-null.
inline void RenderFrame(const Calibration& cal, double travel_m, const StripeSpec& stripe,
                        cv::Mat& bgr, std::vector<double>* columns = nullptr) {
  const int w = cal.camera.width_px, h = cal.camera.height_px;
  bgr.create(h, w, CV_8UC3);
  const GroundMotion ground(cal);
  std::vector<float> red(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r) {
    cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < w; ++c) {
      Eigen::Vector3d g;
      double t = 60;
      if (ground.BackProject(c, r, g)) t = GroundTexture(g.x() + travel_m, g.y());
      row[c] = cv::Vec3b(cv::saturate_cast<uchar>(0.6 * t), cv::saturate_cast<uchar>(t), 0);
      red[static_cast<std::size_t>(r) * w + c] = static_cast<float>(0.7 * t);
    }
  }
  if (columns) columns->assign(h, std::nan(""));
  for (std::size_t p = 0; p < cal.lasers.size(); ++p) {
    const Triangulator tri(cal, static_cast<int>(p), TriangulationMode::kExact);
    for (int r = 0; r < h; ++r) {
      const double u = TrueStripeColumn(tri, r, stripe.height_of_lateral);
      if (!std::isfinite(u)) continue;
      if (p == 0 && columns) (*columns)[r] = u;
      const int c0 = std::max(0, static_cast<int>(u - 5 * stripe.sigma_px));
      const int c1 = std::min(w - 1, static_cast<int>(u + 5 * stripe.sigma_px) + 1);
      for (int c = c0; c <= c1; ++c) {
        const double d = (c - u) / stripe.sigma_px;
        red[static_cast<std::size_t>(r) * w + c] +=
            static_cast<float>(stripe.amplitude * std::exp(-0.5 * d * d));
      }
    }
  }
  for (int r = 0; r < h; ++r) {
    cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < w; ++c)
      row[c][2] = cv::saturate_cast<uchar>(red[static_cast<std::size_t>(r) * w + c]);
  }
}

}  // namespace roughscan::core::testing
