// The run's profile parameters and scaling exponent, measured vs true (docs/roughness.md
// "Profile parameters and the scaling exponent"; maths in core/measure/profile_parameters.hpp).
//
// report.json gets two sections:
//   profile_parameters {profiles, measured{ra_m, rq_m, rsk, rku, rz_m, correlation_length_m,
//       psd_slope, psd_hurst}, true{the same} (null without truth), standard}
//     each value the mean over the measured stripe profiles (every measured frame, every
//     stripe) with finite parameters; `true` is the same computed on the true profile at
//     the measured lateral positions (paired: the same samples); psd_hurst = (-slope - 1)/2;
//   scaling_exponent {measured{slope, ci95, scales, blocks}, true{...} (null without truth),
//       scenario_hurst}
//     the log-log slope of sigma vs scale (the Hurst estimate of a self-affine surface) of
//     the per-frame variances: measured = est minus the noise floor when the run subtracts
//     it (the headline's correction), true = the ground truth (eval/scoring.hpp);
//     scenario_hurst is terrain.base.hurst when the base surface is fbm, else null.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "app/report.hpp"
#include "app/scenario.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/profile_parameters.hpp"
#include "eval/scoring.hpp"
#include "sim/simulator.hpp"

namespace roughscan::app {

// Collects the parameters of every measured stripe profile (and of its truth). Add it to
// the loop after the truth source's own observer (app/recorded_truth.hpp).
class ProfileParameterObserver : public core::FrameObserver {
 public:
  // `truth` may be null (no truth); it must outlive the observer.
  explicit ProfileParameterObserver(const sim::TruthSource* truth) : truth_(truth) {}
  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming& timing) override;

  // Adds profile_parameters and scaling_exponent to `report`.
  void AddToReport(const Scenario& scenario, const eval::RunScores& scores,
                   const std::vector<eval::FrameScore>& frames, Json& report) const;

 private:
  // Per-parameter sums and counts of the finite values.
  struct Mean {
    std::vector<double> sum = std::vector<double>(8, 0.0);
    std::vector<int> count = std::vector<int>(8, 0);
    void Add(const core::ProfileParameters& p);
    Json ToJson(int profiles) const;
  };
  const sim::TruthSource* truth_;
  Mean measured_, true_;
  int profiles_ = 0;
  std::vector<double> true_height_m_;
};

}  // namespace roughscan::app
