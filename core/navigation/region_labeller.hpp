// Region labelling after a survey (paper §4.1): the region with the most pixels inside the
// bottom rectangle (the ground just measured) takes the measured roughness and class; every
// other region gets a roughness belief from its colour's similarity to regions measured
// before. The memory of measured colours persists across surveys, and roughness measured
// while driving (closed loop) updates it.
//
// Colour similarity of two mean colours (B, G, R):
//   chromaticity c = (R, G) / (R + G + B),  brightness l = log(1 + (R + G + B) / 3)
//   d^2 = |c1 - c2|^2 / colour_sigma^2 + (l1 - l2)^2 / kLogBrightnessSigma^2
//   similarity = exp(-d^2 / 2)
// Chromaticity is kept tight and brightness loose because shadows, sun and the camera's
// automatic exposure scale brightness far more than they change chromaticity. The default
// colour_sigma (0.025) comes from the follow_dirt_path survey regions (docs/navigation.md):
// regions of one surface lie within 0.004 of its remembered chromaticity (99 %), grass and
// gravel regions 0.06 or more (95 %) from the dirt's.
// Traversability of a roughness r with threshold t: 1 / (1 + exp((r - t) / (0.15 t))).
#pragma once

#include <limits>
#include <vector>

#include <opencv2/core.hpp>

#include "core/base/surface_class.hpp"
#include "core/navigation/navigation_config.hpp"
#include "core/survey/csc_segmenter.hpp"

namespace roughscan::core {

// The first four defaults are NavigationConfig's (navigation_config.hpp), written once there.
struct RegionLabellerOptions {
  double roughness_threshold_m = NavigationConfig{}.roughness_threshold_m;  // @pre > 0
  double colour_sigma = NavigationConfig{}.colour_sigma;  // chromaticity scale, @pre > 0
  double min_belief_similarity = NavigationConfig{}.min_belief_similarity;  // below: unknown
  // For ground of unknown roughness.
  double unknown_traversability = NavigationConfig{}.unknown_traversability;
  double merge_similarity = 0.6;  // memory entries this similar are one surface
  int max_observations = 50;      // running means adapt after this many
};

struct ColourMemoryEntry {
  cv::Vec3d mean_bgr{0, 0, 0};
  double roughness_m = 0.0;
  SurfaceClass surface = SurfaceClass::kUnknown;
  int observations = 0;
};

struct RegionBelief {
  double roughness_m = std::numeric_limits<double>::quiet_NaN();  // NaN when unknown
  double traversability = 0.0;                                    // 0..1
  double similarity = 0.0;  // to the memory entry used (1 for the measured region)
  int memory_index = -1;    // -1 when unknown
  bool measured = false;
  SurfaceClass surface = SurfaceClass::kUnknown;
};

class RegionLabeller {
 public:
  static constexpr double kLogBrightnessSigma = 0.4;

  explicit RegionLabeller(const RegionLabellerOptions& options);

  // Index of the region with the most pixels inside `rect` (clipped), -1 if none.
  static int RegionInRect(const Segmentation& segmentation, const cv::Rect& rect);

  // Labels every region of `segmentation`. When `measured_std_m` is finite, the region in
  // `bottom_rect` takes it (and `measured_class`) and enters the memory first.
  std::vector<RegionBelief> Label(const Segmentation& segmentation, const cv::Rect& bottom_rect,
                                  double measured_std_m, SurfaceClass measured_class);

  // Belief for a colour from the memory alone.
  RegionBelief Believe(const cv::Vec3d& mean_bgr) const;

  // Adds a measurement of ground with this colour: updates the most similar entry when it
  // is similar enough (running means), else adds an entry. Returns the entry's index.
  int Remember(const cv::Vec3d& mean_bgr, double std_m, SurfaceClass surface);

  double Similarity(const cv::Vec3d& a_bgr, const cv::Vec3d& b_bgr) const;
  double TraversabilityOf(double roughness_m) const;
  const std::vector<ColourMemoryEntry>& memory() const { return memory_; }
  const RegionLabellerOptions& options() const { return options_; }

 private:
  RegionLabellerOptions options_;
  std::vector<ColourMemoryEntry> memory_;
};

}  // namespace roughscan::core
