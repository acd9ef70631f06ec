// The measuring core stepped frame by frame (docs/design.md §3): motion estimate (SAD patch)
// -> red-channel frame difference -> stripe per row -> triangulation -> multiscale
// detrended variance -> running average. Any backend feeds it core::Frame; it allocates
// nothing per frame after the first two frames (warm-up).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/base/calibration.hpp"
#include "core/base/frame.hpp"
#include "core/measure/processing_config.hpp"

namespace roughscan::core {

// One stripe's profile in the robot frame (x forward, y left, z up) at the measuring pose.
struct Profile {
  std::vector<int> row;           // image row of each sample
  std::vector<double> col_px;     // stripe column (sub-pixel), NaN when none
  std::vector<float> confidence;  // 0..1 per row
  std::vector<double> lateral_m;  // robot y of the lit point, NaN when none
  std::vector<double> height_m;   // robot z of the lit point, NaN when none
};

enum class Stage : int {
  kMotion = 0,
  kDifference,
  kExtraction,
  kTriangulation,
  kMultiscale,
  kAverage,
  kCount
};

// What Step computed on the way to the profiles, for figures and debugging (the
// pipeline's debug view, off by default: PipelineOptions::debug_view). It shares the
// pipeline's own buffers, so it costs no allocation per frame and is valid until the next
// Step; copy what must outlive it.
struct FrameDebugView {
  bool differenced = false;  // this frame was differenced against the previous one
  // Per stripe window (RoughnessPipeline::stripe_windows()): the positive part of the
  // current minus the warped previous stripe plane, which the extractor searched
  // (CV_16UC1 of window size, 256 D: 8.8 fixed point).
  std::vector<cv::Mat> difference;
  // The homography (pixels) that warped the previous plane onto the current one, from the
  // measured ground motion: previous-image pixel = prev_from_cur * current-image pixel.
  // Identity when the motion search failed.
  Eigen::Matrix3d prev_from_cur = Eigen::Matrix3d::Identity();
};

struct FrameResult {
  std::int64_t frame_index = 0;
  bool has_measurement = false;  // false on the first frame, or with no usable stripe
  // True when the frame was usable but opened a differencing chain (the first laser-on
  // frame, or the first after a laser-off or refused frame): no stripe could be sought in
  // it, so a scorer must not count its rows as missed.
  bool first_of_chain = false;
  // Measured image shift of the ground since the previous frame at the principal point
  // (current minus previous pixel, like sim::GroundTruth::true_shift_px): columns, rows.
  // NaN when there was no previous frame or the search failed.
  double motion_px = 0.0;
  double motion_rows_px = 0.0;
  // The measured ground translation in the robot frame (x, y), metres per frame: how the
  // ground moved relative to the robot (forward travel gives negative x).
  std::array<double, 2> ground_motion_m{};
  std::vector<Profile> profiles;            // one per laser stripe
  std::vector<double> instant_variance_m2;  // per scale, this frame (NaN if none)
  std::vector<double> average_variance_m2;  // per scale, running average over K frames
  // Per-sample height noise s^2 of this frame's profiles (core/measure/noise_floor.hpp,
  // mean over the stripes; NaN if none) and the noise floor it puts under each scale,
  // s^2 (n - 2) / n (NaN where the scale has no variance).
  double noise_variance_m2 = 0.0;
  double noise_mad_variance_m2 = 0.0;  // the robust alternative (1.4826 MAD)^2, for studies
  std::vector<double> noise_floor_variance_m2;
  std::array<double, static_cast<int>(Stage::kCount)> stage_ms{};  // per-stage wall time
  // The debug view of this frame; null unless PipelineOptions::debug_view.
  const FrameDebugView* debug = nullptr;
};

// How the pipeline runs (not what it measures: that is ProcessingConfig).
struct PipelineOptions {
  bool debug_view = false;  // fill FrameResult::debug (the difference images, homography)
};

class RoughnessPipeline {
 public:
  RoughnessPipeline(const Calibration& calibration, const ProcessingConfig& config,
                    const PipelineOptions& options = {});
  ~RoughnessPipeline();
  RoughnessPipeline(const RoughnessPipeline&) = delete;
  RoughnessPipeline& operator=(const RoughnessPipeline&) = delete;

  // Processes one frame; the reference stays valid until the next Step.
  const FrameResult& Step(const Frame& frame);
  void Reset();  // forget the previous frame and the running average

  // The stripe search window of each laser plane, and the image footprint of the motion
  // search's ground grid (texture patch plus search range), as configured.
  const std::vector<cv::Rect>& stripe_windows() const;
  cv::Rect motion_patch() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roughscan::core
