// The run's truth scoring as a frame observer (docs/design.md §3, §7): the one place where
// a measured frame is compared with what the simulator knows. Every verb that scores a run
// (run, navigation) adds a TruthScorer to its core::FrameLoop.
//
// Per measured frame, stripe by stripe s:
//   rows     ScoreRows(profile_s, truth.stripes[s]), summed over the stripes, except on a
//            frame that opened a differencing chain (FrameResult::first_of_chain): no
//            stripe could be sought in it, so its rows are not counted as missed;
//   variance v_true,s = MultiscaleVariance(lateral_s, TrueProfile(s, lateral_s)) per
//            scale, through the same core::MultiscaleVariance (scales, detrend) as the
//            estimate, only on frames with a measurement;
//   ground   v_ground,s = MultiscaleVariance(g, TrueProfile(s, g)) on a uniform lateral
//            grid g: as many points as the profile has rows whose line of light meets the
//            ground, evenly from the smallest to the largest true lateral position of
//            those rows (the span the stripe covers in the image), whatever was detected
//            or hidden from the camera; NaN samples only where no laser ray reaches the
//            ground point (laser shadow), which the 80 % window rule skips like any gap;
//   frame    v_true = mean over the stripes of the finite v_true,s (NaN when none), the
//            way the pipeline averages its stripes; v_ground likewise.
// Without a simulator (hardware, replay) the frame is added without truth. Frames the loop
// captured without measuring (result null: turning in place) are not scored.
#pragma once

#include <vector>

#include "core/measure/frame_loop.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/processing_config.hpp"
#include "eval/scoring.hpp"
#include "sim/simulator.hpp"

namespace roughscan::eval {

class TruthScorer : public core::FrameObserver {
 public:
  // `simulator` (may be null: no truth) must outlive the scorer; its truth() and
  // TrueProfile() describe the frame the loop just captured (the simulator, or a
  // recording's kept truth).
  TruthScorer(const core::ProcessingConfig& processing, const sim::TruthSource* simulator);

  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming& timing) override;

  // The scores so far (frames in loop order) and the run's summary.
  const Scorer& scorer() const { return scorer_; }
  const std::vector<FrameScore>& frames() const { return scorer_.frames(); }
  RunScores Finish() const { return scorer_.Finish(); }

 private:
  const sim::TruthSource* simulator_;
  Scorer scorer_;
  core::MultiscaleVariance truth_variance_;
  core::MultiscaleResult truth_result_;
  // Fills ground_lateral_m_ with the uniform grid over stripe `truth`'s span on the
  // profile's rows (empty when fewer than two rows meet the ground).
  void GroundGrid(const core::Profile& profile, const sim::StripeTruth& truth);

  std::vector<double> true_height_m_;                        // one stripe's true profile
  std::vector<std::vector<double>> stripe_variance_;         // per scale, per stripe
  std::vector<double> truth_per_frame_m2_;                   // per scale, the stripes' mean
  std::vector<double> ground_lateral_m_;                     // one stripe's uniform grid
  std::vector<std::vector<double>> ground_stripe_variance_;  // per scale, per stripe
  std::vector<double> ground_per_frame_m2_;                  // per scale, the stripes' mean
};

}  // namespace roughscan::eval
