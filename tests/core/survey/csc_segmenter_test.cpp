#include "core/survey/csc_segmenter.hpp"

#include <map>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/survey/snn_filter.hpp"

namespace roughscan::core {
namespace {

// Agreement between a segmentation and the true region map: the smaller of
//   purity    = fraction of pixels whose predicted region's majority truth is their truth
//   coverage  = fraction of pixels inside the largest predicted region of their truth
// so both merging two true regions and shattering one are penalised.
double PixelAgreement(const cv::Mat& truth, const cv::Mat& labels) {
  std::map<std::pair<int, int>, int> joint;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x)
      ++joint[{truth.at<std::uint8_t>(y, x), labels.at<std::int32_t>(y, x)}];
  std::map<int, int> best_for_pred, best_for_truth;
  for (const auto& [key, n] : joint) {
    best_for_pred[key.second] = std::max(best_for_pred[key.second], n);
    best_for_truth[key.first] = std::max(best_for_truth[key.first], n);
  }
  double purity = 0, coverage = 0;
  for (const auto& [k, n] : best_for_pred) purity += n;
  for (const auto& [k, n] : best_for_truth) coverage += n;
  const double total = static_cast<double>(truth.total());
  return std::min(purity, coverage) / total;
}

// An outdoor-like scene: lawn (green), a winding dirt band (brown), two grey gravel discs
// and a sky strip (each one connected region), with a brightness ramp over the lawn and Gaussian
// pixel noise.
void MakeScene(int rows, int cols, double noise_sigma, cv::Mat& bgr, cv::Mat& truth) {
  truth.create(rows, cols, CV_8UC1);
  bgr.create(rows, cols, CV_8UC3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, noise_sigma);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      int cls = 0;  // lawn
      const double centre = 0.5 * cols + 0.18 * cols * std::sin(y * 2 * CV_PI / rows);
      if (std::abs(x - centre) < 0.12 * cols && y < 0.85 * rows) cls = 1;  // dirt, ends
      if (std::hypot(x - 0.15 * cols, y - 0.3 * rows) < 0.09 * cols) cls = 2;
      if (std::hypot(x - 0.85 * cols, y - 0.75 * rows) < 0.1 * cols) cls = 2;
      if (y < 0.08 * rows) cls = 3;  // sky
      cv::Vec3d colour;
      switch (cls) {
        case 0:
          colour = cv::Vec3d(40, 135, 70) * (0.85 + 0.3 * x / cols);
          break;
        case 1:
          colour = cv::Vec3d(70, 110, 150);
          break;
        case 2:
          colour = cv::Vec3d(135, 135, 130);
          break;
        default:
          colour = cv::Vec3d(235, 205, 170);
          break;
      }
      truth.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(cls);
      for (int c = 0; c < 3; ++c)
        bgr.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(colour[c] + noise(rng));
    }
  }
}

TEST(CscSegmenterTest, RecoversKnownRegions) {
  cv::Mat bgr, truth, smooth;
  MakeScene(240, 160, 5.0, bgr, truth);
  SnnFilter(bgr, smooth, {.radius_px = 2});
  CscOptions options;
  options.min_region_px = 30;
  CscSegmenter csc(options);
  const Segmentation seg = csc.Segment(smooth);
  const double agreement = PixelAgreement(truth, seg.labels);
  EXPECT_GE(agreement, 0.95) << "regions: " << seg.regions.size();
  EXPECT_GT(csc.levels(), 5);
  // Region statistics are consistent with the label image.
  int total = 0;
  for (const auto& r : seg.regions) total += r.pixels;
  EXPECT_EQ(total, bgr.rows * bgr.cols);
}

TEST(CscSegmenterTest, ConstantImageIsOneRegion) {
  cv::Mat bgr(37, 53, CV_8UC3, cv::Scalar(20, 90, 160));
  CscSegmenter csc;
  const Segmentation seg = csc.Segment(bgr);
  ASSERT_EQ(seg.regions.size(), 1u);
  EXPECT_EQ(seg.regions[0].pixels, 37 * 53);
  EXPECT_NEAR(seg.regions[0].mean_bgr[2], 160.0, 1e-9);
  EXPECT_EQ(seg.regions[0].bbox, cv::Rect(0, 0, 53, 37));
}

