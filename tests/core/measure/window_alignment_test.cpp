#include "core/measure/window_alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace roughscan::core {
namespace {

// A smooth random texture (blurred noise around 60 DN), seeded.
cv::Mat Texture(int rows, int cols, double amplitude, std::uint64_t seed) {
  cv::Mat noise(rows, cols, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(noise, mean, sd);
  cv::Mat out;
  noise.convertTo(out, CV_8U, amplitude / sd[0], 60.0 - amplitude * mean[0] / sd[0]);
  return out;
}

// The plane of a frame: the ground's texture moved right by `shift_px` columns (integer),
// plus a bright vertical stripe of Gaussian profile at column `stripe_col` (the laser line,
// fixed in the image).
cv::Mat Plane(const cv::Mat& texture, int shift_px, double stripe_col) {
  cv::Mat plane(texture.rows, texture.cols - 40, CV_8U);
  for (int r = 0; r < plane.rows; ++r)
    for (int c = 0; c < plane.cols; ++c) {
      const double stripe = 150.0 * std::exp(-0.5 * std::pow((c - stripe_col) / 1.5, 2));
      const double v = texture.at<std::uint8_t>(r, c + 20 - shift_px) + stripe;
      plane.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(v);
    }
  return plane;
}

// A warp that maps a current pixel `dx` columns along: prev = (u + dx, v).
Eigen::Matrix3d ColumnShift(double dx) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  h(0, 2) = dx;
  return h;
}

TEST(WindowAlignmentTest, FindsTheShiftTheWarpMissedAndIgnoresTheStripe) {
  // The ground moved 4 px between the frames; the warp given says 1.4 px, 2.6 px short
  // (the head's rotation). At s = +1.4 the previous stripe would land on the current one:
  // a minimum of the difference that is not the texture's, which the stripe guard leaves
  // out.
  const cv::Mat texture = Texture(120, 200, 25.0, 3);
  const cv::Mat previous = Plane(texture, 0, 80.0);
  const cv::Mat current = Plane(texture, 4, 80.0);
  const cv::Rect window(40, 10, 80, 100);
  WindowAligner aligner(window, WindowAlignmentOptions{});
  // Current pixel u saw the ground the previous frame saw at u - 4.
  Eigen::Matrix3d h = ColumnShift(-1.4);
  const WindowAlignment a = aligner.Align(current, previous, h);
  ASSERT_TRUE(a.taken);
  EXPECT_NEAR(a.shift_px, -2.6, 0.25);
  EXPECT_NEAR(h(0, 2), -4.0, 0.25);
  EXPECT_LT(a.cost_best, 0.3 * a.cost_zero);
  // The right warp already: nothing to take.
  Eigen::Matrix3d right = ColumnShift(-4.0);
  EXPECT_FALSE(aligner.Align(current, previous, right).taken);
  EXPECT_EQ(right(0, 2), -4.0);
}

// A webcam's plane: the texture moved by `shift_px` plus a wide line (full width at half
// maximum `width_px`) with a blooming halo (10 % of the peak, sigma 1.2 widths) at column
// `stripe_col`, fixed in the image.
cv::Mat WideLinePlane(const cv::Mat& texture, int shift_px, double stripe_col, double width_px,
                      std::uint64_t speckle_seed) {
  cv::Mat plane(texture.rows, texture.cols - 40, CV_8U);
  const double sigma = width_px / 2.3548, halo = 1.2 * width_px;
  // Speckle: the line times 1 + 0.2 n, n a unit normal per pixel (its own per frame), which
  // moves the row's brightest pixel over the line's top.
  cv::Mat speckle(plane.rows, plane.cols, CV_32F);
  cv::RNG rng(speckle_seed);
  rng.fill(speckle, cv::RNG::NORMAL, 1.0, 0.2);
  cv::Mat noise(plane.rows, plane.cols, CV_32F);  // sensor noise, 2 DN
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
  for (int r = 0; r < plane.rows; ++r)
    for (int c = 0; c < plane.cols; ++c) {
      const double x = c - stripe_col;
      const double line =
          speckle.at<float>(r, c) * (150.0 * std::exp(-0.5 * std::pow(x / sigma, 2)) +
                                     15.0 * std::exp(-0.5 * std::pow(x / halo, 2)));
      const double v =
          texture.at<std::uint8_t>(r, c + 20 - shift_px) + line + noise.at<float>(r, c);
      plane.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(v);
    }
  return plane;
}

TEST(WindowAlignmentTest, TheGuardFollowsAWideLineAndItsHalo) {
  // As FindsTheShiftTheWarpMissedAndIgnoresTheStripe, with a speckled 10 px line and its
  // halo over a faint texture and 2 DN of sensor noise (scenarios/webcam.yaml's kind of
  // image): a fixed 6 px guard leaves the line's flanks and halo in C, where they outweigh
  // the texture (here the shift is then not found at all; on the webcam the alignment pulled
  // the previous line onto the current one, docs/roughness.md); the guard of 2.5 line widths
  // leaves them out and finds the ground's s = -2.6.
  const cv::Mat texture = Texture(120, 260, 3.0, 3);
  const cv::Mat previous = WideLinePlane(texture, 0, 110.0, 10.0, 11);
  const cv::Mat current = WideLinePlane(texture, 4, 110.0, 10.0, 12);
  const cv::Rect window(20, 10, 180, 100);
  WindowAligner fixed(window, WindowAlignmentOptions{.stripe_guard_widths = 0.0});
  Eigen::Matrix3d h_fixed = ColumnShift(-1.4);
  const WindowAlignment a_fixed = fixed.Align(current, previous, h_fixed);
  EXPECT_GT(std::abs(a_fixed.shift_px + 2.6), 1.0) << a_fixed.shift_px;
  WindowAligner following(window, WindowAlignmentOptions{});
  Eigen::Matrix3d h = ColumnShift(-1.4);
  const WindowAlignment a = following.Align(current, previous, h);
  ASSERT_TRUE(a.taken);
  EXPECT_NEAR(a.shift_px, -2.6, 0.25);
}

TEST(WindowAlignmentTest, LeavesTheWarpOnAGroundWithoutTexture) {
  // Behind a band-pass filter in shade: the ground is flat noise of 1 DN; any shift is as
  // good as another, and the warp stays.
  cv::Mat noise_a(120, 200, CV_8U), noise_b(120, 200, CV_8U);
  cv::RNG rng(5);
  rng.fill(noise_a, cv::RNG::UNIFORM, 59, 62);
  rng.fill(noise_b, cv::RNG::UNIFORM, 59, 62);
  const cv::Mat previous = Plane(noise_a, 0, 80.0);
  const cv::Mat current = Plane(noise_b, 4, 80.0);
  const cv::Rect window(40, 10, 80, 100);
  WindowAligner aligner(window, WindowAlignmentOptions{});
  Eigen::Matrix3d h = ColumnShift(-1.4);
  EXPECT_FALSE(aligner.Align(current, previous, h).taken);
  EXPECT_EQ(h(0, 2), -1.4);
}

// A warp with a little perspective and a vertical move, as the ground homography has.
Eigen::Matrix3d PerspectiveWarp(double dx) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  h(0, 0) = 1.01;
  h(0, 2) = dx;
  h(1, 1) = 0.995;
  h(1, 2) = 0.7;
  h(2, 0) = 2e-5;
  h(2, 1) = -3e-5;
  return h;
}

