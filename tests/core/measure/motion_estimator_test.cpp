// MotionEstimator on analytically shifted texture: the estimate equals the known shift.
#include "core/measure/motion_estimator.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/core/measure/synthetic_frames.hpp"

namespace roughscan::core {
namespace {

// Texture sampled at (c - du, r - dv) * 1 mm: the content at p in the unshifted image
// is at p + (du, dv) in this one.
cv::Mat Texture(cv::Size size, double du, double dv) {
  cv::Mat m(size, CV_8UC1);
  for (int r = 0; r < size.height; ++r)
    for (int c = 0; c < size.width; ++c)
      m.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(
          testing::GroundTexture(0.001 * (c - du), 0.001 * (r - dv)));
  return m;
}

TEST(MotionEstimatorTest, RecoversIntegerAndSubPixelShifts) {
  const cv::Size size(120, 80);
  const cv::Mat current = Texture(size, 0, 0);
  MotionEstimator est(size, cv::Rect(40, 24, 32, 32), 30, 8);
  for (auto [du, dv] :
       {std::pair{0.0, 0.0}, {7.0, -2.0}, {-13.0, 3.0}, {2.3, 0.6}, {25.7, -5.4}, {-28.2, 6.5}}) {
    const MotionEstimate e = est.Estimate(Texture(size, du, dv), current);
    ASSERT_TRUE(e.ok);
    EXPECT_NEAR(e.du_px, du, 0.15) << du << "," << dv;
    EXPECT_NEAR(e.dv_px, dv, 0.15) << du << "," << dv;
  }
  EXPECT_GE(est.levels(), 1);
}

TEST(MotionEstimatorTest, ExactIntegerMatchHasNoSubPixelOffset) {
  // A texture shifted by whole pixels matches with SAD 0; the offset must then be exactly
  // the integer shift (the V fit would read a spurious fraction from the texture's
  // asymmetry, and still ground would look like motion).
  const cv::Size size(120, 80);
  const cv::Mat current = Texture(size, 0, 0);
  MotionEstimator est(size, cv::Rect(40, 24, 32, 32), 30, 8);
  for (auto [du, dv] : {std::pair{0, 0}, {4, -1}, {-9, 2}}) {
    const MotionEstimate e = est.Estimate(Texture(size, du, dv), current);
    ASSERT_TRUE(e.ok);
    EXPECT_EQ(e.du_px, du);
    EXPECT_EQ(e.dv_px, dv);
    EXPECT_EQ(e.sad_per_px, 0.0);
  }
}

TEST(MotionEstimatorTest, RejectsBadGeometryAndImages) {
  EXPECT_THROW(MotionEstimator(cv::Size(50, 50), cv::Rect(40, 40, 20, 20), 5, 5),
               std::invalid_argument);
  MotionEstimator est(cv::Size(50, 50), cv::Rect(10, 10, 20, 20), 5, 5);
  EXPECT_THROW(est.Estimate(cv::Mat::zeros(40, 50, CV_8UC1), cv::Mat::zeros(50, 50, CV_8UC1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace roughscan::core
