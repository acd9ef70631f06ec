// Scores a run against the simulator's ground truth (docs/design.md §3, §7).
//
// Per frame the TruthScorer (eval/truth_scorer.hpp) hands over the pipeline's result and, when the
// backend knows it, the truth: the true multiscale variance (the true profile under the laser at
// the estimated lateral positions, through the same MultiscaleVariance) and the true stripe per
// image row. The Scorer keeps what the report and series.csv need:
//   - roughness per scale, run-averaged: est = sqrt(mean_f v_est(f)),
//     paired true = sqrt(mean_f v_true(f)), both over the frames f where both are finite at
//     that scale (paired, so they describe the same samples); without truth, est over all
//     measured frames;
//   - the ground truth per scale: ground = sqrt(mean_f v_ground(f)) over those same frames
//     where v_ground(f) is finite, v_ground being the true profile on a uniform lateral
//     grid over the stripe's whole span, whatever was detected (eval/truth_scorer.hpp);
//     the headline relative error est / ground - 1 is against it, the paired one
//     est / paired - 1 against the truth at the measured positions;
//   - with processing.occlusion_gain g > 0 the headline est is multiplied by 1 + g f, f the
//     fraction of the measured profiles' rows without a height (occlusion_correction.hpp);
//   - the true running average: core::RunningAverage over the same K measured frames;
//   - profile rows: a row is visible when the truth says the camera sees the lit point;
//     it is detected when the estimated stripe column lies within kDetectionTolerancePx of
//     the true one; the height RMSE is over visible rows with an estimated height;
//   - timings: per-frame core and render wall times (medians).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/measure/noise_floor.hpp"
#include "core/measure/occlusion_correction.hpp"
#include "core/measure/pipeline.hpp"
#include "core/measure/running_average.hpp"
#include "sim/simulator.hpp"

