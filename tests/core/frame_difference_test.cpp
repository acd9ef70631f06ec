// Red-channel differencing: with the previous frame moved by the true motion the texture
// cancels and only the stripe of the current frame survives (positive part).
#include "core/frame_difference.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/core/synthetic_frames.hpp"

namespace roughscan::core {
namespace {

// A red plane: texture shifted by `shift_px` columns (content at c came from c + shift),
// plus a stripe at `stripe_col` when >= 0.
cv::Mat RedPlane(double shift_px, double stripe_col) {
  cv::Mat m(60, 80, CV_8UC1);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      double v = 0.8 * testing::GroundTexture(0.0008 * (c + shift_px), 0.0008 * r);
      if (stripe_col >= 0) v += 120 * std::exp(-0.5 * (c - stripe_col) * (c - stripe_col));
      m.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(v);
    }
  return m;
}

TEST(FrameDifferenceTest, ShiftedPreviousCancelsTextureAndKeepsTheStripe) {
  // The ground moved 6.5 px towards lower columns: the point now at c was at c + 6.5.
  const cv::Mat previous = RedPlane(-6.5, 40.0), current = RedPlane(0.0, 40.0);
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  h(0, 2) = 6.5;
  const cv::Rect window(20, 5, 40, 50);
  cv::Mat diff;
  RedDifference(current, previous, window, h, diff);
  ASSERT_EQ(diff.size(), window.size());
  for (int r = 0; r < diff.rows; ++r) {
    const std::uint16_t* d = diff.ptr<std::uint16_t>(r);
    int peak = 0;
    for (int c = 0; c < diff.cols; ++c)
      if (d[c] > d[peak]) peak = c;
    EXPECT_EQ(window.x + peak, 40);
    EXPECT_GT(d[peak], 100 * 256);
    // Away from the stripe (and from where the shifted previous stripe falls, 33.5) only
    // rounding and interpolation residue remains.
    for (int c = 0; c < diff.cols; ++c) {
      const int col = window.x + c;
      if (std::abs(col - 40) > 3 && std::abs(col - 33.5) > 3) {
        EXPECT_LT(d[c], 3 * 256) << col;
      }
    }
  }
  // The general (perspective) path gives the same for a pure shift written projectively.
  cv::Mat diff2;
  Eigen::Matrix3d hp = 2.0 * h;
  hp(2, 0) = 1e-12;  // forces the per-pixel path
  RedDifference(current, previous, window, hp, diff2);
  EXPECT_LE(cv::norm(diff, diff2, cv::NORM_INF), 0.1 * 256);
}

TEST(FrameDifferenceTest, UnmovedDifferenceIsZeroAndOffImageIsZero) {
  const cv::Mat a = RedPlane(0.0, -1);
  cv::Mat diff;
  RedDifference(a, a, cv::Rect(0, 0, 80, 60), Eigen::Matrix3d::Identity(), diff);
  EXPECT_EQ(cv::countNonZero(diff), 0);
  Eigen::Matrix3d far = Eigen::Matrix3d::Identity();
  far(0, 2) = 500;  // every source pixel is off the image
  cv::Mat b = a + 50;
  RedDifference(b, a, cv::Rect(0, 0, 80, 60), far, diff);
  EXPECT_EQ(cv::countNonZero(diff), 0);
}

TEST(FrameDifferenceTest, ExtractsOneChannelInsideARectangle) {
  cv::Mat bgr(4, 5, CV_8UC3, cv::Scalar(1, 2, 3));
  cv::Mat red = cv::Mat::zeros(4, 5, CV_8UC1);
  ExtractChannel(bgr, 2, cv::Rect(1, 1, 3, 2), red);
  EXPECT_EQ(cv::countNonZero(red), 6);
  EXPECT_EQ(red.at<std::uint8_t>(1, 1), 3);
  EXPECT_EQ(red.at<std::uint8_t>(0, 0), 0);
}

}  // namespace
}  // namespace roughscan::core
