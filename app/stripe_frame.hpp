// One camera frame of a roughness run with the detected stripe and its confidence drawn on
// it (issue 20): stripe_frame.png next to report.html, embedded there, so a reader sees what
// the extractor found in a real frame (drawn with OpenCV, no Python needed).
//
// The frame: the first measured frame at or after half the frame budget (the run's middle,
// past the exposure loop's settling), or the last measured one when the run ends earlier.
// A figure: written when the run makes figures (not with --no-figures, so sweeps stay small).
// Drawn per stripe row with a column: a dot coloured by the row's confidence (green >= 0.8,
// yellow 0.5-0.8, red < 0.5); with truth, the true column as a small cyan tick beside it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "app/report.hpp"
#include "app/report_sections.hpp"
#include "core/measure/frame_loop.hpp"
#include "sim/simulator.hpp"

namespace roughscan::app {

class StripeFrameObserver : public core::FrameObserver {
 public:
  // `truth` may be null; `max_frames` is the loop's frame budget.
  StripeFrameObserver(const sim::TruthSource* truth, std::int64_t max_frames)
      : truth_(truth), target_(max_frames / 2) {}
  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming& timing) override;

  // Adds report["stripe_frame"] {frame, rows_found, mean_confidence}; nothing when no frame
  // was measured.
  void AddToReport(Json& report) const;
  // With `write`, draws the kept frame into out_dir/stripe_frame.png (atomically); without,
  // removes a stale one, so report.html shows only this run's frame.
  void WriteFigure(const std::filesystem::path& out_dir, bool write) const;

 private:
  const sim::TruthSource* truth_;
  std::int64_t target_;
  bool done_ = false;  // the target frame is kept
  bool kept_ = false;
  std::int64_t frame_index_ = 0;
  cv::Mat bgr_;
  std::vector<core::Profile> profiles_;
  std::vector<std::vector<double>> true_col_px_;  // per stripe, per row (empty: no truth)
};

}  // namespace roughscan::app
