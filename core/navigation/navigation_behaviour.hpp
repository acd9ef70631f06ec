// The navigation behaviour of paper §4 (docs/navigation.md) as one state machine written
// against core interfaces only: the frames come from a core::FrameLoop (over a
// core::SensorHead), the motion goes to a core::Platform, and the pose is the platform's
// odometry (dead reckoning from the commanded velocities when it has none). It uses no
// ground truth, so the same behaviour runs on the simulator, on the robot and on a
// recording; scoring against the truth (and the truth-based stop rules: the path's end,
// turning back, leaving the path or the terrain) are observers of the loop that may call
// FrameLoop::Stop().
//
// Phases, in order (each a member function):
//   first drive  measure the ground in front over kFirstDriveFraction of a drive
//   survey       laser off; the pan/tilt survey (its frames go through the loop): plain
//                (survey.pans_deg), or wide (survey.wide_pans_deg) after a decision that
//                turned by at least survey.wide_after_turn_deg, and once more wide at the
//                same pose when a plain one found no patch (survey.wide_after_no_patch)
//   decide       mosaic -> SNN -> segment -> label -> map -> Navigator::Decide
//   turn         turn in place by the decision's heading change (frames captured, not
//                measured)
//   drive        a new differencing chain; drive the decision's distance (at most
//                bend_drive_distance_m after a turn of wide_after_turn_deg) measuring every
//                frame; each full running average at the headline scale labels the ground
//                under the stripe (map cell + colour memory: the closed loop)
// then survey again. With navigation.follow.enabled the turn and the straight drive give
// way to the centre-line follower (path_follower.hpp): after each survey the traversable
// region's centre line is traced on the map and every drive frame steers by pure pursuit
// on it (re-traced each frame), until follow.max_drive_m, or the line reaches less than
// follow.survey_reach_m (survey again), or there is none (the drive stops: kNoPathAhead).
// The survey's pans follow the line: an extra view at follow.side_pan_deg toward a bend
// whose traced end turns by more than follow.bend_bearing_deg, and a wide survey at once
// when a survey leaves no centre line (before any rotation). Only when no line and no patch
// is found does the robot rotate (the Navigator's search).
// Stop rules of the behaviour itself:
//   max_surveys        navigation.max_surveys surveys done (the last one's decision acted on)
//   max_distance       navigation.max_distance_m driven by odometry
//   frame_budget       the loop's frame budget is spent
//   stream_ended       the head has no more frames, or an observer stopped the loop
//   no_traversable_ahead  (navigation.follow) no centre line ahead and no patch found in
//                      follow.max_search_rotations rotations in a row
//   stripe_lost        the stripe cannot be seen (navigation.degradation) and the robot has
//                      nothing to fall back on: no measured colour in its memory, or
//                      max_blind_rotations rotations in a row without a drive
// and a drive ends early after navigation.stop_after_rough_frames consecutive rough
// measurements (rough ground ahead: survey again).
//
// Graceful degradation: a drive frame sees the stripe when it measured and at least
// degradation.min_stripe_fraction of its rows hold a stripe point. After
// degradation.lost_after_frames drive frames in a row without it the stripe is lost: the
// observers are told once (OnStripeLost), frames that do not see the stripe teach the map
// and memory nothing, surveys label by the colour memory alone (no measured patch), and
// drives go at degradation.speed_fraction of the speed. A frame that sees the stripe again
// ends the loss (no second warning).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/base/choice.hpp"
#include "core/base/sensor_head.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/processing_config.hpp"
#include "core/navigation/ground_roughness.hpp"
#include "core/navigation/navigation_config.hpp"
#include "core/navigation/navigator.hpp"
#include "core/navigation/path_follower.hpp"
#include "core/navigation/region_labeller.hpp"
#include "core/navigation/traversability_map.hpp"
#include "core/survey/csc_segmenter.hpp"
#include "core/survey/mosaic.hpp"
#include "core/survey/survey.hpp"

