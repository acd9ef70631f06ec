// Stripe position on each row of the differenced red channel (the paper, §3.1): the
// column of the maximum, with no threshold (an occluded row then gives a random position,
// as the paper intends), optionally refined to sub-pixel around the maximum I0 and its
// neighbours I-, I+:
//   parabola   d = (I- - I+) / (2 (I- - 2 I0 + I+))
//   gaussian   the same on ln I (exact for a Gaussian profile)
//   centroid   centre of gravity over ±1.5 half-maximum widths around the max
// Each row also gets a confidence in [0, 1]: 1 - (largest value outside ±guard px of the
// peak, guard >= twice the half-maximum width) / I0 — 1 for a lone stripe, near 0 when another peak
// competes (occlusion, texture). A row that is all zero has no stripe (NaN, confidence 0). Weak-row
// rejection, when enabled, turns rows below a confidence into NaN.
#pragma once

#include <span>
#include <string_view>

#include <opencv2/core.hpp>

#include "core/base/choice.hpp"

namespace roughscan::core {

// processing.extraction: the stripe position per row.
enum class Extraction { kMax, kParabola, kGaussian, kCentroid };
inline constexpr ChoiceTable<Extraction, 4> kExtractionNames{{{Extraction::kMax, "max"},
                                                              {Extraction::kParabola, "parabola"},
                                                              {Extraction::kGaussian, "gaussian"},
                                                              {Extraction::kCentroid, "centroid"}}};
constexpr const auto& ChoiceNames(Extraction) { return kExtractionNames; }

struct StripeExtractorOptions {
  Extraction extraction = Extraction::kMax;
  int guard_px = 4;  // half-width excluded around the peak for the confidence
  bool reject_weak_rows = false;
  double weak_row_confidence = 0.2;
};

// `diff`: CV_16UC1 (core/frame_difference.hpp's 8.8 fixed point) or CV_32FC1, one row per image row
// `first_row + r`; columns are image columns `col_offset + c`. Writes one column (image
// coordinates, sub-pixel) and confidence per row of `diff`; no allocation.
void ExtractStripe(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& options,
                   std::span<double> col_px, std::span<float> confidence);

}  // namespace roughscan::core
