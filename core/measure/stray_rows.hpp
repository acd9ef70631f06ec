// Rows whose centre is off the line of light (issue 24): where a stone or a ridge hides
// the line from the camera, or the difference left nothing of it, the row holds no stripe
// and its maximum is whatever is left (read noise of a dark undifferenced plane, a texture
// residual of the difference). The extractor's confidence, 1 - (largest value outside the
// guard) / peak, is relative, so such a row can pass the weak-row rule: on rough paper in
// shade behind the filter (a black plane, searched undifferenced) at confidence 1, on
// gravel in sun at 0.60-0.76. Their centres land 10-50 px off the line, 10-60 mm off the
// ground (simulator truth, scenarios/sweeps/outdoor_defaults.yaml set-up, development seed
// 12: 16 such rows of 14117 lifted the std at 20 mm by +188 % on rough paper in shade, 17
// of 13152 by +72 % at 30 mm on gravel), and the despiker's neighbourhood median does not
// hold against a run of them (6 in 7 rows).
//
// The line is one continuous curve in the image: from one row to the next its column moves
// by the height step times the head's pixels per metre of height (~1 px per 1.2 mm on the
// default head). The test, per row i with a centre c_i: the nearest centre on each side
// within max_gap_rows rows (c_j, g = |i - j| rows away) agrees when
//   |c_i - c_j| <= max_step_px g,
// and the row is kept when one side agrees; otherwise it is dropped (centre NaN,
// confidence 0). Stray centres scatter over the window and agree with no neighbour; a true
// centre agrees with one at least unless both of its neighbours are stray or it stands
// alone between gaps (such rows are lost, at most a few per run).
#pragma once

#include <span>

namespace roughscan::core {

// The step a row's centre may move per row: 2 px, a 2.4 mm height step per row of the
// default head (a stone's flank; the stray centres of the runs above are 10-50 px off),
// over gaps up to 3 rows (a longer gap is a hidden stretch: its far side is not compared).
inline constexpr int kStrayMaxGapRows = 3;
inline constexpr double kStrayMaxStepPx = 2.0;

// `col_px`, `confidence`: one per window row, as ExtractStripe wrote them; `scratch`: at
// least col_px.size() doubles. max_gap_rows >= 1, max_step_px > 0. Returns the number of
// rows dropped. No allocation.
int DropStrayRows(int max_gap_rows, double max_step_px, std::span<double> col_px,
                  std::span<float> confidence, std::span<double> scratch);

}  // namespace roughscan::core
