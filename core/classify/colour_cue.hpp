// The colour cue of a surface (the paper's §5: colour gathered with the roughness, since
// no colour filter is used): statistics of the surface patch outside the stripe window,
// chosen to be independent of exposure time and gain, so the camera's automatic exposure
// does not move them:
//   chroma_r   = sum R / sum (R + G + B)   red chromaticity of the patch
//   chroma_g   = sum G / sum (R + G + B)   green chromaticity
//   ln_texture = ln( mean |I(r+1,c) - I(r,c)| / mean I ),  I = R + G + B
//                relative vertical gradient energy: image rows run across the travel
//                direction, so this derivative is not smoothed by motion blur.
// Pixels at 0 or 255 in any channel (clipped) are left out.
#pragma once

#include <array>
#include <string_view>

#include <opencv2/core.hpp>

namespace roughscan::core {

inline constexpr std::size_t kColourFeatureCount = 3;
inline constexpr std::array<std::string_view, kColourFeatureCount> kColourFeatureNames = {
    "chroma_r", "chroma_g", "ln_texture"};

using ColourFeatures = std::array<double, kColourFeatureCount>;

// Measures the cue on `bgr` (CV_8UC3) outside the columns [exclude_col_begin,
// exclude_col_end) (the stripe window; an empty range excludes nothing). Returns false,
// leaving `out` as NaN, when fewer than 100 usable pixels remain. Allocates nothing.
bool MeasureColourCue(const cv::Mat& bgr, int exclude_col_begin, int exclude_col_end,
                      ColourFeatures& out);

}  // namespace roughscan::core