namespace roughscan::core {

// The robot first measures the ground in front over this fraction of drive_distance_m, so
// that the first survey's measured patch has a roughness.
inline constexpr double kFirstDriveFraction = 0.5;
// The measured patch of a survey (the bottom rectangle of paper §4.1): ground on the
// robot's centre line from kMeasuredPatchBehindM behind the stripe to kMeasuredPatchAheadM
// ahead of it, kMeasuredPatchHalfWidthM either side (0.2 m wide, about the stripe's extent).
inline constexpr double kMeasuredPatchBehindM = 0.10;
inline constexpr double kMeasuredPatchAheadM = 0.05;
inline constexpr double kMeasuredPatchHalfWidthM = 0.10;
// A measurement while driving labels the map cells within this of the stripe's centre,
// along the stripe (about its lateral extent on the ground for the default head).
inline constexpr double kMeasuredStripeHalfWidthM = 0.10;

// Why the behaviour stopped (report key navigation.stop).
enum class NavigationStop {
  kRunning,
  kMaxSurveys,
  kMaxDistance,
  kFrameBudget,
  kStreamEnded,
  kStripeLost,
  kNoTraversableAhead
};
inline constexpr ChoiceTable<NavigationStop, 7> kNavigationStopNames{
    {{NavigationStop::kRunning, "running"},
     {NavigationStop::kMaxSurveys, "max_surveys"},
     {NavigationStop::kMaxDistance, "max_distance"},
     {NavigationStop::kFrameBudget, "frame_budget"},
     {NavigationStop::kStreamEnded, "stream_ended"},
     {NavigationStop::kStripeLost, "stripe_lost"},
     {NavigationStop::kNoTraversableAhead, "no_traversable_ahead"}}};
constexpr const auto& ChoiceNames(NavigationStop) { return kNavigationStopNames; }

// Why a drive ended.
// Why a drive ended (kNoPathAhead, kSurveyAhead: the centre-line follower, navigation.follow).
enum class DriveEnd { kDistance, kRoughAhead, kStopped, kNoPathAhead, kSurveyAhead };

// Segments a smoothed survey mosaic into regions. The core's is the CSC; the app adds the
// OpenCV graph baseline through this interface (navigation.segmentation.segmenter: graph).
class SurveySegmenter {
 public:
  virtual ~SurveySegmenter() = default;
  virtual void Segment(const cv::Mat& bgr, Segmentation& out) = 0;
};

// Robot-frame x where the first laser plane meets the ground on the robot's centre line.
// Throws std::invalid_argument when the plane never meets it (a plane containing the line).
double LaserAheadM(const Calibration& calibration);

// The measured patch in mosaic pixels (the box of the projected patch corners).
cv::Rect MeasuredPatchRect(const Mosaic& mosaic, double laser_ahead_m);

// Config -> component options, in one place (degrees become radians here).
SurveyOptions SurveyOptionsFrom(const NavigationSurveyConfig& config);
SnnOptions SnnOptionsFrom(const NavigationSegmentationConfig& config);
CscOptions CscOptionsFrom(const NavigationSegmentationConfig& config);
RegionLabellerOptions RegionLabellerOptionsFrom(const NavigationConfig& config);
TraversabilityMapOptions TraversabilityMapOptionsFrom(const NavigationConfig& config);

// One survey's processing after the views are taken: mosaic -> SNN -> segment -> label
// -> map. The behaviour runs it after each survey; bench/survey_benchmark times it.
class SurveyProcessor {
 public:
  // `segmenter`: the regions' source (null: the CSC of `config.segmentation`); must
  // outlive the processor.
  SurveyProcessor(const NavigationConfig& config, const Calibration& calibration,
                  SurveySegmenter* segmenter = nullptr);
  ~SurveyProcessor();
  SurveyProcessor(const SurveyProcessor&) = delete;
  SurveyProcessor& operator=(const SurveyProcessor&) = delete;

  // Processes the views taken at `pose`; `measured_std_m` is the roughness of the ground
  // just measured (NaN: none, e.g. after a rotation). Labels with `labeller` (which learns
  // the measured colour) and writes the beliefs into `map`.
  void Process(const std::vector<SurveyView>& views, const Pose2& pose, double measured_std_m,
               RegionLabeller& labeller, TraversabilityMap& map);

  const Mosaic& mosaic() const { return mosaic_; }
  const cv::Mat& smooth() const { return smooth_; }  // the SNN-smoothed mosaic
  const Segmentation& segmentation() const { return segmentation_; }
  const std::vector<RegionBelief>& beliefs() const { return beliefs_; }
  const cv::Rect& measured_rect() const { return measured_rect_; }
  double laser_ahead_m() const { return laser_ahead_m_; }
  double segment_ms() const { return segment_ms_; }  // wall time of the last Segment

