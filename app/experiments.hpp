// The paper's experiments inside one run (issue 5, docs/experiments.md): per-frame surface
// classification against a template database, the per-class survey (Fig. 3), the located
// roughness edges (Fig. 4) and the stripe-extraction stages of one frame (Fig. 2).
//
// A frame observer of the run's core::FrameLoop (OnFrame after the pipeline's Step for
// every frame); after the loop,
// Annotate puts the estimated class and its confidence into the frames of series.csv and
// AddToReport adds the `classification`, `survey`, `boundary` and `stages` sections that
// the scenario asks for (and writes the stage images beside report.json).
//
// Scoring rules:
//   classification.accuracy   over the "settled" frames: the running average holds K
//                             measured frames, all on the frame's true class (a K-frame
//                             average that straddles two surfaces belongs to neither); the
//                             accuracy over every frame with a class is given beside it
//   survey                    per class met, sqrt of the mean per-frame variance over its
//                             measured frames (estimated and true, paired per scale)
//   boundary.edge_error_m     located minus true edge distance, one per true edge, in
//                             order along the run
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "app/report.hpp"
#include "app/scenario.hpp"
#include "core/classify/colour_cue.hpp"
#include "core/classify/surface_classifier.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/pipeline.hpp"
#include "eval/scoring.hpp"
#include "sim/simulator.hpp"

namespace roughscan::app {

// Colour cue of a frame outside the stripe windows' columns (all windows' union).
bool MeasureFrameColour(const cv::Mat& bgr, const std::vector<cv::Rect>& stripe_windows,
                        core::ColourFeatures& out);

// Mean of the last K colour cues (frames without a cue are skipped), summed oldest first.
// Not core::RunningAverage: its ring-order sum would move the classifier's confidences
// (and the templates' colour statistics) in the 16th digit.
class ColourAverage {
 public:
  explicit ColourAverage(int frames) : frames_(frames) {}
  void Add(const core::ColourFeatures& features);
  // False (and NaN) when no cue is in the window.
  bool Mean(core::ColourFeatures& out) const;

 private:
  int frames_;
  std::deque<core::ColourFeatures> history_;
};

class ExperimentRecorder : public core::FrameObserver {
 public:
  // Loads the template database when classification is enabled and checks it against
  // the scenario (scales, seed never used for the templates). Throws InputError naming
  // the scenario key at fault. `truth` (null without one: the simulator, or a replayed
  // simulator recording's kept truth) gives the stage figure's true profile and must
  // outlive the recorder.
  ExperimentRecorder(const Scenario& scenario, std::vector<cv::Rect> stripe_windows,
                     const sim::TruthSource* truth = nullptr);
  ~ExperimentRecorder() override;

  // After pipeline.Step on `frame`; frames captured without measuring (null) are skipped.
  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming& timing) override;

  // Sets est_class and class_confidence of each frame (frames in OnFrame order).
  void Annotate(std::vector<eval::FrameScore>& frames) const;

  // Adds the experiment sections to `report` and writes the stage files into
  // out_dir/stages/. `frames` as annotated.
  void AddToReport(const std::vector<eval::FrameScore>& frames,
                   const std::filesystem::path& out_dir, Json& report) const;

  bool classifying() const { return static_cast<bool>(classifier_); }
  // Whether the recorder needs the pipeline's debug view (PipelineOptions::debug_view):
  // the stages figure takes the pipeline's own difference image.
  static bool NeedsDebugView(const Scenario& scenario) {
    return scenario.experiment.stages_frame >= 0;
  }

 private:
  struct FrameClass {
    core::SurfaceClass primary = core::SurfaceClass::kUnknown;  // as configured
    double confidence = 0.0;
    // The other cue set, for the colour ablation (shape only when the primary uses
    // colour, shape + colour when it does not and the database has colour).
    core::SurfaceClass alternative = core::SurfaceClass::kUnknown;
    bool classified = false;
    bool unknown = false;  // far from every template (core::Classification::unknown)
  };
  struct Stages {
    bool captured = false;
    std::int64_t frame = -1;
    cv::Mat previous_bgr, current_bgr, difference;  // difference: the pipeline's, window size
    cv::Rect window;
    core::Profile profile;
    std::vector<double> true_height_m;  // per profile row (NaN: none)
    double motion_px = 0.0;
  };

  Json ClassificationSection(const std::vector<eval::FrameScore>& frames) const;
  Json SurveySection(const std::vector<eval::FrameScore>& frames) const;
  Json BoundarySection(const std::vector<eval::FrameScore>& frames) const;
  Json StagesSection(const std::filesystem::path& out_dir) const;

  Scenario scenario_;
  const sim::TruthSource* truth_;  // the simulator or a recording's kept truth
  std::vector<cv::Rect> windows_;
  std::filesystem::path templates_path_;
  std::unique_ptr<core::SurfaceClassifier> classifier_, alternative_;
  ColourAverage colour_average_;
  core::SignatureWindow window_;  // the K frames behind the signature (v_f, F_f)
  std::vector<double> floor_mean_, median_, signature_, colour_selected_;
  std::vector<FrameClass> classes_;
  cv::Mat previous_bgr_;
  Stages stages_;
};

}  // namespace roughscan::app
