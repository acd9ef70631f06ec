// Alignment of the previous frame's texture with the current one inside a stripe window,
// after the ground homography of the motion search (core/measure/ground_motion.hpp).
//
// Why: the motion search measures the ground's shift on a bird's-eye grid beside the
// stripe window and turns it into a ground translation t; the warp of the difference is
// the homography of t. When the head rotates between frames (the wheels following the
// terrain pitch the robot, the head's jitter), the image moves by a nearly uniform shift
// on top of the translation's, which the translation model scales by the grid's pixels
// per metre instead: at the stripe window the warp is then off by that shift times the
// ratio of the two scales minus 1 (1.37 x the rotation's shift in scenarios/outdoor.yaml,
// up to 10 px), and the texture left in the difference hides the stripe.
//
// What: the uniform column shift s (pixels of the previous image) added to the warp,
//   H_s = [1 0 s; 0 1 0; 0 0 1] * prev_from_cur,
// that minimises the texture left in the difference over the window,
//   C(s) = mean over rows r, columns c outside the stripes of max(0, R_cur - R_prev(H_s)),
// where the stripes are left out: the columns within the guard g of each row's brightest
// current pixel, and of the column the shifted warp reads the previous frame's brightest
// pixel from (its stripe, negative in the difference, would otherwise lower C wherever s
// moves it off the current one). The guard follows the line: g = max(stripe_guard_px,
// round(stripe_guard_widths w)), w the row's line width (full width at half its top over
// the row's darkest pixel). A webcam's 8-12 px line still reaches 7-9 px from its peak at
// 5 % of it; a fixed 6 px guard let its flanks and halo pass for ground texture, and the
// shift then pulled the previous line onto the current one (scenarios/webcam.yaml, gravel:
// the search 9.6 px off, -26.7 %; with this guard 1.8 px, -12.5 %; docs/roughness.md, "The
// motion search on the webcam"). The paper camera's 2-3 px line keeps the 6 px. Integer s in
// [-range, range], then the equiangular (V) fit of C around its minimum,
//   d = (C(s-1) - C(s+1)) / (2 (max(C(s-1), C(s+1)) - C(s))).
// The shift is taken only when it leaves at most (1 - min_gain) of C(0): on a ground
// without texture (shade behind the band-pass filter) C is flat noise and the warp stays.
//
// Cost: C is a mean, so it is taken over a grid of sampled pixels of the window, every
// k-th row and k-th column with k = round(sqrt(area / sample_px)) (at least 1: windows of
// up to about 1.5 sample_px are taken whole), about sample_px pixels whatever the image
// size. The shifted warp moves every source by s columns alone, so a pixel's bilinear
// weights and source row are the same for every s: each sampled pixel's source is found
// once, and its differences for all 2 range + 1 shifts are computed together from the
// previous plane's bytes along the source row (sixteen shifts per vector with AVX2, where
// the processor has it; bilinear with 7-bit weights, in 16-bit integers).
// The stripes' columns are found on the sampled rows only, the previous one among the
// columns the shifted warps read.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace roughscan::core {

struct WindowAlignmentOptions {
  int range_px = 12;        // largest |s| searched
  int stripe_guard_px = 6;  // columns each side of a row's brightest pixel left out, at least
  // ... and at least this many times the row's line width (its full width at half its top
  // over the row's darkest pixel), so that the guard follows a wide line and its halo; 0: the
  // fixed guard alone
  double stripe_guard_widths = 2.5;
  double min_gain = 0.1;      // least relative drop of C(0) for the shift to be taken
  int sample_px = 4096;       // about how many window pixels C is averaged over (> 0)
  bool vector_kernel = true;  // false: the scalar reference code (the vectors give the same bits)
};

struct WindowAlignment {
  double shift_px = 0.0;  // s taken (0 when not taken)
  bool taken = false;
  double cost_zero = 0.0;  // C(0), the texture left by the homography alone (grey levels per px)
  double cost_best = 0.0;  // C at the best integer s
};

class WindowAligner {
 public:
  // `window`: the stripe window (image coordinates). Throws std::invalid_argument for a
  // negative range or guard, a min_gain outside [0, 1) or a sample_px below 1.
  WindowAligner(const cv::Rect& window, const WindowAlignmentOptions& options);

  // `current`, `previous`: 8-bit planes of one size holding the window and the sources
  // of its warp (RedDifference's contract). `prev_from_cur` is updated with the shift
  // taken. No allocation after the first call.
  WindowAlignment Align(const cv::Mat& current, const cv::Mat& previous,
                        Eigen::Matrix3d& prev_from_cur);

 private:
  // Adds the sampled pixels of window row `r` to sum_ / count_ (every shift).
  void AddRow(const cv::Mat& current, const cv::Mat& previous, const Eigen::Matrix3d& prev_from_cur,
              int r);

  cv::Rect window_;
  WindowAlignmentOptions options_;
  int sample_step_ = 1;                 // k: every k-th row and column of the window is sampled
  int lanes_ = 8;                       // 2 range + 1 shifts, rounded up to whole blocks of eight
  std::vector<std::int16_t> prev_col_;  // per shift, where the shifted warp reads the previous
                                        // stripe on the row (window-relative column)
  std::vector<std::uint32_t> row_sum_, row_count_;  // per shift, one row's sums
  std::vector<std::uint64_t> sum_, count_;          // per shift, over the sampled rows
  // One row's sampled pixels whose every shifted source cell lies inside the previous plane:
  // byte offset of the cell of shift -range, bilinear weights (7 bit), 128 R_cur, column.
  std::vector<std::int32_t> offset_, weight_x_, weight_y_, current_, column_;
  std::vector<double> cost_;  // C(s) for s = -range .. range
};

}  // namespace roughscan::core
