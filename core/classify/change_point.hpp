// Where does the roughness change? Locates surface edges (e.g. the two edges of a dirt path
// crossed by the robot, Fig. 4) from a roughness series at one scale.
//
// The rule (docs/experiments.md): along the measured frames the true value is piecewise
// constant with E change points, s(i) = b_j for frames i in segment j, and the series is
// observed through a trailing running average over the last K measured frames (K = 1: the
// per-frame values themselves; fewer frames at the start, K_n = min(K, n + 1)):
//   m(n) = (1/K_n) sum_{i=n-K_n+1..n} s(i) = sum_j f_nj b_j,
// with f_nj the fraction of the window at n lying in segment j. For every placement of the
// E change points (each segment at least `min_segment_frames` long) the levels b are the
// least-squares solution, and the placement with the smallest residual wins. With K > 1
// the averaging is part of the model, so the running average's lag of (K-1)/2 frames is
// removed by construction; with K = 1 and `log_values`, the fit is to ln of the per-frame
// values (per-frame variances scatter multiplicatively, so this is the maximum-likelihood
// step fit for log-normal scatter). A change point between measured frames e-1 and e is
// placed half way between their distances.
// Exhaustive search: O(N^E) placements of O(N) each, E = 1 or 2, N up to a few hundred.
#pragma once

#include <span>
#include <vector>

namespace roughscan::core {

struct ChangePointOptions {
  int edges = 2;                   // E: 1 or 2
  int running_average_frames = 1;  // K of the series being analysed (1: per-frame values)
  bool log_values = false;         // fit ln(value) (only with K = 1; values must be > 0)
  int min_segment_frames = 5;      // shortest segment allowed (frames)
};

struct ChangePointResult {
  std::vector<double> edge_m;   // distance of each change point, ascending
  std::vector<int> edge_index;  // index (into the input) of the first frame after it
  std::vector<double> level;    // fitted true level of each segment (E + 1)
  double residual = 0.0;        // sum of squared residuals of the best fit
  bool found = false;           // false when too few finite samples for E edges
};

// `distance_m` and `values` per frame (same length); frames where either is NaN (or, with
// log_values, the value is <= 0) are treated as unmeasured and skipped: they do not enter
// the running-average windows. `level` is in the units fitted (ln units with log_values).
// Throws std::invalid_argument on mismatched lengths or options out of range.
ChangePointResult LocateChangePoints(std::span<const double> distance_m,
                                     std::span<const double> values,
                                     const ChangePointOptions& options);

// Edges of a ground-truth label sequence: the distance half way between consecutive frames
// whose labels differ (frames with label < 0 are skipped).
std::vector<double> LabelEdges(std::span<const double> distance_m, std::span<const int> label);

}  // namespace roughscan::core
