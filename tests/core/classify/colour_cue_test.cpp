// Colour cue on images whose chromaticity and vertical gradients are known by construction.
#include "core/classify/colour_cue.hpp"

#include <array>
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

// A Lambertian patch of one surface colour rho_c under an illuminant E_c, with shading
// s(r, c) from the relief (the same under any light of the same direction): the camera
// sees DN_c = round(k w_c E_c rho_c s). The camera's white balance w_c = 1 / E_c (grey
// under E is grey in the image) leaves DN_c = round(k rho_c s) whatever E: the
// white-balanced log-chromaticity is the same under both lights (to the rounding), and
// without white balance it moves by exactly ln(E_R / E_G) and ln(E_B / E_G) (von Kries).
cv::Mat LambertianPatch(const std::array<double, 3>& illuminant_rgb, bool white_balance,
                        double exposure) {
  const std::array<double, 3> rho = {0.45, 0.30, 0.18};  // dirt-like albedo, R G B
  cv::Mat img(80, 100, CV_8UC3);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const double shading = 0.7 + 0.3 * std::sin(0.37 * r) * std::cos(0.23 * c);
      for (int ch = 0; ch < 3; ++ch) {
        const double w = white_balance ? 1.0 / illuminant_rgb[ch] : 1.0;
        const double dn = exposure * w * illuminant_rgb[ch] * rho[ch] * shading;
        img.at<cv::Vec3b>(r, c)[2 - ch] = cv::saturate_cast<uchar>(std::lround(dn));
      }
    }
  return img;
}

TEST(ColourCueTest, WhiteBalancedLogChromaticityIsInvariantUnderAChangeOfIlluminant) {
  const std::array<double, 3> shade = {0.8, 1.0, 1.3};  // bluish skylight
  const std::array<double, 3> sun = {1.25, 1.0, 0.7};   // reddish low sun
  ColourFeatures a, b, raw_a, raw_b;
  // Different exposures as the exposure loop would set them in the two lights.
  ASSERT_TRUE(MeasureColourCue(LambertianPatch(shade, true, 400), 0, 0, a));
  ASSERT_TRUE(MeasureColourCue(LambertianPatch(sun, true, 300), 0, 0, b));
  const std::size_t rg = *ColourFeatureIndex("log_rg"), bg = *ColourFeatureIndex("log_bg");
  EXPECT_NEAR(a[rg], std::log(0.45 / 0.30), 0.01);
  EXPECT_NEAR(a[bg], std::log(0.18 / 0.30), 0.01);
  EXPECT_NEAR(a[rg], b[rg], 0.01);
  EXPECT_NEAR(a[bg], b[bg], 0.01);
  EXPECT_NEAR(a[0], b[0], 0.003);  // the chromaticity too, once balanced
  // Unbalanced, the log-chromaticity shifts by the illuminant's own log-chromaticity.
  ASSERT_TRUE(MeasureColourCue(LambertianPatch(shade, false, 300), 0, 0, raw_a));
  ASSERT_TRUE(MeasureColourCue(LambertianPatch(sun, false, 300), 0, 0, raw_b));
  EXPECT_NEAR(raw_b[rg] - raw_a[rg], std::log(1.25 / 1.0) - std::log(0.8 / 1.0), 0.01);
  EXPECT_NEAR(raw_b[bg] - raw_a[bg], std::log(0.7) - std::log(1.3), 0.01);
  EXPECT_GT(std::abs(raw_b[0] - raw_a[0]), 0.05);
}

TEST(ColourCueTest, DarkChannelsGiveTextureButNoColour) {
  // Behind a band-pass filter at the laser line: red only (green 1 % of it, blue 0).
  cv::Mat img(60, 80, CV_8UC3);
  for (int r = 0; r < img.rows; ++r) img.row(r).setTo(cv::Scalar(0, 1, r % 2 ? 100 : 60));
  ColourFeatures f;
  ASSERT_TRUE(MeasureColourCue(img, 0, 0, f));
  EXPECT_NEAR(f[*ColourFeatureIndex("ln_texture")], std::log(40.0 / 80.0), 1e-12);
  for (const char* name : {"chroma_r", "chroma_g", "log_rg", "log_bg"})
    EXPECT_TRUE(std::isnan(f[*ColourFeatureIndex(name)])) << name;
  EXPECT_FALSE(ColourFeatureIndex("hue").has_value());
}

}  // namespace
}  // namespace roughscan::core
