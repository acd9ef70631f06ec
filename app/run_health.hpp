// A run's own health (issue 20): what went wrong in a run that still finished, as warnings
// that explain. Each warning is one line: what was measured, the likely cause and the fix
// (the key to change and, where a study measured it, the value). They are printed on
// stderr ("roughscan: warning [code]: message"), kept in report.json as
// `warnings: [{code, message}, ...]`, and do not change the exit code unless the user asks
// (`roughscan run --strict`: exit 1 when there is any).
//
// Anyone may add a warning: one line, `health.Add("code", "message")`. Codes are stable
// snake_case identifiers that scripts can filter on; the ones raised here:
//   terrain_edge      the robot stopped at the terrain's edge before the frame budget
//   stream_ended      the backend (a recording, the camera) delivered fewer frames than asked
//   few_measured      fewer than kMinMeasuredFraction of the frames gave a measurement
//   stripe_not_found  the stripe was found on fewer than kMinRowFraction of the rows
//   motion_search     the ground moves faster than the motion search follows, or the
//                     search failed on more than kMaxMotionFailFraction of the frames
//   stripe_clipped    the stripe's peak is at full scale on more than kMaxClippedFraction of
//                     the rows it was found on (exposure clipped: more power adds no contrast)
//                     and the stripe was found on fewer than kClippingCostsRows of the rows
//   overexposed       more than kMaxSaturatedFraction of the laser-on frames' pixels are at
//                     full scale in red (the ground itself, not only the stripe: a fixed
//                     exposure too long for the sun) and the stripe was found on fewer
//                     than kClippingCostsRows of the rows
//   off_terrain       the simulated robot started with its footprint beyond the terrain
// The thresholds are this page's choices (a warning marks a run whose numbers a reader
// should not take at face value), not measured optima.
#pragma once

#include <cstdint>
#include <limits>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "app/report.hpp"
#include "app/scenario.hpp"
#include "core/measure/frame_loop.hpp"
#include "eval/scoring.hpp"

namespace roughscan::app {

inline constexpr double kMinMeasuredFraction = 0.8;
inline constexpr double kMinRowFraction = 0.5;
inline constexpr double kMaxMotionFailFraction = 0.2;
inline constexpr double kMaxClippedFraction = 0.5;
// The study's target detection (docs/studies.md: the smallest power reaching 95 % of rows).
inline constexpr double kClippingCostsRows = 0.95;
inline constexpr double kMaxSaturatedFraction = 0.5;

struct RunWarning {
  std::string code;     // stable identifier, e.g. "stripe_not_found"
  std::string message;  // one line: what, likely cause, fix
};

// The warnings of one run, in the order they were raised.
class RunHealth {
 public:
  void Add(std::string code, std::string message);
  const std::vector<RunWarning>& warnings() const { return warnings_; }
  bool empty() const { return warnings_.empty(); }
  bool Has(const std::string& code) const;
  // [{"code": ..., "message": ...}, ...] (an empty list when the run is healthy).
  Json ToJson() const;
  // One line per warning: "roughscan: warning [code]: message".
  void Print(std::FILE* out) const;

 private:
  std::vector<RunWarning> warnings_;
};

// What the frames themselves say, counted by HealthMonitor.
struct FrameHealth {
  std::int64_t frames = 0;           // frames captured
  std::int64_t laser_on_frames = 0;  // of those, with the laser on
  std::int64_t chained_frames = 0;   // measured frames after the one opening a chain
  std::int64_t motion_failed = 0;    // of those, the motion search gave no shift
  std::int64_t profile_rows = 0;     // rows of the profiles of chained frames
  std::int64_t rows_found = 0;       // of those, rows with a height
  std::int64_t stripe_rows = 0;      // rows with a stripe column, laser-on chained frames
  std::int64_t clipped_rows = 0;     // of those, rows whose red at the column is 255
  std::int64_t sampled_pixels = 0;   // pixels of laser-on 8-bit frames (every 4th row, column)
  std::int64_t saturated_pixels = 0;  // of those, red at 255
  // The exposure meter's median stripe contrast over the laser-on frames (app/
  // stripe_visibility.hpp; NaN when not measured): said beside a stripe that was not found.
  double stripe_contrast = std::numeric_limits<double>::quiet_NaN();
};

// A frame observer that counts FrameHealth.
class HealthMonitor : public core::FrameObserver {
 public:
  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming& timing) override;
  const FrameHealth& stats() const { return stats_; }

 private:
  FrameHealth stats_;
};

// Where the simulated robot stopped, when it stopped at the terrain's edge.
struct EdgeStop {
  bool stopped = false;
  double x_m = 0.0, y_m = 0.0;
  // The robot started with its footprint beyond the terrain (sim::Simulator::
  // started_off_terrain), and how far that footprint reaches ahead and to the side.
  bool started_off = false;
  double reach_ahead_m = 0.0, reach_side_m = 0.0;
};

// recording_damaged: one warning per note of the recording's reader (hw::Recording::
// warnings: a cut last line of frames.jsonl, a missing calibration file).
void AssessRecording(const std::vector<std::string>& notes, RunHealth& health);

// Raises the warnings above from the run's scores, frame counts and the edge stop.
void AssessRun(const Scenario& scenario, const eval::RunScores& scores, const FrameHealth& frames,
               const EdgeStop& edge, RunHealth& health);

}  // namespace roughscan::app
