#include "eval/scoring.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/math.hpp"
#include "core/base/median.hpp"

namespace roughscan::eval {

namespace {
using core::kNaN;  // core/base/math.hpp
}  // namespace

RowScore ScoreRows(const core::Profile& estimate, const sim::StripeTruth& truth) {
  RowScore score;
  const std::size_t rows = truth.visible.size();
  for (std::size_t i = 0; i < estimate.row.size(); ++i) {
    const int row = estimate.row[i];
    if (row < 0 || static_cast<std::size_t>(row) >= rows) continue;
    // The line of light meets the ground on this row; the camera may not see it.
    if (static_cast<std::size_t>(row) < truth.lateral_m.size() &&
        std::isfinite(truth.lateral_m[row])) {
      ++score.ground_rows;
      if (i < estimate.height_m.size() && std::isfinite(estimate.height_m[i]))
        ++score.ground_rows_measured;
    }
    if (!truth.visible[row]) continue;
    ++score.visible;
    // Detected: the stripe column is where the truth puts it.
    const double col = i < estimate.col_px.size() ? estimate.col_px[i] : kNaN;
    const double true_col =
        static_cast<std::size_t>(row) < truth.col_px.size() ? truth.col_px[row] : kNaN;
    if (std::isfinite(col) && std::isfinite(true_col) &&
        std::abs(col - true_col) <= kDetectionTolerancePx)
      ++score.detected;
    // Height error of every visible row that has an estimate, right or wrong.
    const double h = i < estimate.height_m.size() ? estimate.height_m[i] : kNaN;
    const double true_h =
        static_cast<std::size_t>(row) < truth.height_m.size() ? truth.height_m[row] : kNaN;
    if (std::isfinite(h) && std::isfinite(true_h)) {
      ++score.compared;
      score.sum_sq_height_error_m2 += (h - true_h) * (h - true_h);
    }
  }
  return score;
}

double Median(std::vector<double> values) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  if (values.empty()) return kNaN;
  return core::MedianInPlace(values.data(), values.size());
}

Scorer::Scorer(std::vector<double> scales_m, int running_average_frames,
               core::NoiseCorrection correction)
    : scales_m_(std::move(scales_m)),
      true_average_(std::max(1, running_average_frames), static_cast<int>(scales_m_.size())),
      ground_average_(std::max(1, running_average_frames), static_cast<int>(scales_m_.size())),

      running_average_frames_(std::max(1, running_average_frames)),
      correction_(correction) {}

namespace {
// The frames' variances and floors as frames x scales matrices (SummariseRoughness's input);
// with `paired`, a scale of a frame without truth is left out (NaN), like the run average.
void FrameMatrices(std::span<const FrameScore* const> frames, std::size_t scales, bool paired,
                   std::vector<double>& variance, std::vector<double>& floor) {
  variance.assign(frames.size() * scales, kNaN);
  floor.assign(frames.size() * scales, kNaN);
  for (std::size_t i = 0; i < frames.size(); ++i)
    for (std::size_t s = 0; s < scales; ++s) {
      const FrameScore& f = *frames[i];
      if (paired && !std::isfinite(f.true_variance_m2[s])) continue;
      variance[i * scales + s] = f.est_variance_m2[s];
      if (s < f.noise_floor_variance_m2.size())
        floor[i * scales + s] = f.noise_floor_variance_m2[s];
    }
}
}  // namespace