namespace roughscan::eval {

// A row counts as detected when |estimated - true stripe column| <= this.
inline constexpr double kDetectionTolerancePx = 2.0;

// Row statistics of one stripe in one frame.
struct RowScore {
  int visible = 0;   // rows where the camera sees the lit point
  int detected = 0;  // of those, rows with the stripe found within tolerance
  int compared = 0;  // visible rows with an estimated height
  double sum_sq_height_error_m2 = 0.0;
  int ground_rows = 0;           // rows whose line of light meets the ground, seen or hidden
  int ground_rows_measured = 0;  // of those, rows with an estimated height
};

// Compares the estimated profile with the truth row by row (Profile::row indexes the
// truth's per-row vectors).
RowScore ScoreRows(const core::Profile& estimate, const sim::StripeTruth& truth);

// What series.csv holds for one frame; variances per scale (NaN: none).
struct FrameScore {
  std::int64_t frame = 0;
  double time_s = 0.0;
  double distance_m = 0.0;  // NaN when the backend does not know it
  std::string true_class = "unknown";
  std::string est_class = "unknown";
  double class_confidence = std::numeric_limits<double>::quiet_NaN();  // of est_class
  bool has_measurement = false;
  std::vector<double> est_variance_m2;
  std::vector<double> avg_variance_m2;
  std::vector<double> true_variance_m2;
  std::vector<double> true_avg_variance_m2;
  std::vector<double> ground_variance_m2;      // the ground truth (uniform grid), per scale
  std::vector<double> ground_avg_variance_m2;  // the same through the running average
  // The frame's height noise s^2 (core/measure/noise_floor.hpp; NaN: none), its robust
  // alternative, and the floor per scale; the running average's summary (corrected sigma,
  // floor, 95 % interval) over the same last K measured frames.
  double noise_variance_m2 = std::numeric_limits<double>::quiet_NaN();
  double noise_mad_variance_m2 = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> noise_floor_variance_m2;
  std::vector<core::ScaleRoughness> avg_roughness;
  RowScore rows;
  double motion_px = 0.0;
  double true_shift_px = 0.0;  // NaN without truth
};

struct RunScores {
  std::vector<double> scales_m;
  // The headline: the noise-corrected or the uncorrected std, as `correction` says.
  std::vector<double> estimated_std_m;  // NaN where no frame measured it
  // The two truths (NaN without truth): the ground under the whole stripe, and the true
  // profile at the measured lateral positions. true_std_m is paired_true_std_m (alias
  // kept for readers of older reports).
  std::vector<double> ground_true_std_m;
  std::vector<double> paired_true_std_m;
  std::vector<double> true_std_m;
  std::vector<double> relative_error;         // est / ground - 1 (NaN when either is missing)
  std::vector<double> paired_relative_error;  // est / paired - 1 (NaN when either is missing)
  std::vector<int> paired_frames;             // frames averaged per scale
  double height_rmse_m = 0.0;                 // NaN when no row was compared
  double detected_fraction = 0.0;             // NaN when no row was visible
  std::int64_t frames = 0;                    // frames processed
  std::int64_t measured_frames = 0;           // with a measurement
  // Per scale over the same frames: uncorrected and corrected std, noise floor, 95 %
  // intervals, upper-bound flags (core::SummariseRoughness).
  std::vector<core::ScaleRoughness> roughness;
  core::NoiseCorrection correction = core::NoiseCorrection::kSubtract;
  double noise_std_m = std::numeric_limits<double>::quiet_NaN();  // sqrt(mean s^2), frames
  double noise_mad_std_m = std::numeric_limits<double>::quiet_NaN();
  std::int64_t no_measurement_frames = 0;
  bool has_truth = false;
  std::int64_t visible_rows = 0;
  std::int64_t detected_rows = 0;
  std::int64_t ground_rows = 0;  // rows whose line of light meets the ground
  double hidden_fraction = 0.0;  // 1 - visible / ground rows: stripe hidden from the camera
  // 1 - measured / ground rows: no height on the row (hidden, unlit, not found or rejected).
  double missing_fraction = 0.0;
  std::int64_t ground_rows_measured = 0;
  // The occlusion correction (core/measure/occlusion_correction.hpp): the fraction of the
  // measured profiles' rows without a height (from the pipeline alone, NaN: none), the
  // gain and the factor 1 + gain f applied to estimated_std_m (1: off).
  double profile_missing_fraction = std::numeric_limits<double>::quiet_NaN();
  double occlusion_gain = 0.0;
  double occlusion_factor = 1.0;
  double core_ms_median = 0.0;    // NaN when no frame
  double render_ms_median = 0.0;  // NaN when no frame
};

class Scorer {
 public:
  // `correction` picks the headline estimated_std_m (both values are always kept).
  Scorer(std::vector<double> scales_m, int running_average_frames,
         core::NoiseCorrection correction = core::NoiseCorrection::kSubtract);

  // Adds one frame. `truth_variance_m2` (paired) and `ground_variance_m2` are empty without
  // truth; `rows` is the sum over stripes. Returns the frame's record (also kept for
  // series.csv).
  const FrameScore& Add(const core::FrameResult& result, std::int64_t frame, double time_s,
                        double distance_m, std::span<const double> truth_variance_m2,
                        const RowScore& rows, bool has_truth, double true_shift_px,
                        std::string true_class, double core_ms, double render_ms,
                        std::span<const double> ground_variance_m2 = {});

  // The headline sigma times 1 + gain f (core/measure/occlusion_correction.hpp); 0: off.
  void SetOcclusionGain(double gain) { occlusion_gain_ = gain; }

  RunScores Finish() const;
  const std::vector<FrameScore>& frames() const { return frames_; }
  const std::vector<double>& scales_m() const { return scales_m_; }

 private:
  std::vector<double> scales_m_;
  core::RunningAverage true_average_;    // the core's running average, applied to the truth
  core::RunningAverage ground_average_;  // and to the ground truth
  int running_average_frames_;
  core::NoiseCorrection correction_;
  std::vector<FrameScore> frames_;
  std::vector<double> core_ms_, render_ms_;
  bool has_truth_ = false;
  double occlusion_gain_ = 0.0;
  core::MissingRows missing_rows_;  // over the measured frames' profiles
};

// Median of the values (NaN for none); `values` is reordered.
double Median(std::vector<double> values);

}  // namespace roughscan::eval
