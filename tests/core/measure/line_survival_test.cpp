// The line-survival test against the analytic difference of two Gaussian lines: the current
// line at a known column, the previous frame's line the same but `s` px beside it (what the
// warp leaves when the ground moved s px). The part of the line the positive difference
// keeps is max_x [g(x) - g(x - s)] for g(x) = exp(-x^2 / (2 sigma^2)), and a row must be
// dropped exactly when that is below min_fraction.
#include "core/measure/line_survival.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/base/median.hpp"
#include "core/measure/frame_difference.hpp"
#include "core/measure/stripe_extractor.hpp"

namespace roughscan::core {
namespace {

constexpr double kSigmaPx = 2.5, kAmplitude = 120, kBackground = 10, kCentre = 60.3;

double Line(double x, double centre) {
  const double d = (x - centre) / kSigmaPx;
  return kAmplitude * std::exp(-0.5 * d * d);
}

// Fraction of the line the difference keeps, by dense sampling of the analytic profiles.
double SurvivingFraction(double shift_px) {
  double best = 0;
  for (double x = kCentre - 20; x <= kCentre + 20; x += 0.001)
    best = std::max(best, Line(x, kCentre) - Line(x, kCentre + shift_px));
  return best / kAmplitude;
}

// The row median the test uses (core/base/median.hpp) is the sorted rows' lower middle
// value, and leaves the row as it was.
TEST(LineSurvivalTest, HistogramMedianIsTheSortedLowerMiddleValue) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> level(0, 255);
  for (int n : {1, 2, 3, 10, 320, 321}) {
    std::vector<std::uint8_t> row(static_cast<std::size_t>(n));
    for (auto& v : row) v = static_cast<std::uint8_t>(level(rng));
    const std::vector<std::uint8_t> before = row;
    std::vector<std::uint8_t> sorted = row;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(LowerMedian8(row.data(), n), sorted[static_cast<std::size_t>((n - 1) / 2)]) << n;
    EXPECT_EQ(row, before) << n;
  }
}

TEST(LineSurvivalTest, DropsExactlyTheRowsWhoseLineTheDifferenceCancelled) {
  const int rows = 1, cols = 128;
  const cv::Rect window(0, 0, cols, rows);
  const double min_fraction = 0.5;
  for (const double shift : {0.5, 1.0, 1.5, 2.0, 2.5, 3.5, 5.0, 8.0, 12.0, 20.0}) {
    cv::Mat current(rows, cols, CV_8UC1), previous(rows, cols, CV_8UC1), diff;
    for (int c = 0; c < cols; ++c) {
      current.at<std::uint8_t>(0, c) = cv::saturate_cast<uchar>(kBackground + Line(c, kCentre));
      previous.at<std::uint8_t>(0, c) =
          cv::saturate_cast<uchar>(kBackground + Line(c, kCentre + shift));
    }
    RedDifference(current, previous, window, Eigen::Matrix3d::Identity(), diff);
    std::vector<double> col(rows);
    std::vector<float> confidence(rows);
    StripeExtractorOptions options;
    options.extraction = Extraction::kCog;
    ExtractStripe(diff, 0, options, col, confidence);
    ASSERT_TRUE(std::isfinite(col[0])) << shift;
    const bool cancelled = SurvivingFraction(shift) < min_fraction;
    const int dropped =
        DropCancelledRows(current, diff, window, min_fraction, options.guard_px, col, confidence);
    EXPECT_EQ(dropped, cancelled ? 1 : 0)
        << "shift " << shift << " px, kept " << SurvivingFraction(shift);
    if (cancelled) {
      EXPECT_TRUE(std::isnan(col[0]));
      EXPECT_EQ(confidence[0], 0.0f);
    }
    // Far enough apart, the line is whole and its centre where it was drawn.
    if (shift >= 12) {
      EXPECT_NEAR(col[0], kCentre, 0.1) << shift;
    }
  }
  // The sweep crosses the threshold: small shifts cancelled, large ones kept.
  EXPECT_LT(SurvivingFraction(1.0), min_fraction);
  EXPECT_GT(SurvivingFraction(5.0), min_fraction);
}

TEST(LineSurvivalTest, KeepsRowsWithoutACentreOrWithoutALine) {
  const cv::Rect window(0, 0, 16, 2);
  cv::Mat current(2, 16, CV_8UC1, cv::Scalar(50)), diff(2, 16, CV_16UC1, cv::Scalar(0));
  std::vector<double> col = {std::nan(""), 15.0};
  std::vector<float> confidence = {0.0f, 0.9f};
  // Row 0 has no centre; row 1 is flat (no line above its median): nothing dropped.
  EXPECT_EQ(DropCancelledRows(current, diff, window, 0.5, 4, col, confidence), 0);
  EXPECT_EQ(col[1], 15.0);
}

}  // namespace
}  // namespace roughscan::core
