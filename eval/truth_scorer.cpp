#include "eval/truth_scorer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/base/math.hpp"
#include "core/base/surface_class.hpp"

namespace roughscan::eval {

namespace {

using core::kNaN;  // core/base/math.hpp

// Mean of the finite values (NaN when none): the stripes of one frame.
double MeanFinite(const std::vector<double>& values) {
  double sum = 0.0;
  int n = 0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++n;
    }
  return n > 0 ? sum / n : kNaN;
}

}  // namespace

TruthScorer::TruthScorer(const core::ProcessingConfig& processing,
                         const sim::TruthSource* simulator)
    : simulator_(simulator),
      scorer_(processing.scales_m, processing.running_average_frames, processing.noise_correction),
      truth_variance_(processing.scales_m, processing.detrend),
      stripe_variance_(processing.scales_m.size()),
      truth_per_frame_m2_(processing.scales_m.size(), kNaN),
      ground_stripe_variance_(processing.scales_m.size()),
      ground_per_frame_m2_(processing.scales_m.size(), kNaN) {
  scorer_.SetOcclusionGain(processing.occlusion_gain);
}

void TruthScorer::GroundGrid(const core::Profile& profile, const sim::StripeTruth& truth) {
  // The span: the true lateral positions of the profile's rows that meet the ground.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int n = 0;
  for (const int row : profile.row) {
    if (row < 0 || static_cast<std::size_t>(row) >= truth.lateral_m.size()) continue;
    const double y = truth.lateral_m[row];
    if (!std::isfinite(y)) continue;
    lo = std::min(lo, y), hi = std::max(hi, y), ++n;
  }
  ground_lateral_m_.clear();
  if (n < 2 || !(hi > lo)) return;
  // n points evenly over [lo, hi], in the profile's row order (lateral decreasing with row
  // in the default head; the variance does not depend on the direction).
  for (int i = 0; i < n; ++i) ground_lateral_m_.push_back(lo + (hi - lo) * i / (n - 1));
}

void TruthScorer::OnFrame(const core::Frame& frame, const core::FrameResult* result,
                          const core::FrameTiming& timing) {
  if (!result) return;  // captured without measuring: nothing to score
  // Without a simulator: the estimate alone.
  if (!simulator_) {
    scorer_.Add(*result, frame.index, frame.time_s, kNaN, {}, RowScore{}, false, kNaN, "unknown",
                timing.core_ms, timing.capture_ms);
    return;
  }

  // Per stripe: rows against the true stripe (not on a chain's first frame), and the true
  // profile at the estimated lateral positions through the same multiscale computation.
  const sim::GroundTruth& truth = simulator_->truth();
  const std::size_t scales = truth_per_frame_m2_.size();
  for (auto& v : stripe_variance_) v.clear();
  for (auto& v : ground_stripe_variance_) v.clear();
  RowScore rows;
  for (std::size_t s = 0; s < result->profiles.size(); ++s) {
    const core::Profile& profile = result->profiles[s];
    if (s < truth.stripes.size() && !result->first_of_chain) {
      const RowScore r = ScoreRows(profile, truth.stripes[s]);
      rows.visible += r.visible;
      rows.detected += r.detected;
      rows.compared += r.compared;
      rows.sum_sq_height_error_m2 += r.sum_sq_height_error_m2;
      rows.ground_rows += r.ground_rows;
      rows.ground_rows_measured += r.ground_rows_measured;
    }
    if (!result->has_measurement) continue;
    simulator_->TrueProfile(static_cast<int>(s), profile.lateral_m, true_height_m_);
    truth_variance_.Compute(profile.lateral_m, true_height_m_, truth_result_);
    for (std::size_t k = 0; k < scales; ++k)
      stripe_variance_[k].push_back(truth_result_.variance_m2[k]);
    // The ground truth: the same computation on the uniform grid over the stripe's span.
    if (s >= truth.stripes.size()) continue;
    GroundGrid(profile, truth.stripes[s]);
    if (ground_lateral_m_.empty()) continue;
    simulator_->TrueProfile(static_cast<int>(s), ground_lateral_m_, true_height_m_);
    truth_variance_.Compute(ground_lateral_m_, true_height_m_, truth_result_);
    for (std::size_t k = 0; k < scales; ++k)
      ground_stripe_variance_[k].push_back(truth_result_.variance_m2[k]);
  }

  // The stripes averaged like the estimate; the frame added with its truths.
  for (std::size_t k = 0; k < scales; ++k) {
    truth_per_frame_m2_[k] = MeanFinite(stripe_variance_[k]);
    ground_per_frame_m2_[k] = MeanFinite(ground_stripe_variance_[k]);
  }
  scorer_.Add(*result, frame.index, frame.time_s, truth.distance_m, truth_per_frame_m2_, rows, true,
              truth.true_shift_px, std::string(core::SurfaceClassName(truth.class_under_stripe)),
              timing.core_ms, timing.capture_ms, ground_per_frame_m2_);
}

}  // namespace roughscan::eval
