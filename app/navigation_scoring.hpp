// The evaluation side of a navigation run (docs/navigation.md, "Scoring"): observers of the
// frame loop and of core::NavigationBehaviour that compare what the robot did and saw with
// the simulator's world. The behaviour knows none of this; the truth-based stop rules of a
// run (the path's end, turning back, leaving the path, leaving the terrain) live here and
// end the run through FrameLoop::Stop().
//
//   PathScorer     per drive frame, from the true pose: distance driven and followed,
//                  on-path fraction, cross-track error, the trajectory; the stop rules
//   GraphBaseline  the OpenCV graph-segmentation baseline (opencv_ximgproc, a contrib
//                  module the core does not link): segments the same SNN-smoothed mosaics
//                  and labels them with its own colour memory fed with the same
//                  measurements, or drives the robot (navigation.segmentation.segmenter:
//                  graph) as the behaviour's SurveySegmenter
//   SurveyScorer   per survey: the row of navigation.csv, the traversable-label pixel
//                  scores against the true classes, regions.csv, the survey figures
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "app/scenario.hpp"
#include "io/media.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/navigation/navigation_behaviour.hpp"
#include "sim/simulator.hpp"

namespace roughscan::app {

// Predicted traversable: a region's belief above this.
inline constexpr double kTraversableBelief = 0.5;

// Traversable-label pixel counts of a set of surveys.
struct PixelScore {
  std::int64_t pixels = 0;
  std::int64_t correct = 0;
  std::int64_t truly_traversable = 0;    // of `pixels`
  std::int64_t traversable_found = 0;    // of those, predicted traversable
  std::int64_t untraversable_found = 0;  // truly untraversable, predicted so
  void Add(const PixelScore& o);
  double Accuracy() const;
  double TraversableRecall() const;
  double UntraversableRecall() const;
  double TraversableShare() const;
};

// The scored ground of a survey: every second mosaic pixel whose flat-earth ground point
// lies ahead within `range_m` and inside the world, predicted traversable (belief >
// kTraversableBelief) against the world's true class there.
PixelScore ScoreTraversablePixels(const core::Mosaic& mosaic, const core::Segmentation& seg,
                                  const std::vector<core::RegionBelief>& beliefs,
                                  const core::Pose2& pose, double range_m, const sim::World& world,
                                  const std::set<core::SurfaceClass>& traversable);

// The surface classes navigation.traversable_classes names.
std::set<core::SurfaceClass> TraversableClasses(const core::NavigationConfig& config);

// Path scores from the true pose (the odometry without a simulator) and the truth-based
// stop rules. Only measured frames (the drives) are scored; each drive's first frame
// starts the distance sum (the step into it is not counted).
class PathScorer : public core::FrameObserver {
 public:
  // The run stops when the robot has been off the traversable classes for this long.
  static constexpr double kOffPathLimitM = 1.5;
  // Turned back: the robot's x fell this far below the largest x reached (the path runs
  // along +x and never turns back).
  static constexpr double kTurnBackMarginM = 0.5;
  // Left the terrain: within this of its side edges (|y| > size_y / 2 - margin) ...
  static constexpr double kSideEdgeMarginM = 0.5;
  // ... or behind this x (the terrain starts at x = 0).
  static constexpr double kStartEdgeXM = 0.3;

  // `simulator` and `world` may be null (hardware, replay: the odometry is scored, every
  // frame counts as on the path); all must outlive the scorer.
  PathScorer(const Scenario& scenario, core::FrameLoop& loop, const core::Platform& platform,
             const sim::Simulator* simulator, const sim::World* world);

  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming& timing) override;
  void OnReset() override { have_previous_ = false; }

  // The path's end for the score: the patch searched lookahead_m ahead would lie beyond
  // the world's far edge (where the survey sees no ground), i.e. within lookahead + half
  // a patch depth of it.
  static double PathEndX(const Scenario& scenario);

  double followed_m() const { return followed_m_; }
  double driven_m() const { return driven_m_; }
  double on_path_fraction() const;
  double cross_track_mean_m() const;
  double cross_track_max_m() const;
  bool reached_end() const { return reached_end_ && !left_path_; }
  bool left_path() const { return left_path_; }
  bool turned_back() const { return turned_back_; }
  double end_x_m() const { return end_x_m_; }
  // The stop rule that ended the run ("" when none did).
  const std::string& stop_rule() const { return stop_rule_; }
  const std::vector<Eigen::Vector2d>& trajectory() const { return trajectory_; }

 private:
  core::FrameLoop& loop_;
  const core::Platform& platform_;
  const sim::Simulator* simulator_;
  const sim::World* world_;
  std::set<core::SurfaceClass> traversable_;
  double end_x_m_;
  double half_size_y_m_;
  bool have_previous_ = false;
  core::Pose2 previous_;
  double followed_m_ = 0.0, driven_m_ = 0.0, off_path_run_m_ = 0.0;
  double max_x_m_ = -std::numeric_limits<double>::infinity();
  bool left_path_ = false, reached_end_ = false, turned_back_ = false;
  std::int64_t drive_frames_ = 0, on_path_frames_ = 0;
  std::vector<double> cross_track_m_;
  std::vector<Eigen::Vector2d> trajectory_;
  std::string stop_rule_;
};

