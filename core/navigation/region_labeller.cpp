#include "core/navigation/region_labeller.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roughscan::core {

RegionLabeller::RegionLabeller(const RegionLabellerOptions& options) : options_(options) {
  if (!(options_.roughness_threshold_m > 0))
    throw std::invalid_argument("RegionLabeller: roughness_threshold_m must be > 0, got " +
                                std::to_string(options_.roughness_threshold_m));
  if (!(options_.colour_sigma > 0))
    throw std::invalid_argument("RegionLabeller: colour_sigma must be > 0, got " +
                                std::to_string(options_.colour_sigma));
}

int RegionLabeller::RegionInRect(const Segmentation& segmentation, const cv::Rect& rect) {
  const cv::Rect r = rect & cv::Rect(0, 0, segmentation.labels.cols, segmentation.labels.rows);
  if (r.empty()) return -1;
  std::vector<int> votes(segmentation.regions.size(), 0);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const std::int32_t* lab = segmentation.labels.ptr<std::int32_t>(y);
    for (int x = r.x; x < r.x + r.width; ++x) ++votes[lab[x]];
  }
  int best = -1, best_votes = 0;
  for (std::size_t i = 0; i < votes.size(); ++i) {
    if (votes[i] > best_votes) {
      best_votes = votes[i];
      best = static_cast<int>(i);
    }
  }
  return best;
}

double RegionLabeller::Similarity(const cv::Vec3d& a, const cv::Vec3d& b) const {
  // Chromaticity (R, G) / (R + G + B) and log brightness, as in the header.
  const double sa = a[0] + a[1] + a[2] + 1e-6, sb = b[0] + b[1] + b[2] + 1e-6;
  const double dr = a[2] / sa - b[2] / sb;
  const double dg = a[1] / sa - b[1] / sb;
  const double dl = std::log1p(sa / 3.0) - std::log1p(sb / 3.0);
  const double d2 = (dr * dr + dg * dg) / (options_.colour_sigma * options_.colour_sigma) +
                    dl * dl / (kLogBrightnessSigma * kLogBrightnessSigma);
  return std::exp(-0.5 * d2);
}

double RegionLabeller::TraversabilityOf(double roughness_m) const {
  if (!std::isfinite(roughness_m)) return options_.unknown_traversability;
  const double t = options_.roughness_threshold_m;
  return 1.0 / (1.0 + std::exp((roughness_m - t) / (0.15 * t)));
}

RegionBelief RegionLabeller::Believe(const cv::Vec3d& mean_bgr) const {
  RegionBelief belief;
  belief.traversability = options_.unknown_traversability;
  // The most similar remembered surface, if similar enough.
  for (std::size_t i = 0; i < memory_.size(); ++i) {
    const double s = Similarity(mean_bgr, memory_[i].mean_bgr);
    if (s > belief.similarity) {
      belief.similarity = s;
      belief.memory_index = static_cast<int>(i);
    }
  }
  if (belief.memory_index < 0 || belief.similarity < options_.min_belief_similarity) {
    belief.memory_index = -1;
    return belief;
  }
  const ColourMemoryEntry& e = memory_[belief.memory_index];
  belief.roughness_m = e.roughness_m;
  belief.surface = e.surface;
  // Blend toward "unknown" as the colour match weakens.
  belief.traversability = belief.similarity * TraversabilityOf(e.roughness_m) +
                          (1.0 - belief.similarity) * options_.unknown_traversability;
  return belief;
}

int RegionLabeller::Remember(const cv::Vec3d& mean_bgr, double std_m, SurfaceClass surface) {
  if (!std::isfinite(std_m)) return -1;
  int best = -1;
  double best_s = 0.0;
  for (std::size_t i = 0; i < memory_.size(); ++i) {
    const double s = Similarity(mean_bgr, memory_[i].mean_bgr);
    if (s > best_s) {
      best_s = s;
      best = static_cast<int>(i);
    }
  }
  if (best < 0 || best_s < options_.merge_similarity) {
    memory_.push_back(ColourMemoryEntry{mean_bgr, std_m, surface, 1});
    return static_cast<int>(memory_.size()) - 1;
  }
  // Running means over at most max_observations, so the entry follows changing light.
  ColourMemoryEntry& e = memory_[best];
  e.observations = std::min(e.observations + 1, options_.max_observations);
  const double w = 1.0 / e.observations;
  e.mean_bgr = (1.0 - w) * e.mean_bgr + w * mean_bgr;
  e.roughness_m = (1.0 - w) * e.roughness_m + w * std_m;
  if (surface != SurfaceClass::kUnknown) e.surface = surface;
  return best;
}

std::vector<RegionBelief> RegionLabeller::Label(const Segmentation& segmentation,
                                                const cv::Rect& bottom_rect, double measured_std_m,
                                                SurfaceClass measured_class) {
  const int measured_region = RegionInRect(segmentation, bottom_rect);
  int measured_entry = -1;
  if (measured_region >= 0 && std::isfinite(measured_std_m)) {
    measured_entry =
        Remember(segmentation.regions[measured_region].mean_bgr, measured_std_m, measured_class);
  }
  std::vector<RegionBelief> beliefs(segmentation.regions.size());
  for (std::size_t r = 0; r < segmentation.regions.size(); ++r) {
    if (static_cast<int>(r) == measured_region && measured_entry >= 0) {
      RegionBelief& b = beliefs[r];
      b.roughness_m = measured_std_m;
      b.traversability = TraversabilityOf(measured_std_m);
      b.similarity = 1.0;
      b.memory_index = measured_entry;
      b.measured = true;
      b.surface = measured_class;
      continue;
    }
    beliefs[r] = Believe(segmentation.regions[r].mean_bgr);
  }
  return beliefs;
}

}  // namespace roughscan::core
