// Isolated-spike rejection on a measured stripe profile: the Hampel identifier, applied
// along the rows of one stripe before the multiscale variance (processing.despike).
//
// Why: on rigid ground (dirt, gravel, coarse gravel, rough paper) a few rows per frame
// have no stripe to find (it falls into a dark gap or behind a stone) and the sub-pixel
// centre lands on noise, tens of millimetres away. One such row adds about d^2 / N to the
// variance at EVERY scale (d the spike height, N the rows), so a few per frame lift the
// whole curve to a floor of 1-2 mm and hide how the roughness falls toward small scales
// (docs/experiments.md, Fig. 3). A real surface cannot jump away from both neighbours
// and back within one row while its neighbourhood is smooth; a row that does is a
// measurement error. Where most rows are random (grass blades occluding the stripe) the
// neighbourhood spread is large, few rows qualify, and the occlusion still reads as
// roughness, as the paper intends.
//
// Rule, per row i with a finite height z_i, over the finite heights of rows i-k .. i+k
// other than i (at least k of them; otherwise the row is left alone):
//   m_i = median,  s_i = 1.4826 * median |z_j - m_i|   (the MAD, a robust sigma)
//   z_i is a spike when |z_i - m_i| > t * max(s_i, floor_m); it is replaced by m_i.
// Every decision uses the heights as measured (the filter does not cascade). Defaults:
// k = 3 rows, t = 3 (Hampel's usual three sigma), floor_m = 1.2 mm, one pixel of stripe
// displacement at the default geometry (docs/geometry.md): a deviation below 3 pixels is
// never called a spike, so quantisation and sub-pixel noise are never touched.
#pragma once

#include <span>
#include <vector>

namespace roughscan::core {

struct DespikeOptions {
  int half_width_rows = 3;  // k, @pre k >= 1
  double threshold = 3.0;   // t, @pre t > 0
  double floor_m = 0.0012;  // @pre floor_m >= 0
};

// Replaces the spikes of `height_m` (NaN: no sample) by their neighbourhood median;
// returns how many were replaced. `scratch` keeps its capacity between calls, so a
// caller that keeps it allocates nothing after the first profile of the largest size.
// Throws std::invalid_argument when an option breaks its precondition.
int DespikeProfile(std::span<double> height_m, const DespikeOptions& options,
                   std::vector<double>& scratch);

}  // namespace roughscan::core
