// Triangulation against planes at known heights, the paper's 1.2 mm per pixel, the linear
// small-angle mode, and distortion.
#include "core/measure/triangulation.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "core/measure/ground_motion.hpp"

namespace roughscan::core {
namespace {

// Pixel of the robot-frame point (x, y, z) in the default head (no distortion).
Eigen::Vector2d PixelOf(const Calibration& c, const Eigen::Vector3d& p) {
  Eigen::Vector2d px;
  EXPECT_TRUE(GroundMotion(c).Project(p, px));
  return px;
}

TEST(TriangulationTest, ExactModeRecoversPointsOnTheLaserPlane) {
  const Calibration c = DefaultCalibration();
  const Triangulator tri(c, 0, TriangulationMode::kExact);
  for (double y : {-0.08, 0.0, 0.05})
    for (double z : {-0.04, 0.0, 0.012, 0.05}) {
      // Points on the plane x = 0.27 m; the row of the projection is not an integer, so
      // use the exact model with the fractional row directly.
      const Eigen::Vector2d px = PixelOf(c, Eigen::Vector3d(0.27, y, z));
      Eigen::Vector3d back;
      ASSERT_TRUE(tri.ExactPoint(px.y(), px.x(), back));
      EXPECT_NEAR(back.x(), 0.27, 1e-9);
      EXPECT_NEAR(back.y(), y, 1e-9);
      EXPECT_NEAR(back.z(), z, 1e-9);
    }
}

TEST(TriangulationTest, DefaultHeadResolvesAbout1Point2MmPerPixel) {
  const Calibration c = DefaultCalibration();
  const Triangulator tri(c, 0, TriangulationMode::kExact);
  const int mid = c.camera.height_px / 2;
  EXPECT_NEAR(tri.HeightPerPixel(mid), 0.0012, 0.00005);
  EXPECT_NEAR(tri.GroundColumn(mid), c.camera.cx_px, 0.01);  // flat ground at the centre
  // One pixel of displacement in the exact model at height 0.
  double y0, z0, y1, z1;
  ASSERT_TRUE(tri.ToRobot(mid, tri.GroundColumn(mid), y0, z0));
  ASSERT_TRUE(tri.ToRobot(mid, tri.GroundColumn(mid) + 1, y1, z1));
  EXPECT_NEAR(z0, 0.0, 1e-12);
  EXPECT_NEAR(z1 - z0, 0.0012, 0.00005);
}

TEST(TriangulationTest, LinearModeIsTheSmallAngleApproximation) {
  const Calibration c = DefaultCalibration();
  const Triangulator exact(c, 0, TriangulationMode::kExact);
  const Triangulator linear(c, 0, TriangulationMode::kLinear);
  for (int row : {0, 60, 120, 239}) {
    const double u0 = exact.GroundColumn(row);
    double ye, ze, yl, zl;
    // At the ground both agree.
    ASSERT_TRUE(linear.ToRobot(row, u0, yl, zl));
    ASSERT_TRUE(exact.ToRobot(row, u0, ye, ze));
    EXPECT_NEAR(zl, 0.0, 1e-12);
    EXPECT_NEAR(yl, ye, 1e-9);
    // 10 px away (about 12 mm) the linear model is off by the curvature only: < 3 %.
    ASSERT_TRUE(linear.ToRobot(row, u0 + 10, yl, zl));
    ASSERT_TRUE(exact.ToRobot(row, u0 + 10, ye, ze));
    EXPECT_NEAR(zl, ze, 0.03 * std::abs(ze));
    EXPECT_GT(std::abs(zl - ze), 1e-6);  // but it is an approximation
  }
}

TEST(TriangulationTest, ColumnForHeightInvertsTheModel) {
  const Calibration c = DefaultCalibration();
  const Triangulator tri(c, 0, TriangulationMode::kExact);
  for (double h : {-0.05, 0.0, 0.03}) {
    const double u = tri.ColumnForHeight(100, h);
    double y, z;
    ASSERT_TRUE(tri.ToRobot(100, u, y, z));
    EXPECT_NEAR(z, h, 1e-9);
  }
}

// The column search as it was written before ColumnsForHeights (a 96-step scan for the
// first sign change, then 60 bisection halvings, one scan per height): the reference the
// shared scan and the early stop must reproduce bit for bit.
double ReferenceColumnForHeight(const Triangulator& tri, int width, int row, double height_m) {
  const double w = width;
  const auto f = [&](double u) {
    Eigen::Vector3d p;
    return tri.ExactPoint(row, u, p) ? p.z() - height_m : std::nan("");
  };
  double a = -w, fa = f(a);
  for (int i = 1; i <= 96; ++i) {
    const double b = -w + 3 * w * i / 96;
    const double fb = f(b);
    if (std::isfinite(fa) && std::isfinite(fb) && (fa <= 0) != (fb <= 0)) {
      double lo = a, hi = b, flo = fa;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double fm = f(mid);
        if (!std::isfinite(fm)) break;
        if ((fm <= 0) == (flo <= 0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      return 0.5 * (lo + hi);
    }
    a = b;
    fa = fb;
  }
  return std::nan("");
}

TEST(TriangulationTest, ColumnsForHeightsAreTheFullBisectionBitForBit) {
  Calibration distorted = DefaultCalibration();
  distorted.camera.distortion = {-0.2, 0.05, 0.001, -0.0005, 0.0};
  const double heights[] = {-0.3, -0.05, -1e-4, 0.0, 0.02, 0.05, 0.3, 5.0};
  int finite = 0, missing = 0;
  for (const Calibration& c : {DefaultCalibration(), distorted}) {
    for (double tilt : {0.0, 0.2}) {
      const Triangulator tri(c, 0, TriangulationMode::kExact, 0.1, tilt);
      for (int row = 0; row < c.camera.height_px; row += 7) {
        double columns[std::size(heights)];
        tri.ColumnsForHeights(row, heights, columns);
        for (std::size_t k = 0; k < std::size(heights); ++k) {
          const double ref = ReferenceColumnForHeight(tri, c.camera.width_px, row, heights[k]);
          const double one = tri.ColumnForHeight(row, heights[k]);
          if (std::isnan(ref)) {
            ++missing;
            EXPECT_TRUE(std::isnan(columns[k]) && std::isnan(one)) << row << " " << heights[k];
            continue;
          }
          ++finite;
          // Bit for bit, not within a tolerance.
          EXPECT_EQ(columns[k], ref) << "row " << row << ", height " << heights[k];
          EXPECT_EQ(one, ref) << "row " << row << ", height " << heights[k];
        }
        const double zero = ReferenceColumnForHeight(tri, c.camera.width_px, row, 0.0);
        if (std::isnan(zero))
          EXPECT_TRUE(std::isnan(tri.ColumnForHeightZero(row)));
        else
          EXPECT_EQ(tri.ColumnForHeightZero(row), zero);
      }
    }
  }
  // Both kinds of answer were exercised.
  EXPECT_GT(finite, 100);
  EXPECT_GT(missing, 0);
}

TEST(TriangulationTest, UndistortsBeforeIntersecting) {
  Calibration c = DefaultCalibration();
  c.camera.distortion = {-0.2, 0.05, 0.001, -0.0005, 0.0};
  const Triangulator tri(c, 0, TriangulationMode::kExact);
  // Distort a known point with the OpenCV model, then triangulate it back.
  const Eigen::Vector3d p(0.27, 0.06, 0.02);
  const Eigen::Vector3d pc = c.robot_from_camera.inverse() * p;
  const double x = pc.x() / pc.z(), y = pc.y() / pc.z(), r2 = x * x + y * y;
  const auto& d = c.camera.distortion;
  const double radial = 1 + d[0] * r2 + d[1] * r2 * r2;
  const double xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
  Eigen::Vector3d back;
  ASSERT_TRUE(tri.ExactPoint(c.camera.fy_px * yd + c.camera.cy_px,
                             c.camera.fx_px * xd + c.camera.cx_px, back));
  EXPECT_NEAR((back - p).norm(), 0.0, 1e-8);
}

TEST(TriangulationTest, RejectsUnknownStripeAndMode) {
  EXPECT_THROW(Triangulator(DefaultCalibration(), 1, TriangulationMode::kExact),
               std::invalid_argument);
  EXPECT_FALSE(ParseChoice<TriangulationMode>("cubic"));
  EXPECT_EQ(ParseChoice<TriangulationMode>("linear"), TriangulationMode::kLinear);
}

}  // namespace
}  // namespace roughscan::core
