#include "core/survey/snn_filter.hpp"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace roughscan::core {
namespace {

// A vertical step edge between two colours with Gaussian noise of `sigma` grey levels.
cv::Mat NoisyStep(int rows, int cols, int edge_col, cv::Vec3b left, cv::Vec3b right, double sigma,
                  std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  cv::Mat img(rows, cols, CV_8UC3);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const cv::Vec3b base = x < edge_col ? left : right;
      for (int c = 0; c < 3; ++c)
        img.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(base[c] + noise(rng));
    }
  }
  return img;
}

// Mean absolute deviation from the noise-free step, per column.
double ColumnError(const cv::Mat& img, int col, cv::Vec3b truth) {
  double sum = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int c = 0; c < 3; ++c) sum += std::abs(img.at<cv::Vec3b>(y, col)[c] - truth[c]);
  return sum / (3.0 * img.rows);
}

class SnnFilterTest : public ::testing::TestWithParam<SnnVariant> {};

TEST_P(SnnFilterTest, KeepsStepEdgeWhileSmoothing) {
  const cv::Vec3b left(40, 120, 60), right(150, 160, 200);
  const cv::Mat noisy = NoisyStep(64, 64, 32, left, right, 6.0, 11);
  SnnOptions options;
  options.radius_px = 2;
  options.variant = GetParam();
  cv::Mat filtered;
  SnnFilter(noisy, filtered, options);
  // The two columns either side of the edge keep their side's colour (no blur across).
  EXPECT_LT(ColumnError(filtered, 31, left), 6.0);
  EXPECT_LT(ColumnError(filtered, 32, right), 6.0);
  // A box filter of the same size blurs the edge: its error there is an order larger.
  cv::Mat box;
  cv::blur(noisy, box, cv::Size(5, 5));
  EXPECT_GT(ColumnError(box, 31, left), 20.0);
  // Away from the edge the noise falls (from ~4.8 mean absolute deviation for sigma 6).
  EXPECT_LT(ColumnError(filtered, 10, left), 0.75 * ColumnError(noisy, 10, left));
}

TEST_P(SnnFilterTest, ConstantImageIsUnchanged) {
  cv::Mat img(20, 30, CV_8UC3, cv::Scalar(10, 200, 90));
  cv::Mat out;
  SnnFilter(img, out, {.radius_px = 3, .iterations = 2, .variant = GetParam()});
  EXPECT_EQ(cv::norm(img, out, cv::NORM_INF), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Variants, SnnFilterTest,
                         ::testing::Values(SnnVariant::kPairwise, SnnVariant::kFourPoint));

TEST(SnnFilterOptionsTest, RejectsBadInput) {
  cv::Mat img(8, 8, CV_32FC1, cv::Scalar(0));
  cv::Mat out;
  try {
    SnnFilter(img, out);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CV_8UC3"), std::string::npos);
  }
  cv::Mat ok(8, 8, CV_8UC1, cv::Scalar(0));
  try {
    SnnFilter(ok, out, {.radius_px = 9});
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("got 9"), std::string::npos);
  }
}

}  // namespace
}  // namespace roughscan::core
