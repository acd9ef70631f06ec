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

TEST(MotionEstimatorTest, SmallPatchFindsShiftsAcrossAWideRange) {
  // The motion plan's smallest patch (12 cells) over a range of 5x its side, as the
  // pipeline searches at 1280 x 960 (core/measure/pipeline.cpp, PlanMotion): no pyramid
  // level, every offset searched.
  const cv::Size size(446, 122);
  const cv::Mat current = Texture(size, 0, 0);
  MotionEstimator est(size, cv::Rect(217, 55, 12, 12), 217, 55);
  EXPECT_EQ(est.levels(), 0);
  for (auto [du, dv] : {std::pair{0.0, 0.0}, {61.4, -3.3}, {-140.2, 12.6}, {200.5, 40.1}}) {
    const MotionEstimate e = est.Estimate(Texture(size, du, dv), current);
    ASSERT_TRUE(e.ok);
    EXPECT_NEAR(e.du_px, du, 0.2) << du << "," << dv;
    EXPECT_NEAR(e.dv_px, dv, 0.2) << du << "," << dv;
  }
}

// The vector search against the scalar reference: the same estimate, bit for bit, for
// patch widths on and off the 4-pixel quads and the 16-offset blocks, search regions
// clipped by the image, levels 0 and 1, and sums past 16 bits (bright against dark).
TEST(MotionEstimatorTest, VectorAndReferenceKernelsGiveTheSameEstimate) {
  cv::RNG rng(23);
  const cv::Size size(160, 90);
  cv::Mat a(size, CV_8UC1), b(size, CV_8UC1);
  struct Case {
    cv::Rect patch;
    int ru, rv;
  };
  const Case cases[] = {{{70, 40, 12, 12}, 60, 30},  {{3, 2, 13, 9}, 40, 11},
                        {{140, 70, 14, 17}, 37, 19}, {{20, 30, 15, 15}, 17, 5},
                        {{50, 20, 5, 6}, 33, 12},    {{40, 25, 32, 32}, 30, 8},
                        {{30, 10, 64, 70}, 20, 6},   {{60, 35, 7, 4}, 0, 0}};
  int compared = 0;
  for (const Case& c : cases) {
    MotionEstimator vec(size, c.patch, c.ru, c.rv);
    MotionEstimator ref(size, c.patch, c.ru, c.rv, /*vector_kernel=*/false);
    if (!vec.vector_kernel()) GTEST_SKIP() << "no AVX2 on this processor";
    EXPECT_FALSE(ref.vector_kernel());
    for (int trial = 0; trial < 6; ++trial) {
      // Noise, a smooth texture, or saturated blocks (SADs near 255 per pixel).
      if (trial % 3 == 0) {
        rng.fill(a, cv::RNG::UNIFORM, 0, 256);
        rng.fill(b, cv::RNG::UNIFORM, 0, 256);
      } else if (trial % 3 == 1) {
        const double du = rng.uniform(-c.ru - 0.5, c.ru + 0.5);
        const double dv = rng.uniform(-c.rv - 0.5, c.rv + 0.5);
        a = Texture(size, du, dv);
        b = Texture(size, 0, 0);
      } else {
        a.setTo(0);
        b.setTo(255);
        a(cv::Rect(rng.uniform(0, 100), rng.uniform(0, 50), 40, 30)).setTo(255);
      }
      const MotionEstimate ev = vec.Estimate(a, b), er = ref.Estimate(a, b);
      ASSERT_EQ(ev.ok, er.ok);
      EXPECT_EQ(ev.du_px, er.du_px) << c.patch << " trial " << trial;
      EXPECT_EQ(ev.dv_px, er.dv_px) << c.patch << " trial " << trial;
      EXPECT_EQ(ev.sad_per_px, er.sad_per_px) << c.patch << " trial " << trial;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 48);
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
