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
// The stray picks are no line: they scatter over the window, or, where some other faint
// light lies on the hidden rows (rough paper in shade, 200 mW dimmed to 2 mW: picks at
// about 0.15 of the line's peak, 111-112 px or 188-190 px for 2-3 rows where the line is
// at 160), make a short run beside it. The line of light is one continuous curve in the
// image: from one row to the next its column moves by the height step times the head's
// pixels per metre of height (~1 px per 1.2 mm on the default head). The test: rows i < j
// with centres are linked when
//   j - i <= max_gap_rows   and   |c_i - c_j| <= max_step_px (j - i),
// the runs are the linked groups, and the rows of runs shorter than min_run_rows are
// dropped (centre NaN, confidence 0). A true centre is lost where the line is seen on fewer
// than min_run_rows rows between breaks (hidden stretches longer than max_gap_rows, or
// steps steeper than max_step_px per row).
//
// The rule's model is a continuous line with a few strays. Where the short runs are more
// than max_stray_fraction of the profile's centres the model does not hold (grass: the
// line broken on blades at every height, 6-26 centres a profile of which 69-100 % are in
// short runs; mulch 0-25 %, gravel 0-4 %, quickstart set-up, seed 11, 30 frames) and the
// profile is left as it is (the measurement before the rule).
//
// Where the weak-row rule keeps dim rows (scenarios/outdoor.yaml keeps rows down to
// confidence 0.3: in sun a stone's steep or dark faces give true rows of 0.3-0.6), faint
// picks make runs as long as min_run_rows: rough paper in 300-1000 W/m^2, seed 92 of
// scenarios/sweeps/outdoor_defaults.yaml, frame 38: 4 rows at column 130.0, confidence
// 0.40-0.50, where the line is at 160 (+44 % at 30 mm); seed 73, 200 mW, frame 33: 3 rows
// at 214-216 px of confidence 0.65-1 that a fourth at 0.46 made a run of 4 (+49 %). A dim
// row is believed when it continues a line seen confidently, as an edge linker's
// hysteresis does: with min_seed_confidence > 0 a run's length is the number of its rows
// that reach it, so a run is kept only when it would be on its confident rows alone, and
// the dim rows it links ride along. With min_seed_confidence at or below the weak-row
// threshold the rule is unchanged (every centre left reaches it).
#pragma once

#include <span>

namespace roughscan::core {

// Defaults: a step of 2 px per row, a 2.4 mm height step per row of the default head (a
// stone's flank; the stray centres of the runs above are 10-50 px off), over gaps up to 3
// rows (a longer gap is a hidden stretch: its far side is not compared), runs of at least
// 4 rows (the stray runs above have 2-3; measured on development seeds 11-13 of
// scenarios/sweeps/outdoor_defaults.yaml: 3 left the +84 % at 50 mm of rough paper in
// shade at 200 mW, seed 11, 4 removed it).
struct StrayRowOptions {
  int max_gap_rows = 3;              // >= 1
  double max_step_px = 2.0;          // > 0
  int min_run_rows = 4;              // >= 1
  double max_stray_fraction = 0.5;   // in [0, 1]
  double min_seed_confidence = 0.0;  // in [0, 1]; 0: every row counts
};

// The seed the pipeline asks for (core/measure/pipeline.cpp): quickstart's threshold, 0.6,
// when rows are kept below 0.5 (the 10 % check's occluded picks won at 0.51-0.54,
// docs/roughness.md); none otherwise, so the scenarios that keep rows from 0.5 or 0.6 up
// measure as before, bit for bit.
inline constexpr double kStraySeedConfidence = 0.6;
inline constexpr double kStraySeedBelowThreshold = 0.5;

// `col_px`, `confidence`: one per window row, as ExtractStripe wrote them; `scratch`: at
// least 2 col_px.size() ints. Returns the number of rows dropped. No allocation.
int DropStrayRows(const StrayRowOptions& options, std::span<double> col_px,
                  std::span<float> confidence, std::span<int> scratch);

}  // namespace roughscan::core