 private:
  class CscSurveySegmenter;
  MosaicBuilder mosaic_builder_;
  SnnOptions snn_;
  std::unique_ptr<SurveySegmenter> own_segmenter_;
  SurveySegmenter* segmenter_;
  Labelling labelling_;
  double unknown_traversability_;
  double laser_ahead_m_;
  Mosaic mosaic_;
  cv::Mat smooth_;
  Segmentation segmentation_;
  std::vector<RegionBelief> beliefs_;
  cv::Rect measured_rect_;
  double segment_ms_ = 0.0;
};

// What one survey saw and decided, told to the observers before the robot acts. The
// references are valid only during the call.
struct SurveyRecord {
  int survey = 0;             // 1 for the first
  std::int64_t frame = 0;     // frames the loop had captured when the survey ended
  Pose2 pose;                 // odometry at the survey
  double measured_std_m = 0;  // roughness of the measured patch (NaN: not measured)
  const SurveyProcessor& processed;
  const NavigationDecision& decision;
  double step_ms = 0.0;  // wall time of processing + decision (rendering excluded)
};

// A full running average measured while driving (closed loop): the ground under the stripe.
struct GroundMeasurement {
  Pose2 pose;                     // odometry at the frame
  Eigen::Vector2d stripe_world;   // the stripe's centre on the ground
  double std_m = 0.0;             // roughness at the headline scale
  bool has_colour = false;        // the map knew the colour there (the memory learnt it)
  cv::Vec3d colour_bgr{0, 0, 0};  // that colour
};

// The stripe was lost (navigation.degradation), told once per run.
struct StripeLoss {
  std::int64_t frame = 0;           // frames the loop had captured when it was declared
  Pose2 pose;                       // odometry then
  int frames_without_stripe = 0;    // drive frames in a row that did not see it
  double last_stripe_fraction = 0;  // of the last of them
  bool has_fallback = false;        // the colour memory holds measured colours
};

// Told what the behaviour does beyond frames (those go to the loop's observers).
class NavigationObserver {
 public:
  virtual ~NavigationObserver() = default;
  virtual void OnSurvey(const SurveyRecord& /*record*/) {}
  virtual void OnGroundMeasured(const GroundMeasurement& /*measurement*/) {}
  virtual void OnStripeLost(const StripeLoss& /*loss*/) {}
};

// Fraction of a frame's rows (over all stripes) that hold a stripe point (finite height).
double StripeFraction(const FrameResult& result);

// Counts of a run.
struct NavigationTally {
  int surveys = 0;
  int drives = 0;
  int rotations = 0;
  int wide_surveys = 0;              // of `surveys`: taken with navigation.survey.wide_pans_deg
  double odometry_distance_m = 0.0;  // driven, by odometry
  NavigationStop stop = NavigationStop::kRunning;
  std::string stop_reason;        // why, in words, for stripe_lost
  bool stripe_lost = false;       // the stripe was lost at some point of the run
  int blind_frames = 0;           // drive frames that did not see the stripe
  int blind_drives = 0;           // drives made while it was lost
  double blind_distance_m = 0.0;  // driven (odometry) while it was lost
  int follow_drives = 0;          // of `drives`: steered along the traced centre line
  int side_surveys = 0;           // of `surveys`: with a view toward a bend
  int no_path_stops = 0;          // drives stopped because the centre line ran out
};

// The area the traversability map covers, world (odometry) frame.
struct MapArea {
  double x_min_m = 0.0, y_min_m = 0.0, x_max_m = 0.0, y_max_m = 0.0;
};

class NavigationBehaviour {
 public:
  // `loop` measures with a pipeline built from `processing` (its scales and running
  // average length pick the headline scale and say when an average is full);
  // `calibration` is the pipeline's; `frame_rate_hz` the camera's (@pre > 0). `segmenter`
  // (may be null) is required for navigation.segmentation.segmenter: graph. All must
  // outlive the behaviour. Throws std::invalid_argument naming a bad argument.
  NavigationBehaviour(const NavigationConfig& config, const ProcessingConfig& processing,
                      const Calibration& calibration, double frame_rate_hz, const MapArea& area,
                      FrameLoop& loop, Platform& platform, SurveySegmenter* segmenter = nullptr);
  ~NavigationBehaviour();
  NavigationBehaviour(const NavigationBehaviour&) = delete;
  NavigationBehaviour& operator=(const NavigationBehaviour&) = delete;

