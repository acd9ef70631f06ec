// Symmetric nearest neighbour (SNN) smoothing, the edge-preserving filter the paper applies
// to the survey mosaic before segmentation (§4.1, after Harwood et al. and Chen & Shih).
//
// Around each pixel c the (2r+1) x (2r+1) window is split into groups of pixels placed
// symmetrically about c; from each group the member closest in colour to c is kept and the
// output is the mean of the kept members (and c itself). A pixel on one side of an edge
// always finds, in every group, a member on its own side, so the edge is not blurred.
//   kPairwise:  groups are the centrally symmetric pairs {c + d, c - d} (Harwood's SNN);
//               (2r+1)^2 / 2 groups.
//   kFourPoint: groups are the four points related by quarter turns
//               {c + (dx,dy), c + (-dy,dx), c - (dx,dy), c + (dy,-dx)}; a corner pixel keeps
//               its own quadrant as well, so thin corners survive better; (2r+1)^2 / 4 groups.
// Colour distance is the L1 distance over the three channels. Borders replicate.
#pragma once

#include <opencv2/core.hpp>

#include "core/base/choice.hpp"

namespace roughscan::core {

enum class SnnVariant { kPairwise, kFourPoint };
inline constexpr ChoiceTable<SnnVariant, 2> kSnnVariantNames{
    {{SnnVariant::kPairwise, "pairwise"}, {SnnVariant::kFourPoint, "four-point"}}};
constexpr const auto& ChoiceNames(SnnVariant) { return kSnnVariantNames; }

struct SnnOptions {
  int radius_px = 1;   // window half size r  (@pre 1 <= r <= 7)
  int iterations = 1;  // passes of the filter (@pre >= 1)
  SnnVariant variant = SnnVariant::kPairwise;
  bool include_centre = true;  // average the centre pixel with the kept members
};

// Filters a CV_8UC3 or CV_8UC1 image into `out` (reallocated when the size differs; `out`
// must not alias `in`). Throws std::invalid_argument for a bad type or option.
void SnnFilter(const cv::Mat& in, cv::Mat& out, const SnnOptions& options = {});

}  // namespace roughscan::core
