#include "core/navigation/region_labeller.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

// Three regions: dirt at the bottom (measured), lawn, and a shadowed patch of the dirt.
Segmentation ThreeRegions() {
  Segmentation s;
  s.labels.create(100, 50, CV_32SC1);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 50; ++x) s.labels.at<std::int32_t>(y, x) = y >= 70 ? 0 : (x < 25 ? 1 : 2);
  s.regions.resize(3);
  s.regions[0].mean_bgr = {70, 110, 150};                    // dirt
  s.regions[1].mean_bgr = {40, 135, 70};                     // lawn
  s.regions[2].mean_bgr = {70 * 0.6, 110 * 0.6, 150 * 0.6};  // dirt in shadow
  return s;
}

TEST(RegionLabellerTest, MeasuredRegionAndColourBeliefs) {
  RegionLabeller labeller({.roughness_threshold_m = 0.004});
  const Segmentation s = ThreeRegions();
  EXPECT_EQ(RegionLabeller::RegionInRect(s, cv::Rect(10, 80, 20, 15)), 0);
  const auto beliefs = labeller.Label(s, cv::Rect(10, 80, 20, 15), 0.002, SurfaceClass::kDirt);
  ASSERT_EQ(beliefs.size(), 3u);
  EXPECT_TRUE(beliefs[0].measured);
  EXPECT_DOUBLE_EQ(beliefs[0].roughness_m, 0.002);
  EXPECT_GT(beliefs[0].traversability, 0.95);
  // The shadowed dirt shares chromaticity: believed smooth. The lawn is unknown.
  EXPECT_EQ(beliefs[2].memory_index, beliefs[0].memory_index);
  EXPECT_GT(beliefs[2].traversability, 0.5);
  EXPECT_EQ(beliefs[1].memory_index, -1);
  EXPECT_TRUE(std::isnan(beliefs[1].roughness_m));
  EXPECT_LT(beliefs[1].traversability, 0.5);
}

TEST(RegionLabellerTest, MemoryPersistsAndLearnsFromDriving) {
  RegionLabeller labeller({.roughness_threshold_m = 0.004});
  const Segmentation s = ThreeRegions();
  labeller.Label(s, cv::Rect(10, 80, 20, 15), 0.002, SurfaceClass::kDirt);
  // Driving over the lawn measures it as rough: a new memory entry.
  const int lawn = labeller.Remember({42, 133, 72}, 0.012, SurfaceClass::kUnknown);
  EXPECT_EQ(labeller.memory().size(), 2u);
  // The next survey without a measurement believes lawn rough and dirt smooth.
  const auto beliefs = labeller.Label(s, cv::Rect(), std::nan(""), SurfaceClass::kUnknown);
  EXPECT_EQ(beliefs[1].memory_index, lawn);
  EXPECT_NEAR(beliefs[1].roughness_m, 0.012, 1e-12);
  EXPECT_LT(beliefs[1].traversability, 0.3);
  EXPECT_GT(beliefs[0].traversability, 0.5);
  // Repeated measurements move the running mean.
  for (int i = 0; i < 9; ++i) labeller.Remember({42, 133, 72}, 0.002, SurfaceClass::kUnknown);
  EXPECT_NEAR(labeller.memory()[lawn].roughness_m, 0.003, 1e-9);
}

TEST(RegionLabellerTest, OliveLawnIsNotBelievedToBeDirt) {
  // Mean colours of the simulator's dirt path and lawn at the same brightness (from the
  // follow_dirt_path survey regions): chromaticity (R, G) / sum is (0.405, 0.332) for the
  // dirt and (0.379, 0.408) for the lawn, 0.08 apart. Only the dirt was measured.
  RegionLabeller labeller({});
  labeller.Remember({90, 114, 139}, 0.0011, SurfaceClass::kUnknown);
  const RegionBelief lawn = labeller.Believe({73, 140, 130});
  EXPECT_EQ(lawn.memory_index, -1);
  EXPECT_LT(lawn.traversability, 0.5);
  // The same dirt under a 1.4x brighter exposure is still the dirt.
  const RegionBelief bright = labeller.Believe({126, 160, 195});
  EXPECT_EQ(bright.memory_index, 0);
  EXPECT_GT(bright.traversability, 0.5);
}

TEST(RegionLabellerTest, TraversabilityFallsThroughTheThreshold) {
  RegionLabeller labeller({.roughness_threshold_m = 0.004});
  EXPECT_NEAR(labeller.TraversabilityOf(0.004), 0.5, 1e-12);
  EXPECT_GT(labeller.TraversabilityOf(0.002), 0.95);
  EXPECT_LT(labeller.TraversabilityOf(0.006), 0.05);
  EXPECT_THROW(RegionLabeller({.roughness_threshold_m = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace roughscan::core