TEST(CscSegmenterTest, SplitsTwoHalvesExactly) {
  // Two flat colours meeting on a diagonal: every pixel must land on its own side.
  cv::Mat bgr(64, 96, CV_8UC3);
  cv::Mat truth(64, 96, CV_8UC1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      const bool a = x + y < 80;
      truth.at<std::uint8_t>(y, x) = a;
      bgr.at<cv::Vec3b>(y, x) = a ? cv::Vec3b(30, 140, 60) : cv::Vec3b(60, 100, 160);
    }
  CscSegmenter csc;
  const Segmentation seg = csc.Segment(bgr);
  EXPECT_EQ(seg.regions.size(), 2u);
  EXPECT_DOUBLE_EQ(PixelAgreement(truth, seg.labels), 1.0);
}

TEST(CscSegmenterTest, SeparatesAGradientFromAFlatNeighbour) {
  // A hue ramp whose far end is far from its start: the mean-colour links must not chain
  // it into the flat region it touches at the far end, and the ramp must stay whole-ish.
  cv::Mat bgr(60, 200, CV_8UC3);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 200; ++x) {
      cv::Vec3b c;
      if (x < 150) {
        const double t = x / 150.0;  // red -> yellow
        c = cv::Vec3b(30, cv::saturate_cast<std::uint8_t>(40 + 170 * t), 220);
      } else {
        c = cv::Vec3b(30, 215, 225);  // yellow, close to the ramp's end
      }
      bgr.at<cv::Vec3b>(y, x) = c;
    }
  CscSegmenter csc;
  const Segmentation seg = csc.Segment(bgr);
  // The ramp's start (red) and the flat yellow are in different regions.
  EXPECT_NE(seg.labels.at<std::int32_t>(30, 2), seg.labels.at<std::int32_t>(30, 190));
  // Every region's pixels are within a bounded colour spread of its mean.
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 200; ++x) {
      const auto& r = seg.regions[seg.labels.at<std::int32_t>(y, x)];
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      ASSERT_LT(std::abs(p[1] - r.mean_bgr[1]), 110.0) << x;
    }
}

TEST(CscSegmenterTest, SimilarityPredicateFollowsTheTables) {
  CscOptions o;
  ColourSimilarity sim(o);
  // Same hue, 15 % brighter (a shadow edge): similar. Opposite hue: not.
  EXPECT_TRUE(sim.Similar(80, 180, 150, 80, 180, 172));
  EXPECT_FALSE(sim.Similar(80, 180, 150, 200, 180, 150));
  // Achromatic greys ignore hue entirely.
  EXPECT_TRUE(sim.Similar(10, 5, 120, 180, 8, 125));
  // Brightness beyond the relative tolerance: not similar.
  EXPECT_FALSE(sim.Similar(80, 180, 100, 80, 180, 160));
  CscOptions bad;
  bad.hue_tol = -1;
  EXPECT_THROW(ColourSimilarity{bad}, std::invalid_argument);
}

TEST(CscSegmenterTest, HsvConversionMatchesOpenCv) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> u(0, 255);
  for (int i = 0; i < 500; ++i) {
    cv::Mat px(1, 1, CV_8UC3, cv::Scalar(u(rng), u(rng), u(rng))), hsv;
    cv::cvtColor(px, hsv, cv::COLOR_BGR2HSV_FULL);
    const cv::Vec3b p = px.at<cv::Vec3b>(0, 0);
    const cv::Vec3b mine = BgrToHsvFull(p[0], p[1], p[2]);
    const cv::Vec3b ref = hsv.at<cv::Vec3b>(0, 0);
    const int dh = std::min(std::abs(mine[0] - ref[0]), 256 - std::abs(mine[0] - ref[0]));
    EXPECT_LE(dh, 1);
    EXPECT_LE(std::abs(mine[1] - ref[1]), 1);
    EXPECT_EQ(mine[2], ref[2]);
  }
}

}  // namespace
}  // namespace roughscan::core
