// Stripe per row on synthetic Gaussian stripes at known sub-pixel columns.
#include "core/measure/stripe_extractor.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

// One row per centre: a Gaussian stripe of width sigma at that (window) column.
cv::Mat Stripes(const std::vector<double>& centres, int width, double sigma, double amp = 150) {
  cv::Mat m = cv::Mat::zeros(static_cast<int>(centres.size()), width, CV_32FC1);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < width; ++c) {
      const double d = (c - centres[r]) / sigma;
      m.at<float>(r, c) = static_cast<float>(amp * std::exp(-0.5 * d * d));
    }
  return m;
}

double RmsError(Extraction kind, double sigma, const std::vector<double>& centres, int offset) {
  const cv::Mat img = Stripes(centres, 60, sigma);
  std::vector<double> col(centres.size());
  std::vector<float> conf(centres.size());
  StripeExtractorOptions o;
  o.extraction = kind;
  ExtractStripe(img, offset, o, col, conf);
  double s = 0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const double e = col[i] - (centres[i] + offset);
    s += e * e;
    EXPECT_GT(conf[i], 0.99f);
  }
  return std::sqrt(s / centres.size());
}

TEST(StripeExtractorTest, SubPixelCentresOfGaussianStripes) {
  std::vector<double> centres;
  for (int i = 0; i < 41; ++i)
    centres.push_back(20.0 + i * 0.025 * 19);  // 20 .. 39 in 0.475 px steps
  EXPECT_NEAR(RmsError(Extraction::kMax, 1.2, centres, 100), 1 / std::sqrt(12.0), 0.05);
  EXPECT_LT(RmsError(Extraction::kParabola, 1.2, centres, 100), 0.06);
  EXPECT_LT(RmsError(Extraction::kGaussian, 1.2, centres, 100), 1e-4);  // exact for Gaussians
  EXPECT_LT(RmsError(Extraction::kCentroid, 1.2, centres, 100), 0.1);
  // A wider stripe: the centroid's support grows and it gets better.
  EXPECT_LT(RmsError(Extraction::kCentroid, 2.5, centres, 0), 0.02);
}

TEST(StripeExtractorTest, MaxIsTheBrightestPixelWithoutThreshold) {
  // A very weak stripe still wins (no threshold), and ties take the first column.
  cv::Mat m = cv::Mat::zeros(2, 20, CV_32FC1);
  m.at<float>(0, 13) = 0.5f;
  m.at<float>(1, 4) = 3.0f;
  m.at<float>(1, 9) = 3.0f;
  std::vector<double> col(2);
  std::vector<float> conf(2);
  ExtractStripe(m, 0, {}, col, conf);
  EXPECT_EQ(col[0], 13.0);
  EXPECT_EQ(col[1], 4.0);
  EXPECT_FLOAT_EQ(conf[0], 1.0f);
  EXPECT_FLOAT_EQ(conf[1], 0.0f);  // an equal rival outside the guard band
}

TEST(StripeExtractorTest, ConfidenceAndWeakRowRejection) {
  // Row 0: lone stripe. Row 1: a rival at 60 % of the peak. Row 2: nothing at all.
  cv::Mat m = Stripes({10.0, 10.0, 10.0}, 40, 1.0);
  for (int c = 0; c < 40; ++c)
    m.at<float>(1, c) += static_cast<float>(90 * std::exp(-0.5 * (c - 30.0) * (c - 30.0)));
  m.row(2).setTo(0);
  std::vector<double> col(3);
  std::vector<float> conf(3);
  StripeExtractorOptions o;
  o.extraction = Extraction::kParabola;
  ExtractStripe(m, 5, o, col, conf);
  EXPECT_NEAR(col[0], 15.0, 1e-6);
  EXPECT_NEAR(col[1], 15.0, 1e-3);
  EXPECT_TRUE(std::isnan(col[2]));
  EXPECT_NEAR(conf[0], 1.0f, 1e-6);
  EXPECT_NEAR(conf[1], 0.4f, 1e-3);
  EXPECT_EQ(conf[2], 0.0f);
  o.reject_weak_rows = true;
  o.weak_row_confidence = 0.5;
  ExtractStripe(m, 5, o, col, conf);
  EXPECT_NEAR(col[0], 15.0, 1e-6);
  EXPECT_TRUE(std::isnan(col[1]));
}

TEST(StripeExtractorTest, SixteenBitRowsGiveTheFirstMaximumAndMatchFloatRows) {
  // Random rows with many ties, widths around the 8-column vector step: the 16-bit path
  // must report the first maximum (found here by a plain scan) and the same columns and
  // confidences as the same values given as float.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> level(0, 12);
  for (int width : {3, 7, 8, 9, 16, 23, 61}) {
    cv::Mat fixed(40, width, CV_16UC1);
    for (int r = 0; r < fixed.rows; ++r)
      for (int c = 0; c < width; ++c) fixed.at<std::uint16_t>(r, c) = level(rng) * 256;
    cv::Mat real;
    fixed.convertTo(real, CV_32FC1);
    for (Extraction kind : {Extraction::kMax, Extraction::kParabola, Extraction::kCentroid}) {
      StripeExtractorOptions o;
      o.extraction = kind;
      std::vector<double> col16(fixed.rows), col32(fixed.rows);
      std::vector<float> conf16(fixed.rows), conf32(fixed.rows);
      ExtractStripe(fixed, 100, o, col16, conf16);
      ExtractStripe(real, 100, o, col32, conf32);
      for (int r = 0; r < fixed.rows; ++r) {
        const std::uint16_t* row = fixed.ptr<std::uint16_t>(r);
        int first = 0;
        for (int c = 1; c < width; ++c)
          if (row[c] > row[first]) first = c;
        if (row[first] == 0) {
          EXPECT_TRUE(std::isnan(col16[r]));
          continue;
        }
        if (kind == Extraction::kMax) {
          EXPECT_EQ(col16[r], 100 + first) << "width " << width << " row " << r;
        }
        EXPECT_EQ(col16[r], col32[r]);
        EXPECT_EQ(conf16[r], conf32[r]);
      }
    }
  }
}

TEST(StripeExtractorTest, ParsesKinds) {
  EXPECT_EQ(ParseChoice<Extraction>("max"), Extraction::kMax);
  EXPECT_EQ(ParseChoice<Extraction>("parabola"), Extraction::kParabola);
  EXPECT_EQ(ParseChoice<Extraction>("gaussian"), Extraction::kGaussian);
  EXPECT_EQ(ParseChoice<Extraction>("centroid"), Extraction::kCentroid);
  try {
    ParseChoiceOrThrow<Extraction>("peak", "extraction");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "extraction must be one of {max,parabola,gaussian,centroid}, got 'peak'");
  }
}

}  // namespace
}  // namespace roughscan::core