const FrameScore& Scorer::Add(const core::FrameResult& result, std::int64_t frame, double time_s,
                              double distance_m, std::span<const double> truth_variance_m2,
                              const RowScore& rows, bool has_truth, double true_shift_px,
                              std::string true_class, double core_ms, double render_ms,
                              std::span<const double> ground_variance_m2) {
  const std::size_t n = scales_m_.size();
  FrameScore f;
  f.frame = frame;
  f.time_s = time_s;
  f.distance_m = distance_m;
  f.true_class = std::move(true_class);
  f.has_measurement = result.has_measurement;
  f.est_variance_m2.assign(n, kNaN);
  f.avg_variance_m2.assign(n, kNaN);
  f.true_variance_m2.assign(n, kNaN);
  f.ground_variance_m2.assign(n, kNaN);
  for (std::size_t s = 0; s < n; ++s) {
    if (result.has_measurement && s < result.instant_variance_m2.size())
      f.est_variance_m2[s] = result.instant_variance_m2[s];
    if (s < result.average_variance_m2.size()) f.avg_variance_m2[s] = result.average_variance_m2[s];
    if (result.has_measurement && s < truth_variance_m2.size())
      f.true_variance_m2[s] = truth_variance_m2[s];
    if (result.has_measurement && s < ground_variance_m2.size())
      f.ground_variance_m2[s] = ground_variance_m2[s];
  }
  // The true running average follows the pipeline's: one push per frame it averaged.
  if (has_truth) {
    has_truth_ = true;
    if (result.has_measurement) {
      true_average_.Add(f.true_variance_m2);
      ground_average_.Add(f.ground_variance_m2);
    }
    f.true_avg_variance_m2.assign(n, kNaN);
    true_average_.Mean(f.true_avg_variance_m2);
    f.ground_avg_variance_m2.assign(n, kNaN);
    ground_average_.Mean(f.ground_avg_variance_m2);
  } else {
    f.true_avg_variance_m2.assign(n, kNaN);
    f.ground_avg_variance_m2.assign(n, kNaN);
  }
  // Noise and floors; the running average's summary over the last K measured frames
  // (this one included).
  f.noise_floor_variance_m2.assign(n, kNaN);
  if (result.has_measurement) {
    f.noise_variance_m2 = result.noise_variance_m2;
    f.noise_mad_variance_m2 = result.noise_mad_variance_m2;
    for (std::size_t s = 0; s < n && s < result.noise_floor_variance_m2.size(); ++s)
      f.noise_floor_variance_m2[s] = result.noise_floor_variance_m2[s];
  }
  std::vector<const FrameScore*> window;
  if (f.has_measurement) window.push_back(&f);
  for (auto it = frames_.rbegin();
       it != frames_.rend() && static_cast<int>(window.size()) < running_average_frames_; ++it)
    if (it->has_measurement) window.push_back(&*it);
  std::reverse(window.begin(), window.end());
  std::vector<double> variance, floor;
  FrameMatrices(window, n, false, variance, floor);
  f.avg_roughness =
      core::SummariseRoughness(scales_m_, variance, floor, static_cast<int>(window.size()));
  f.rows = rows;
  core::CountMissingRows(result, missing_rows_);
  f.motion_px = result.motion_px;
  f.true_shift_px = has_truth ? true_shift_px : kNaN;
  core_ms_.push_back(core_ms);
  render_ms_.push_back(render_ms);
  frames_.push_back(std::move(f));
  return frames_.back();
}

