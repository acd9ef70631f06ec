// The colour cue of a surface (the paper's §5: colour gathered with the roughness, since
// no colour filter is used): statistics of the surface patch outside the stripe window,
// chosen to be independent of exposure time and gain, so the camera's automatic exposure
// does not move them:
//   chroma_r   = sum R / sum (R + G + B)   red chromaticity of the patch
//   chroma_g   = sum G / sum (R + G + B)   green chromaticity
//   ln_texture = ln( mean |I(r+1,c) - I(r,c)| / mean I ),  I = R + G + B
//                relative vertical gradient energy: image rows run across the travel
//                direction, so this derivative is not smoothed by motion blur.
//   log_rg     = ln(sum R / sum G)         log-chromaticity: a change of illuminant that
//   log_bg     = ln(sum B / sum G)         scales each channel (von Kries) only shifts it,
//                                          and the camera's white balance undoes that shift
// Which of them a template database compares is its `colour_features` list
// (docs/templates.md compares them across light). The chromaticity features are all
// white-balanced values: the camera's processor balances for the scene's illuminant.
// Pixels at 0 or 255 in any channel (clipped) are left out. A channel that holds less than
// kDarkChannelFraction of the brightest channel's sum (green and blue behind a band-pass
// filter at the laser line) carries no colour: it is left out of the clipping test and of
// I, and every chromaticity feature is NaN (not measured), the texture is still measured.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include <opencv2/core.hpp>

namespace roughscan::core {

inline constexpr std::size_t kColourFeatureCount = 5;
inline constexpr std::array<std::string_view, kColourFeatureCount> kColourFeatureNames = {
    "chroma_r", "chroma_g", "ln_texture", "log_rg", "log_bg"};
// The index of a colour feature in ColourFeatures, or none for an unknown name.
std::optional<std::size_t> ColourFeatureIndex(std::string_view name);

// A channel below this fraction of the brightest channel's sum is dark (no colour in it).
inline constexpr double kDarkChannelFraction = 0.1;

using ColourFeatures = std::array<double, kColourFeatureCount>;

// Measures the cue on `bgr` (CV_8UC3) outside the columns [exclude_col_begin,
// exclude_col_end) (the stripe window; an empty range excludes nothing). Returns false,
// leaving `out` as NaN, when fewer than 100 usable pixels remain. Allocates nothing.
bool MeasureColourCue(const cv::Mat& bgr, int exclude_col_begin, int exclude_col_end,
                      ColourFeatures& out);

}  // namespace roughscan::core
