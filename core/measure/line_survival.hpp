// Rows whose differenced line is a remnant (issue 15): the two-frame difference
// D = max(0, S_cur - S_prev(H x)) keeps the stationary stripe only where the previous
// frame's stripe, moved with the ground by the warp, lands beside it. When the ground moves
// less than the line's width in the image between two frames, the previous stripe lands
// on the current one and cancels most of it; what is left is a sliver of one flank, which
// the extractor may still read as a confident line a few pixels off. On MJPEG frames the
// red-minus-green line is widened by the 4:2:0 chroma (half resolution), so slivers
// survive on many rows (docs/roughness.md, "The stripe signal on MJPEG frames").
//
// The test, per row with a centre c: the row's line in the current plane,
//   A_cur = max_row S_cur - median_row S_cur   (over the window's row),
// against what the difference kept at the centre found, A_diff = max D(c - w .. c + w). The
// row is dropped (centre NaN, confidence 0) when A_diff < min_fraction A_cur: less than that
// fraction of the line survived the difference, or the centre is on a remnant beside the
// cancelled line (on gravel, seed 11, frame 31 of scenarios/webcam.yaml, such rows sit on a
// 5 DN speck 12 px from a 53 DN line that the difference removed).
#pragma once

#include <span>

#include <opencv2/core.hpp>

namespace roughscan::core {

// `current`: the plane differenced (CV_8UC1, image coordinates); `diff`: its difference
// inside `window` (CV_16UC1, 8.8 fixed point, core/frame_difference.hpp); `col_px`,
// `confidence`: one per window row, as ExtractStripe wrote them (image columns).
// `half_width_px`: w above (> 0). Returns the number of rows dropped. No allocation.
int DropCancelledRows(const cv::Mat& current, const cv::Mat& diff, const cv::Rect& window,
                      double min_fraction, int half_width_px, std::span<double> col_px,
                      std::span<float> confidence);

}  // namespace roughscan::core