  // Observers are told in the order they were added; they must outlive Run().
  void AddObserver(NavigationObserver& observer);

  // Runs the phases until a stop rule holds; returns it. The platform is left stopped.
  NavigationStop Run();

  const NavigationTally& tally() const { return tally_; }
  const TraversabilityMap& map() const { return map_; }
  const RegionLabeller& labeller() const { return labeller_; }
  const Navigator& navigator() const { return navigator_; }
  const SurveyProcessor& processor() const { return processor_; }
  // The pose the behaviour steers by: odometry, else dead reckoning.
  Pose2 Pose() const;

 private:
  class LoopHead;
  // Phases.
  // `follow`: steer by pure pursuit on the traced centre line (else straight).
  double Drive(double distance_m, DriveEnd& end, bool follow = false);
  // navigation.follow: the pursuit command of this frame (false: the drive ends, `end` why).
  bool FollowCommand(double speed_m_s, double driven_m, DriveEnd& end);
  // navigation.follow: the survey whose pans look where the traced line goes.
  Survey& FollowSurvey();
  // navigation.follow: acts on a decision; returns the ground just measured (NaN: none).
  double FollowAct(const NavigationDecision& decision, const Pose2& pose, DriveEnd& end);
  void Turn(double angle_rad);
  bool SurveyAndDecide(double measured_std_m, NavigationDecision& decision);
  // The distance to drive for a decision (shorter on a bend: bend_drive_distance_m).
  double DriveDistance(const NavigationDecision& decision) const;
  // One survey (plain or wide) and its decision; false when the loop ended mid-survey.
  bool SurveyOnce(Survey& survey, double measured_std_m, NavigationDecision& decision);
  // The closed loop on one measured frame; updates the rough-run count.
  void Learn(const FrameResult& result, int& rough_run, double& last_std_m);
  // Velocity command (remembered for dead reckoning); throws when the platform refuses.
  void Command(double forward_m_s, double turn_rad_s);
  void AdvanceDeadReckoning();
  // The stop rule of an ended loop.
  NavigationStop LoopStop() const;
  // Degradation: counts a drive frame that did (not) see the stripe; declares the loss
  // (and stops when there is nothing to fall back on). Returns whether it saw it.
  bool ObserveStripe(const FrameResult& result);
  void DeclareStripeLost(double last_fraction);
  // After a decision while the stripe is lost: stops after max_blind_rotations rotations.
  void CountBlindDecision(bool drive);

  NavigationConfig config_;
  std::size_t headline_ = 0;
  int running_average_frames_;
  // The drive's frames at the headline scale, outlier frames left out (ground_roughness.hpp).
  RobustFrameAverage ground_;
  double frame_rate_hz_;
  FrameLoop& loop_;
  Platform& platform_;
  std::unique_ptr<LoopHead> loop_head_;
  Survey survey_;
  Survey wide_survey_;                 // navigation.survey.wide_pans_deg
  Survey left_survey_, right_survey_;  // pans 0 and +/- follow.side_pan_deg
  PathFollowerOptions follow_;
  SurveyProcessor processor_;
  RegionLabeller labeller_;
  TraversabilityMap map_;
  Navigator navigator_;
  std::vector<NavigationObserver*> observers_;
  std::vector<SurveyView> views_;
  NavigationTally tally_;
  double travel_heading_rad_ = Navigator::kNoTravelHeading;  // of the last drive
  double previous_rotation_rad_ = 0.0;           // the last decision's turn when it was a rotation
  double forward_m_s_ = 0.0, turn_rad_s_ = 0.0;  // as commanded
  Pose2 dead_reckoned_;
  int blind_run_ = 0;  // drive frames in a row without the stripe
  bool stripe_lost_ = false;
  bool loss_told_ = false;
  int blind_rotations_ = 0;     // rotations in a row while the stripe is lost
  double last_turn_rad_ = 0.0;  // heading change of the last decision that drove
  int search_rotations_ = 0;    // rotations in a row (navigation.follow)
};

}  // namespace roughscan::core