// The OpenCV graph-segmentation baseline (Felzenszwalb-Huttenlocher via cv::ximgproc).
class GraphBaseline : public core::NavigationObserver, public core::SurveySegmenter {
 public:
  // `drives`: the behaviour segments with this baseline (it is its SurveySegmenter);
  // otherwise it segments the behaviour's smoothed mosaics beside the CSC.
  GraphBaseline(const core::NavigationConfig& config, bool drives, const sim::World* world);

  void Segment(const cv::Mat& bgr, core::Segmentation& out) override;
  void OnSurvey(const core::SurveyRecord& record) override;
  void OnGroundMeasured(const core::GroundMeasurement& m) override;

  bool drives() const { return drives_; }
  // The last survey's regions and beliefs.
  const core::Segmentation& segmentation() const { return *last_seg_; }
  const std::vector<core::RegionBelief>& beliefs() const { return *last_beliefs_; }
  const PixelScore& pixels() const { return pixels_; }
  const std::vector<double>& segment_ms() const { return segment_ms_; }
  const std::vector<double>& regions() const { return regions_; }

 private:
  const core::NavigationConfig& config_;
  bool drives_;
  const sim::World* world_;
  std::set<core::SurfaceClass> traversable_;
  std::unique_ptr<io::GraphSegmentation> graph_;  // made at the first Segment()
  core::RegionLabeller labeller_;  // its own colour memory (beside the CSC)
  cv::Mat labels_;
  core::Segmentation seg_;
  std::vector<core::RegionBelief> beliefs_;
  const core::Segmentation* last_seg_ = &seg_;
  const std::vector<core::RegionBelief>* last_beliefs_ = &beliefs_;
  PixelScore pixels_;
  std::vector<double> segment_ms_, regions_;
};

// Everything the figures need from the first survey that led to a drive (or the first
// survey when none did).
struct FigureSurvey {
  bool taken = false;
  bool drove = false;
  std::size_t trajectory_from = 0;  // first trajectory point after the survey
  core::Mosaic mosaic;
  core::Segmentation csc, graph;
  cv::Rect bottom_rect;
  std::vector<cv::Point> patch_polygon;
  core::Pose2 pose;
};

// One row of navigation.csv: what a survey saw and what the navigator decided.
struct SurveyLogRow {
  int survey = 0;
  std::int64_t frame = 0;
  core::Pose2 pose;
  std::string true_class;
  double measured_std_m = std::numeric_limits<double>::quiet_NaN();
  double bottom_traversability = std::numeric_limits<double>::quiet_NaN();
  int regions = 0;
  int memory_entries = 0;
  double best_score = std::numeric_limits<double>::quiet_NaN();
  int qualifying = 0;
  bool drive = false;
  double heading_change_rad = 0.0;
  double patch_score = std::numeric_limits<double>::quiet_NaN();
  double pixel_accuracy = std::numeric_limits<double>::quiet_NaN();
};

// Per survey: navigation.csv, the CSC pixel scores, regions.csv and the survey figures.
class SurveyScorer : public core::NavigationObserver {
 public:
  // `baseline` (may be null) is told about each survey before this scorer; `world` may be
  // null (no truth). All must outlive the scorer.
  SurveyScorer(const core::NavigationConfig& config, const core::NavigationBehaviour& behaviour,
               const PathScorer& path, const GraphBaseline* baseline, const sim::World* world,
               bool figures, std::filesystem::path figures_dir);

  void OnSurvey(const core::SurveyRecord& record) override;

  std::string NavigationCsv() const;
  const std::string& regions_csv() const { return region_log_; }
  const PixelScore& csc_pixels() const { return csc_pixels_; }
  const std::vector<double>& step_ms() const { return step_ms_; }
  const std::vector<double>& csc_ms() const { return csc_ms_; }
  const std::vector<double>& csc_regions() const { return csc_regions_; }
  const FigureSurvey& figure() const { return figure_; }
  cv::Size mosaic_size() const { return mosaic_size_; }

 private:
  void LogRegions(const core::SurveyRecord& record);
  void WriteSurveyFigure(const core::SurveyRecord& record) const;
  void KeepFigure(const core::SurveyRecord& record);

  const core::NavigationConfig& config_;
  const core::NavigationBehaviour& behaviour_;
  const PathScorer& path_;
  const GraphBaseline* baseline_;
  const sim::World* world_;
  std::set<core::SurfaceClass> traversable_;
  bool figures_;
  std::filesystem::path figures_dir_;
  std::vector<SurveyLogRow> rows_;
  std::string region_log_;
  PixelScore csc_pixels_;
  std::vector<double> step_ms_, csc_ms_, csc_regions_;
  FigureSurvey figure_;
  cv::Size mosaic_size_;
};

// The paper's Fig. 5 and the top view: navigation_mosaic.png, navigation_segmentation.png,
// navigation_topview.png in `dir`.
void WriteNavigationFigures(const std::filesystem::path& dir, const FigureSurvey& fig,
                            const std::vector<Eigen::Vector2d>& trajectory,
                            const core::TraversabilityMap& map, const sim::World* world);

}  // namespace roughscan::app
