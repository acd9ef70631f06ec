// The bird's-eye grid: every cell holds the bilinear value of the image at the pixel where
// the camera sees the cell's ground point, with the header's 1/256 weights exactly, and
// within one grey level of the double-precision bilinear value.
#include "core/measure/ground_rectifier.hpp"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/measure/ground_motion.hpp"

namespace roughscan::core {
namespace {

TEST(GroundRectifierTest, CellsHoldTheBilinearImageValueAtTheirGroundPoint) {
  // A large image (the vector path's byte offsets), random bytes, a grid whose width is not
  // a multiple of the eight-cell vector step; every channel.
  const Calibration cal = DefaultCalibration(1280, 960, 1800.0);
  const GroundMotion ground(cal);
  cv::Mat bgr(960, 1280, CV_8UC3);
  cv::theRNG().state = 20261213;
  cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(256));
  const int cols = 45, rows = 13;
  const GroundRectifier rectifier(cal, Eigen::Vector2d(0.30, 0.05), 0.0007, cols, rows);
  for (int channel = 0; channel < 3; ++channel) {
    cv::Mat out;
    rectifier.Rectify(bgr, channel, out);
    ASSERT_EQ(out.size(), cv::Size(cols, rows));
    int worst_exact = 0;
    double worst_double = 0;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        Eigen::Vector2d px;
        const Eigen::Vector2d g = rectifier.CellCentre(c, r);
        ASSERT_TRUE(ground.Project(Eigen::Vector3d(g.x(), g.y(), 0.0), px));
        const int x0 = static_cast<int>(std::floor(px.x())),
                  y0 = static_cast<int>(std::floor(px.y()));
        const double fx = px.x() - x0, fy = px.y() - y0;
        const auto at = [&](int y, int x) { return bgr.at<cv::Vec3b>(y, x)[channel]; };
        // The documented integer recipe: weights rounded to 1/256, result rounded.
        const int wx = static_cast<int>(std::lround(fx * 256)),
                  wy = static_cast<int>(std::lround(fy * 256));
        const int top = at(y0, x0) * (256 - wx) + at(y0, x0 + 1) * wx;
        const int bot = at(y0 + 1, x0) * (256 - wx) + at(y0 + 1, x0 + 1) * wx;
        const int exact = (top * (256 - wy) + bot * wy + 32768) >> 16;
        // The double-precision bilinear value.
        const double value = (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
                             fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1));
        const int got = out.at<std::uint8_t>(r, c);
        worst_exact = std::max(worst_exact, std::abs(got - exact));
        worst_double = std::max(worst_double, std::abs(got - value));
      }
    EXPECT_EQ(worst_exact, 0) << "channel " << channel;
    EXPECT_LE(worst_double, 1.0) << "channel " << channel;
  }
}

}  // namespace
}  // namespace roughscan::core