RunScores Scorer::Finish() const {
  const std::size_t n = scales_m_.size();
  RunScores r;
  r.scales_m = scales_m_;
  r.has_truth = has_truth_;
  r.estimated_std_m.assign(n, kNaN);
  r.ground_true_std_m.assign(n, kNaN);
  r.paired_true_std_m.assign(n, kNaN);
  r.relative_error.assign(n, kNaN);
  r.paired_relative_error.assign(n, kNaN);
  r.paired_frames.assign(n, 0);
  r.frames = static_cast<std::int64_t>(frames_.size());
  r.correction = correction_;
  // Run averages per scale: paired frames with truth, all measured frames without; the
  // ground truth over those frames where it is finite.
  for (std::size_t s = 0; s < n; ++s) {
    double est = 0.0, tru = 0.0, ground = 0.0;
    int count = 0, ground_count = 0;
    for (const auto& f : frames_) {
      const double e = f.est_variance_m2[s];
      const double t = f.true_variance_m2[s];
      if (!std::isfinite(e) || (has_truth_ && !std::isfinite(t))) continue;
      est += e;
      tru += t;
      ++count;
      const double g = s < f.ground_variance_m2.size() ? f.ground_variance_m2[s] : kNaN;
      if (std::isfinite(g)) ground += g, ++ground_count;
    }
    r.paired_frames[s] = count;
    if (count == 0) continue;
    r.estimated_std_m[s] = std::sqrt(est / count);
    if (!has_truth_) continue;
    r.paired_true_std_m[s] = std::sqrt(tru / count);
    if (r.paired_true_std_m[s] > 0)
      r.paired_relative_error[s] = r.estimated_std_m[s] / r.paired_true_std_m[s] - 1;
    if (ground_count > 0) r.ground_true_std_m[s] = std::sqrt(ground / ground_count);
    if (r.ground_true_std_m[s] > 0)
      r.relative_error[s] = r.estimated_std_m[s] / r.ground_true_std_m[s] - 1;
  }
  r.true_std_m = r.paired_true_std_m;
  // Corrected sigma, floor and intervals over the same (paired) frames; the headline.
  {
    std::vector<const FrameScore*> all;
    for (const auto& f : frames_) all.push_back(&f);
    std::vector<double> variance, floor;
    FrameMatrices(all, n, has_truth_, variance, floor);
    r.roughness =
        core::SummariseRoughness(scales_m_, variance, floor, static_cast<int>(all.size()));
    // The occlusion factor 1 + gain f on the headline (1 when off).
    r.profile_missing_fraction = missing_rows_.Fraction();
    r.occlusion_gain = occlusion_gain_;
    r.occlusion_factor = core::OcclusionFactor(r.profile_missing_fraction, occlusion_gain_);
    for (std::size_t s = 0; s < n; ++s) {
      r.estimated_std_m[s] = r.roughness[s].Sigma(correction_) * r.occlusion_factor;
      // The headline error against the ground under the stripe, the paired one beside it.
      const double ground = r.ground_true_std_m[s], paired = r.paired_true_std_m[s];
      r.relative_error[s] =
          std::isfinite(ground) && ground > 0 ? r.estimated_std_m[s] / ground - 1 : kNaN;
      r.paired_relative_error[s] =
          std::isfinite(paired) && paired > 0 ? r.estimated_std_m[s] / paired - 1 : kNaN;
    }
    double noise = 0.0, noise_mad = 0.0;
    int count = 0;
    for (const auto& f : frames_)
      if (std::isfinite(f.noise_variance_m2)) {
        noise += f.noise_variance_m2;
        noise_mad += f.noise_mad_variance_m2;
        ++count;
      }
    if (count > 0) {
      r.noise_std_m = std::sqrt(noise / count);
      r.noise_mad_std_m = std::sqrt(noise_mad / count);
    }
  }
  // Rows and frames.
  double sum_sq = 0.0;
  std::int64_t compared = 0;
  for (const auto& f : frames_) {
    if (f.has_measurement)
      ++r.measured_frames;
    else
      ++r.no_measurement_frames;
    r.visible_rows += f.rows.visible;
    r.detected_rows += f.rows.detected;
    r.ground_rows += f.rows.ground_rows;
    r.ground_rows_measured += f.rows.ground_rows_measured;
    compared += f.rows.compared;
    sum_sq += f.rows.sum_sq_height_error_m2;
  }
  r.height_rmse_m = compared > 0 ? std::sqrt(sum_sq / compared) : kNaN;
  r.detected_fraction =
      r.visible_rows > 0 ? static_cast<double>(r.detected_rows) / r.visible_rows : kNaN;
  r.hidden_fraction =
      r.ground_rows > 0 ? 1.0 - static_cast<double>(r.visible_rows) / r.ground_rows : kNaN;
  r.missing_fraction =
      r.ground_rows > 0 ? 1.0 - static_cast<double>(r.ground_rows_measured) / r.ground_rows : kNaN;
  r.core_ms_median = Median(core_ms_);
  r.render_ms_median = Median(render_ms_);
  return r;
}

}  // namespace roughscan::eval
