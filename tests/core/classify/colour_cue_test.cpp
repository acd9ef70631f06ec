// Colour cue on images whose chromaticity and vertical gradients are known by construction.
#include "core/classify/colour_cue.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

TEST(ColourCueTest, ChromaticityOfAUniformPatch) {
  // B, G, R = 50, 100, 150: r = 150/300, g = 100/300; no gradient -> the texture floor.
  cv::Mat img(60, 80, CV_8UC3, cv::Scalar(50, 100, 150));
  ColourFeatures f;
  ASSERT_TRUE(MeasureColourCue(img, 0, 0, f));
  EXPECT_NEAR(f[0], 0.5, 1e-12);
  EXPECT_NEAR(f[1], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(f[2], std::log(1e-4), 1e-12);
}

TEST(ColourCueTest, IgnoresTheExcludedColumnsAndClippedPixels) {
  // Columns 30..49 hold a saturated red stripe and another colour; they must not count.
  cv::Mat img(60, 80, CV_8UC3, cv::Scalar(40, 120, 40));
  img(cv::Rect(30, 0, 20, 60)).setTo(cv::Scalar(10, 10, 250));
  img(cv::Rect(0, 0, 5, 5)).setTo(cv::Scalar(255, 255, 255));  // clipped: left out
  ColourFeatures f;
  ASSERT_TRUE(MeasureColourCue(img, 30, 50, f));
  EXPECT_NEAR(f[0], 0.2, 1e-12);
  EXPECT_NEAR(f[1], 0.6, 1e-12);
  // Without the exclusion the stripe columns shift the chromaticity toward red.
  ColourFeatures all;
  ASSERT_TRUE(MeasureColourCue(img, 0, 0, all));
  EXPECT_GT(all[0], 0.3);
}

TEST(ColourCueTest, TextureIsTheRelativeVerticalGradient) {
  // Rows alternate grey 60 and 100 (I = 180 and 300): every vertical pair differs by 120
  // and averages 240, so ln_texture = ln(120 / 240). Horizontal stripes of another
  // intensity along columns do not count: only vertical neighbours are compared.
  cv::Mat img(40, 50, CV_8UC3);
  for (int r = 0; r < img.rows; ++r) img.row(r).setTo(cv::Scalar::all(r % 2 ? 100 : 60));
  ColourFeatures f;
  ASSERT_TRUE(MeasureColourCue(img, 0, 0, f));
  EXPECT_NEAR(f[2], std::log(0.5), 1e-12);
  EXPECT_NEAR(f[0], 1.0 / 3.0, 1e-12);

  cv::Mat cols(40, 50, CV_8UC3);
  for (int c = 0; c < cols.cols; ++c) cols.col(c).setTo(cv::Scalar::all(c % 2 ? 100 : 60));
  ASSERT_TRUE(MeasureColourCue(cols, 0, 0, f));
  EXPECT_NEAR(f[2], std::log(1e-4), 1e-12);
}

TEST(ColourCueTest, TooFewPixelsGiveNoCue) {
  cv::Mat img(10, 12, CV_8UC3, cv::Scalar(20, 30, 40));
  ColourFeatures f;
  EXPECT_FALSE(MeasureColourCue(img, 2, 12, f));  // 20 pixels left
  EXPECT_TRUE(std::isnan(f[0]));
  EXPECT_FALSE(MeasureColourCue(cv::Mat(), 0, 0, f));
  EXPECT_THROW(MeasureColourCue(cv::Mat(10, 10, CV_8UC1), 0, 0, f), std::invalid_argument);
}

}  // namespace
}  // namespace roughscan::core
