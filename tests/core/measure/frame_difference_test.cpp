// Red-channel differencing: with the previous frame moved by the true motion the texture
// cancels and only the stripe of the current frame survives (positive part).
#include "core/measure/frame_difference.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/base/calibration.hpp"
#include "core/measure/ground_motion.hpp"
#include "tests/core/measure/synthetic_frames.hpp"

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

// Random 8-bit planes (seeded), the worst case for interpolation: every neighbour differs.
cv::Mat RandomPlane(int rows, int cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> grey(0, 255);
  cv::Mat m(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(grey(rng));
  return m;
}

// Homographies the vector kernel must handle like the scalar code: fractional shifts, the
// default head's ground motion (perspective), a zoom (source columns drifting by one pixel
// within eight), a small rotation (source rows crossing within a segment), and shifts that
// put part or all of the source off the image.
std::vector<Eigen::Matrix3d> TestHomographies(int width, int height) {
  std::vector<Eigen::Matrix3d> hs;
  for (const auto& [sx, sy] : {std::pair{3.37, 0.0}, {-0.61, 0.42}, {-7.9, -1.3}, {40.5, 2.25}}) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
    h(0, 2) = sx;
    h(1, 2) = sy;
    hs.push_back(h);
  }
  const GroundMotion ground(DefaultCalibration(width, height, 450.0 * width / 320.0));
  for (const auto& t : {Eigen::Vector3d(-0.004, 0.0, 0), Eigen::Vector3d(-0.013, 0.002, 0),
                        Eigen::Vector3d(0.021, -0.006, 0)})
    hs.push_back(ground.PrevFromCur(t));
  Eigen::Matrix3d zoom = Eigen::Matrix3d::Identity();
  zoom(0, 0) = zoom(1, 1) = 1.07;
  zoom(0, 2) = -2.3;
  hs.push_back(zoom);
  const double a = 0.02;  // rad
  Eigen::Matrix3d rot;
  rot << std::cos(a), -std::sin(a), 1.7, std::sin(a), std::cos(a), -0.8, 0, 0, 1;
  hs.push_back(rot);
  return hs;
}

TEST(FrameDifferenceTest, VectorKernelsEqualScalarCodeBitForBit) {
  // Odd sizes: segments end off the vector grid; the wide plane's rows hold more than one
  // block of segment pairs that the AVX2 code sets up together (16 pairs, 256 px).
  for (const auto& [width, height] : {std::pair{123, 91}, std::pair{613, 23}}) {
    const cv::Mat previous = RandomPlane(height, width, 11),
                  current = RandomPlane(height, width, 12);
    for (const cv::Rect& window :
         {cv::Rect(0, 0, width, height), cv::Rect(17, 5, 61, 17), cv::Rect(width - 23, 12, 23, 11),
          cv::Rect(3, 0, width - 5, height)}) {
      int case_index = 0;
      for (const Eigen::Matrix3d& h : TestHomographies(width, height)) {
        cv::Mat best, vector128, scalar;
        RedDifference(current, previous, window, h, best, DifferenceKernel::kBest);
        RedDifference(current, previous, window, h, vector128, DifferenceKernel::kVector128);
        RedDifference(current, previous, window, h, scalar, DifferenceKernel::kScalar);
        EXPECT_EQ(cv::norm(best, scalar, cv::NORM_INF), 0.0)
            << "homography " << case_index << " window " << window;
        EXPECT_EQ(cv::norm(vector128, scalar, cv::NORM_INF), 0.0)
            << "homography " << case_index << " window " << window;
        ++case_index;
      }
    }
  }
}

TEST(FrameDifferenceTest, MatchesTheDefinitionInDoublePrecision) {
  // D(u, v) = 256 max(0, R_cur(u, v) - bilinear R_prev(H (u, v))), 0 off the image. The
  // kernel's 8-bit weights (1/256 px) and its positions linear over eight pixels cost at
  // most about one grey level next to a full-range step; random planes are that worst case.
  const int width = 150, height = 64;
  const cv::Mat previous = RandomPlane(height, width, 21), current = RandomPlane(height, width, 22);
  const cv::Rect window(0, 0, width, height);
  for (const Eigen::Matrix3d& h : TestHomographies(width, height)) {
    cv::Mat diff;
    RedDifference(current, previous, window, h, diff);
    double worst = 0;
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const Eigen::Vector3d s = h * Eigen::Vector3d(u, v, 1);
        const double x = s.x() / s.z(), y = s.y() / s.z();
        double truth = 0;
        if (x >= 0 && y >= 0 && x <= width - 1 && y <= height - 1) {
          const int x0 = std::min(static_cast<int>(x), width - 2);
          const int y0 = std::min(static_cast<int>(y), height - 2);
          const double ax = x - x0, ay = y - y0;
          const auto p = [&](int r, int c) { return previous.at<std::uint8_t>(r, c) * 1.0; };
          const double b = (1 - ay) * ((1 - ax) * p(y0, x0) + ax * p(y0, x0 + 1)) +
                           ay * ((1 - ax) * p(y0 + 1, x0) + ax * p(y0 + 1, x0 + 1));
          truth = 256.0 * std::max(0.0, current.at<std::uint8_t>(v, u) - b);
        }
        worst = std::max(worst, std::abs(diff.at<std::uint16_t>(v, u) - truth));
      }
    EXPECT_LE(worst, 2.0 * 256);
  }
}