TEST(WindowAlignmentTest, VectorAndReferenceKernelsGiveTheSameCosts) {
  // A window reaching the planes' left border (its shifted sources fall off the plane) on a
  // perspective warp: the AVX2 code and the scalar reference sum the same integers.
  const cv::Mat texture = Texture(160, 280, 30.0, 11);
  const cv::Mat previous = Plane(texture, 0, 70.0);
  const cv::Mat current = Plane(texture, 5, 70.0);
  for (const cv::Rect window : {cv::Rect(30, 10, 170, 130), cv::Rect(0, 5, 120, 140)}) {
    for (const int sample_px : {1000, 100000}) {
      WindowAlignmentOptions vector_options{.sample_px = sample_px};
      WindowAlignmentOptions reference_options = vector_options;
      reference_options.vector_kernel = false;
      WindowAligner vector(window, vector_options), reference(window, reference_options);
      Eigen::Matrix3d hv = PerspectiveWarp(-1.7), hr = hv;
      const WindowAlignment av = vector.Align(current, previous, hv);
      const WindowAlignment ar = reference.Align(current, previous, hr);
      EXPECT_EQ(av.cost_zero, ar.cost_zero) << window << " " << sample_px;
      EXPECT_EQ(av.cost_best, ar.cost_best) << window << " " << sample_px;
      EXPECT_EQ(av.shift_px, ar.shift_px) << window << " " << sample_px;
      EXPECT_EQ(hv, hr);
    }
  }
}

TEST(WindowAlignmentTest, SampledPixelsFindTheShiftOfTheWholeWindow) {
  // C averaged over about 2000 of the window's 45000 pixels (every 5th row and column)
  // finds the shift found on every pixel, and the true one (the ground moved 7 px, the
  // warp said 2.5 px).
  const cv::Mat texture = Texture(260, 340, 25.0, 17);
  const cv::Mat previous = Plane(texture, 0, 150.0);
  const cv::Mat current = Plane(texture, 7, 150.0);
  const cv::Rect window(20, 20, 250, 180);
  Eigen::Matrix3d sampled_h = ColumnShift(-2.5), whole_h = sampled_h;
  const WindowAlignment sampled =
      WindowAligner(window, {.sample_px = 2000}).Align(current, previous, sampled_h);
  const WindowAlignment whole =
      WindowAligner(window, {.sample_px = 1000000}).Align(current, previous, whole_h);
  ASSERT_TRUE(sampled.taken);
  ASSERT_TRUE(whole.taken);
  EXPECT_NEAR(sampled_h(0, 2), -7.0, 0.25);
  EXPECT_NEAR(sampled.shift_px, whole.shift_px, 0.1);
  EXPECT_NEAR(sampled.cost_zero, whole.cost_zero, 0.05 * whole.cost_zero);
}

TEST(WindowAlignmentTest, RejectsBadOptions) {
  try {
    WindowAligner(cv::Rect(0, 0, 10, 10), WindowAlignmentOptions{.range_px = -1});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "window alignment: range and stripe guard must be >= 0, got -1 and 6");
  }
  EXPECT_THROW(WindowAligner(cv::Rect(0, 0, 10, 10), WindowAlignmentOptions{.min_gain = 1.0}),
               std::invalid_argument);
  try {
    WindowAligner(cv::Rect(0, 0, 10, 10), WindowAlignmentOptions{.stripe_guard_widths = -1});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "window alignment: stripe_guard_widths must be in [0, 100], got -1.000000");
  }
  try {
    WindowAligner(cv::Rect(0, 0, 10, 10), WindowAlignmentOptions{.sample_px = 0});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "window alignment: sample_px must be >= 1, got 0");
  }
}

}  // namespace
}  // namespace roughscan::core
