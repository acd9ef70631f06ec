// Colour Structure Code (CSC) segmentation after Rehrmann & Priese (1998), the segmenter the
// paper runs on the SNN-smoothed survey mosaic (§4.1). Written from the published
// description of the method.
//
// Hexagonal topology: pixel (row, col) sits on a hexagonal lattice with odd rows shifted by
// half a pixel; in axial coordinates (q, r) its six neighbours are (q, r) + D[k],
//   D = {(1,0), (0,1), (-1,1), (-1,0), (0,-1), (1,-1)}  (consecutive entries are neighbours).
// Island hierarchy: an island of level 0 with coordinates X is the centre pixel 2X and its
// six neighbours 2X + D[k] (7 pixels); an island of level n+1 with coordinates X is the
// level-n island 2X and its six neighbours 2X + D[k] (7 sub-islands). Neighbouring islands
// of one level overlap in exactly one element of the level below (the element A + B for
// islands A and B), and every element lies in one island (a centre) or two (an overlap).
//
// Phases:
//   1. Code elements of level 0: in every level-0 island the connected sets of mutually
//      similar pixels (7 pixels, 12 hexagonal adjacencies) form code elements.
//   2. Linking, level by level: in every island of level n+1, two code elements of its
//      sub-islands are linked when they overlap (share a code element of level n-1, or a
//      pixel) and their mean colours are similar; each linked set becomes one code element
//      of level n+1 carrying the accumulated colour statistics. Comparing means (not the
//      pixels at the seam) stops chains of small steps from merging a colour gradient.
//      At the top (a few islands left) all overlapping, similar elements are linked into
//      regions.
//   3. Splitting: an element shared by two code elements that ended in different regions
//      (overlapping but dissimilar) is given to the one whose mean colour is nearest, top
//      down to the pixels, so each pixel ends in exactly one region. This is how regions
//      with smoothly varying colour that drifted apart are separated cleanly.
//   4. Optional clean-up: regions smaller than min_region_px join the adjacent region with
//      the nearest mean colour.
//
// Colour similarity (ColourSimilarity) works in HSV with lookup tables indexed by value and
// saturation, tuned for outdoor light: value tolerance relative to brightness (shadows
// scale brightness), hue ignored below a brightness-dependent saturation (achromatic
// colours: hue is noise), and a hue tolerance that widens as chroma falls.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace roughscan::core {

struct CscOptions {
  // Value (brightness) tolerance: |dV| <= max(value_abs_tol, value_rel_tol * mean V).
  double value_rel_tol = 0.30;
  double value_abs_tol = 14.0;  // in 0..255 units
  // Saturation tolerance: |dS| <= saturation_tol (+ dark_saturation_extra for dark colours).
  double saturation_tol = 36.0;
  double dark_saturation_extra = 24.0;
  // Below this saturation a colour is achromatic (hue ignored); grows to
  // achromatic_saturation_dark at V = 0 (noise makes the hue of dark pixels meaningless).
  double achromatic_saturation = 28.0;
  double achromatic_saturation_dark = 80.0;
  // Hue tolerance (0..255 full circle) at full chroma, widening to hue_tol_low_chroma
  // as chroma S*V/255 falls to 0 with scale hue_chroma_scale.
  double hue_tol = 12.0;
  double hue_tol_low_chroma = 40.0;
  double hue_chroma_scale = 40.0;
  // Looser factor applied to all tolerances when comparing code-element means (levels >= 1).
  double link_tolerance_scale = 1.0;
  // Regions with fewer pixels are merged into their most similar neighbour (0: off). The
  // one default of navigation.segmentation.min_region_px (navigation_config.hpp).
  int min_region_px = 60;

  void Validate() const;  // throws std::invalid_argument naming the field
};

// The HSV similarity predicate with its lookup tables. Inputs are 8-bit H (full circle
// 0..255, OpenCV HSV_FULL), S and V.
class ColourSimilarity {
 public:
  explicit ColourSimilarity(const CscOptions& options, double scale = 1.0);
  bool Similar(int h1, int s1, int v1, int h2, int s2, int v2) const {
    const int vbar = (v1 + v2) >> 1;
    const int dv = v1 > v2 ? v1 - v2 : v2 - v1;
    if (dv > value_tol_[vbar]) return false;
    const bool achromatic1 = s1 < achromatic_s_[v1];
    const bool achromatic2 = s2 < achromatic_s_[v2];
    if (achromatic1 && achromatic2) return true;
    const int ds = s1 > s2 ? s1 - s2 : s2 - s1;
    if (ds > saturation_tol_[vbar]) return false;
    if (achromatic1 || achromatic2) return true;
    int dh = h1 > h2 ? h1 - h2 : h2 - h1;
    if (dh > 128) dh = 256 - dh;
    const int sbar = (s1 + s2) >> 1;
    return dh <= hue_tol_[(sbar >> 3) * 32 + (vbar >> 3)];
  }

 private:
  std::array<std::int16_t, 256> value_tol_{};
  std::array<std::int16_t, 256> saturation_tol_{};
  std::array<std::int16_t, 256> achromatic_s_{};
  std::array<std::int16_t, 32 * 32> hue_tol_{};  // [S / 8][V / 8]
};

struct Segmentation {
  struct Region {
    int pixels = 0;
    cv::Vec3d mean_bgr{0, 0, 0};
    cv::Rect bbox;
  };
  cv::Mat labels;  // CV_32SC1, region index per pixel, 0 .. regions.size() - 1
  std::vector<Region> regions;
};

// The segmenter keeps its work buffers between calls: after the first image of a size it
// allocates only when the number of code elements grows.
class CscSegmenter {
 public:
  explicit CscSegmenter(const CscOptions& options = {});
  ~CscSegmenter();
  CscSegmenter(const CscSegmenter&) = delete;
  CscSegmenter& operator=(const CscSegmenter&) = delete;

  // Segments a CV_8UC3 BGR image. Throws std::invalid_argument for another type.
  void Segment(const cv::Mat& bgr, Segmentation& out);
  Segmentation Segment(const cv::Mat& bgr) {
    Segmentation s;
    Segment(bgr, s);
    return s;
  }
  // Number of levels built in the last call (for documentation and tests).
  int levels() const;

 private:
  struct Impl;
  Impl* impl_;
};

// Converts a BGR colour (0..255 per channel, floating point) to 8-bit full-circle HSV
// as OpenCV's COLOR_BGR2HSV_FULL does.
cv::Vec3b BgrToHsvFull(double b, double g, double r);

}  // namespace roughscan::core