TEST(FrameDifferenceTest, ExtractsOneChannelInsideARectangle) {
  cv::Mat bgr(4, 5, CV_8UC3, cv::Scalar(1, 2, 3));
  cv::Mat red = cv::Mat::zeros(4, 5, CV_8UC1);
  ExtractChannel(bgr, 2, cv::Rect(1, 1, 3, 2), red);
  EXPECT_EQ(cv::countNonZero(red), 6);
  EXPECT_EQ(red.at<std::uint8_t>(1, 1), 3);
  EXPECT_EQ(red.at<std::uint8_t>(0, 0), 0);
}

TEST(FrameDifferenceTest, ChannelAndChromaPlanesMatchOpenCv) {
  // Random BGR, a rectangle whose width is not a multiple of the 16-pixel vector step;
  // truth from cv::split and cv::subtract (saturating at 0).
  cv::Mat bgr(37, 71, CV_8UC3);
  cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(256));
  const cv::Rect rect(3, 2, 61, 30);
  cv::Mat split[3];
  cv::split(bgr, split);
  // The red exposure: brightest red and saturated count inside the rectangle, with a
  // saturated block planted inside and one outside it.
  bgr(cv::Rect(10, 10, 20, 3)).setTo(cv::Scalar(0, 0, 255));
  bgr(cv::Rect(65, 33, 5, 3)).setTo(cv::Scalar(0, 0, 255));
  cv::split(bgr, split);
  double max_red = 0;
  cv::minMaxLoc(split[2](rect), nullptr, &max_red);
  const cv::Mat saturated = split[2](rect) == 255;
  for (int channel = 0; channel < 3; ++channel) {
    cv::Mat plane = cv::Mat::zeros(bgr.size(), CV_8UC1);
    RedExposure exposure;
    ExtractChannel(bgr, channel, rect, plane, &exposure);
    EXPECT_EQ(cv::norm(plane(rect), split[channel](rect), cv::NORM_INF), 0.0) << channel;
    EXPECT_EQ(cv::countNonZero(plane) - cv::countNonZero(plane(rect)), 0);
    EXPECT_EQ(exposure.max_red, static_cast<int>(max_red));
    EXPECT_EQ(exposure.saturated, cv::countNonZero(saturated));
  }
  cv::Mat chroma = cv::Mat::zeros(bgr.size(), CV_8UC1), truth;
  RedExposure exposure;
  ExtractRedMinusGreen(bgr, rect, chroma, &exposure);
  cv::subtract(split[2], split[1], truth);
  EXPECT_EQ(cv::norm(chroma(rect), truth(rect), cv::NORM_INF), 0.0);
  EXPECT_EQ(exposure.saturated, cv::countNonZero(saturated));
  EXPECT_GE(exposure.saturated, 60);
  // A row of 300 thirty-two-pixel blocks, all saturated: more than a lane counter holds
  // (sixteen- and thirty-two-pixel kernels alike).
  cv::Mat glare(2, 32 * 300 + 5, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat glare_plane = cv::Mat::zeros(glare.size(), CV_8UC1);
  ExtractChannel(glare, 2, cv::Rect(0, 0, glare.cols, 2), glare_plane, &exposure);
  EXPECT_EQ(exposure.saturated, 2LL * glare.cols);
  EXPECT_EQ(exposure.max_red, 255);
  // A dark frame: nothing saturated, the brightest red is the one bright pixel.
  cv::Mat dark(16, 40, CV_8UC3, cv::Scalar(3, 3, 3));
  dark.at<cv::Vec3b>(7, 33) = cv::Vec3b(0, 0, 6);
  cv::Mat plane = cv::Mat::zeros(dark.size(), CV_8UC1);
  ExtractChannel(dark, 2, cv::Rect(0, 0, 40, 16), plane, &exposure);
  EXPECT_EQ(exposure.max_red, 6);
  EXPECT_EQ(exposure.saturated, 0);
}

}  // namespace
}  // namespace roughscan::core
