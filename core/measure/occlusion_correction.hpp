// Sigma corrected for the stripe's rows that have no height (issue 21; docs/roughness.md,
// "Occlusion correction"). On stones the rows a head loses (flanks dim or hidden from the
// camera, the valleys behind them, rows rejected as weak) are the roughest part of the
// profile, so the sigma of the rows kept reads low, and by more the more rows are lost.
// With f the fraction of the measured profiles' rows without a height (hidden, unlit, not
// found or rejected; computed from the pipeline's output alone, so it works on hardware):
//   sigma_c = sigma (1 + gain f)
// one factor for every scale (the bias on gravel is flat over 20-180 mm). gain = 0 leaves
// sigma as it is (the default); the shipped value is fitted on development seeds
// (docs/roughness.md) and holds only for the classes it was fitted on.
#pragma once

#include <cstdint>

#include "core/measure/pipeline.hpp"

namespace roughscan::core {

// Rows of the profiles and those among them without a finite height.
struct MissingRows {
  std::int64_t rows = 0;
  std::int64_t missing = 0;
  // missing / rows; NaN when no row was counted.
  double Fraction() const;
};

// Adds a measured frame's profiles to `count` (a frame without a measurement, or one that
// opened a differencing chain, has no stripe to count and is skipped).
void CountMissingRows(const FrameResult& result, MissingRows& count);

// 1 + gain f: the factor on sigma; 1 when gain is 0 or f is not finite.
double OcclusionFactor(double missing_fraction, double gain);

}  // namespace roughscan::core
