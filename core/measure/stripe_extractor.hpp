// Stripe position on each row of the differenced red channel (the paper, §3.1): the
// column of the maximum, with no threshold (an occluded row then gives a random position,
// as the paper intends), optionally refined to sub-pixel around the maximum I0 and its
// neighbours I-, I+:
//   parabola   d = (I- - I+) / (2 (I- - 2 I0 + I+))
//   gaussian   the same on ln I (exact for a Gaussian profile)
//   centroid   centre of gravity over ±1.5 half-maximum widths around the max
//   flanks     for wide real-camera lines (8-20 px, saturated, blooming, speckled, skewed):
//              the mean midpoint of the line's two flanks, sub-pixel crossings of 25, 35
//              and 45 % of its own top by the 5-px mean profile around the brightest 5-px
//              run, so the window follows the line's width (docs/roughness.md)
//   cog        for wide lines, saturated or not: the centre of gravity of the band between 20
//              and 50 % of the line's top, background (the lower level) subtracted, in a
//              window that follows the line's own measured span (threshold and span)
//   steger     Steger's (1998) curvilinear line centre: Hessian of the Gaussian-smoothed
//              difference (sigma >= w / (2 sqrt 3) from the measured width w), sub-pixel
//              centre along the normal from the second-order Taylor expansion, accepted only
//              where it lies within the pixel (|t n| <= 0.5); uses the neighbouring rows
//   apex       for a thick laser sheet on relief that changes within the sheet: the midpoints
//              of the line's level sets at 20, 30 .. 90 % of its top, fitted by a straight
//              line in the squared half-width h^2 and taken at h = 0, the column where the
//              sheet's centre plane meets the surface (a centre of gravity reads the sheet's
//              weighted band instead, docs/roughness.md); the mean midpoint of the 20-50 %
//              levels where the top is flat or the midpoints do not lie on that line
//              (saturation, texture printed on a clipped top)
// Each row also gets a confidence in [0, 1]: 1 - (largest value outside ±guard px of the
// peak, guard >= twice the half-maximum width) / I0 — 1 for a lone stripe, near 0 when another peak
// competes (occlusion, texture). For flanks, cog, steger and apex the same ratio is taken at the
// line's scale: 1 - (the largest mean of another w-wide run, centred more than max(guard, 2 w)
// away) / (the mean over the line's w-wide core), so speckle and noise do not change its meaning. A
// row that is all zero has no stripe (NaN, confidence 0). Weak-row rejection, when enabled, turns
// rows below a confidence into NaN.
#pragma once

#include <span>
#include <string_view>

#include <opencv2/core.hpp>

#include "core/base/choice.hpp"

namespace roughscan::core {

// processing.extraction: the stripe position per row.
enum class Extraction { kMax, kParabola, kGaussian, kCentroid, kFlanks, kCog, kSteger, kApex };
inline constexpr ChoiceTable<Extraction, 8> kExtractionNames{{{Extraction::kMax, "max"},
                                                              {Extraction::kParabola, "parabola"},
                                                              {Extraction::kGaussian, "gaussian"},
                                                              {Extraction::kCentroid, "centroid"},
                                                              {Extraction::kFlanks, "flanks"},
                                                              {Extraction::kCog, "cog"},
                                                              {Extraction::kSteger, "steger"},
                                                              {Extraction::kApex, "apex"}}};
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

// The same, also writing the line's full width at half maximum per row (px, along the row;
// 0 where there is no stripe).
void ExtractStripe(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& options,
                   std::span<double> col_px, std::span<float> confidence,
                   std::span<float> width_px);

}  // namespace roughscan::core
