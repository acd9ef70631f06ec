#include "hw/auto_exposure.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace roughscan::hw {
namespace {

// A linear sensor: level = clamp(radiance * exposure * gain), 8-bit, over a textured scene.
cv::Mat Expose(const cv::Mat& radiance, double exposure_s, double gain) {
  cv::Mat bgr(radiance.size(), CV_8UC3);
  for (int r = 0; r < radiance.rows; ++r)
    for (int c = 0; c < radiance.cols; ++c) {
      const double v = radiance.at<float>(r, c) * exposure_s * gain * 255.0;
      const auto u = static_cast<unsigned char>(std::clamp(std::lround(v), 0L, 255L));
      bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(u, u, u);
    }
  return bgr;
}

cv::Mat Scene(double mean_radiance, std::uint64_t seed) {
  cv::Mat radiance(120, 160, CV_32F);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> texture(0.5f, 1.5f);
  for (int r = 0; r < radiance.rows; ++r)
    for (int c = 0; c < radiance.cols; ++c)
      radiance.at<float>(r, c) = static_cast<float>(mean_radiance) * texture(rng);
  return radiance;
}

// Runs the loop on a scene for `frames` and returns the final exposure, gain and level.
Metering Converge(const AutoExposure& ae, const cv::Mat& scene, int frames, double& e, double& g) {
  for (int i = 0; i < frames; ++i) ae.Update(Expose(scene, e, g), e, g);
  return Meter(Expose(scene, e, g));
}

TEST(AutoExposureTest, ReachesTheTargetInBrightSunWithGainOne) {
  AutoExposure ae{AutoExposureConfig{}};
  // Radiance such that 1 ms gives full scale: the target 0.4 needs 0.4 ms.
  const cv::Mat scene = Scene(1000.0, 1);
  double e = 0.01, g = 4.0;  // start far too bright (saturated)
  const Metering m = Converge(ae, scene, 30, e, g);
  EXPECT_NEAR(m.mean_level, 0.40, 0.04 + 0.01);
  EXPECT_DOUBLE_EQ(g, 1.0);  // the shutter alone suffices: no gain noise
  EXPECT_NEAR(e, 0.4e-3, 0.1 * 0.4e-3);
}

TEST(AutoExposureTest, UsesGainOnlyWhenTheShutterIsAtItsLimit) {
  AutoExposureConfig config;
  AutoExposure ae{config};
  // Dim: full scale needs 0.2 s; target 0.4 needs 0.08 s = 20 ms shutter x gain 4.
  const cv::Mat scene = Scene(5.0, 2);
  double e = 0.001, g = 1.0;
  const Metering m = Converge(ae, scene, 40, e, g);
  EXPECT_NEAR(m.mean_level, 0.40, 0.05);
  EXPECT_DOUBLE_EQ(e, config.max_exposure_s);
  EXPECT_NEAR(g, 4.0, 0.4);
}

TEST(AutoExposureTest, SaturationDarkensAndDeadbandHolds) {
  AutoExposure ae{AutoExposureConfig{}};
  Metering m{0.45, 0.2};  // mean near target but a fifth of the pixels clip
  double e = 0.01, g = 1.0;
  EXPECT_TRUE(ae.Update(m, e, g));
  EXPECT_NEAR(e, 0.005, 1e-12);
  m = {0.41, 0.0};
  const double e0 = e;
  EXPECT_FALSE(ae.Update(m, e, g));
  EXPECT_EQ(e, e0);
}

TEST(AutoExposureTest, DisabledLoopNeverChangesAnything) {
  AutoExposureConfig c;
  c.enabled = false;
  AutoExposure ae{c};
  double e = 0.01, g = 2.0;
  EXPECT_FALSE(ae.Update(Metering{0.0, 0.0}, e, g));
  EXPECT_EQ(e, 0.01);
  EXPECT_EQ(g, 2.0);
}

}  // namespace
}  // namespace roughscan::hw
