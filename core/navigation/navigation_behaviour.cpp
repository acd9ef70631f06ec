#include "core/navigation/navigation_behaviour.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/base/math.hpp"
#include "core/survey/snn_filter.hpp"

namespace roughscan::core {

namespace {

using core::kNaN;  // core/base/math.hpp
// Turn step counts are ceil(angle / step); this much below an integer still rounds down
// (an angle that is a whole number of steps up to rounding takes that many frames).
constexpr double kStepCountSlack = 1e-9;
// Below this |n_r.x| the first laser plane is parallel to the robot's centre line.
constexpr double kMinPlaneAlong = 1e-9;
// A follower's drive may take this many times the frames of a straight one (it slows on
// bends).
constexpr int kFollowFrameFactor = 3;
// A follower's drive goes at least this far before a short line ends it for a survey.
constexpr double kFollowMinDriveM = 0.3;

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

double LaserAheadM(const Calibration& c) {
  // With the plane n_c . X_c = d in camera coordinates and X_c = R^T (X_r - t):
  // n_r . X_r = d + n_r . t with n_r = R n_c; on the line y = z = 0, x = (d + n_r . t) / n_r.x.
  if (c.lasers.empty()) throw std::invalid_argument("navigation: the calibration has no laser");
  const Eigen::Vector3d n = c.robot_from_camera.linear() * c.lasers[0].normal_camera;
  const double d = c.lasers[0].offset_m + n.dot(c.robot_from_camera.translation());
  if (std::abs(n.x()) <= kMinPlaneAlong)
    throw std::invalid_argument(
        "navigation: the first laser plane never meets the ground ahead on the robot's centre "
        "line (plane normal x " +
        std::to_string(n.x()) + ")");
  return d / n.x();
}

cv::Rect MeasuredPatchRect(const Mosaic& mosaic, double laser_ahead_m) {
  cv::Point2d a, b;
  mosaic.PixelOf({laser_ahead_m - kMeasuredPatchBehindM, kMeasuredPatchHalfWidthM, 0}, a);
  mosaic.PixelOf({laser_ahead_m + kMeasuredPatchAheadM, -kMeasuredPatchHalfWidthM, 0}, b);
  return cv::Rect(cv::Point(cvRound(std::min(a.x, b.x)), cvRound(std::min(a.y, b.y))),
                  cv::Point(cvRound(std::max(a.x, b.x)), cvRound(std::max(a.y, b.y))));
}

SurveyOptions SurveyOptionsFrom(const NavigationSurveyConfig& c) {
  SurveyOptions o;
  o.tilt_step_rad = c.tilt_step_deg * kDegToRad;
  o.pans_rad.clear();
  for (double p : c.pans_deg) o.pans_rad.push_back(p * kDegToRad);
  o.settle_frames = c.settle_frames;
  return o;
}

namespace {

// The wide survey: the plain one's tilts and settling at wide_pans_deg.
SurveyOptions WideSurveyOptionsFrom(const NavigationSurveyConfig& c) {
  SurveyOptions o = SurveyOptionsFrom(c);
  o.pans_rad.clear();
  for (double p : c.wide_pans_deg) o.pans_rad.push_back(p * kDegToRad);
  return o;
}

// A survey toward a bend: the plain one's tilts at pans 0 and `side` follow.side_pan_deg.
SurveyOptions SideSurveyOptionsFrom(const NavigationConfig& c, double side) {
  SurveyOptions o = SurveyOptionsFrom(c.survey);
  o.pans_rad = {0.0, side * c.follow.side_pan_deg * kDegToRad};
  if (side < 0) std::swap(o.pans_rad[0], o.pans_rad[1]);
  return o;
}

// The follower's options: the robot's width, the map's traversable level and the turn rate.
PathFollowerOptions PathFollowerOptionsFrom(const NavigationConfig& c) {
  PathFollowerOptions o;
  o.max_length_m = c.follow.trace_length_m;
  o.min_width_m = c.robot_width_m;
  o.min_turn_radius_m = c.follow.min_turn_radius_m;
  o.lookahead_min_m = c.follow.lookahead_min_m;
  o.lookahead_max_m = c.follow.lookahead_max_m;
  o.max_turn_rate_rad_s = c.turn_rate_deg_s * kDegToRad;
  o.Validate();
  return o;
}

}  // namespace

SnnOptions SnnOptionsFrom(const NavigationSegmentationConfig& c) {
  SnnOptions o;
  o.radius_px = c.snn_radius_px;
  o.iterations = c.snn_iterations;
  o.variant = c.snn_variant;
  return o;
}

CscOptions CscOptionsFrom(const NavigationSegmentationConfig& c) {
  CscOptions o;
  o.value_rel_tol = c.value_rel_tol;
  o.hue_tol = c.hue_tol;
  o.saturation_tol = c.saturation_tol;
  o.min_region_px = c.min_region_px;
  return o;
}

RegionLabellerOptions RegionLabellerOptionsFrom(const NavigationConfig& c) {
  RegionLabellerOptions o;
  o.roughness_threshold_m = c.roughness_threshold_m;
  o.colour_sigma = c.colour_sigma;
  o.min_belief_similarity = c.min_belief_similarity;
  o.unknown_traversability = c.unknown_traversability;
  return o;
}

TraversabilityMapOptions TraversabilityMapOptionsFrom(const NavigationConfig& c) {
  return {.resolution_m = c.map_resolution_m,
          .range_m = c.map_range_m,
          .free_threshold = c.free_threshold,
          .occupied_threshold = c.occupied_threshold};
}

// ---------------------------------------------------------------------------------------
// SurveyProcessor

class SurveyProcessor::CscSurveySegmenter : public SurveySegmenter {
 public:
  explicit CscSurveySegmenter(const CscOptions& options) : csc_(options) {}
  void Segment(const cv::Mat& bgr, Segmentation& out) override { csc_.Segment(bgr, out); }

 private:
  CscSegmenter csc_;
};

SurveyProcessor::SurveyProcessor(const NavigationConfig& config, const Calibration& calibration,
                                 SurveySegmenter* segmenter)
    : mosaic_builder_(calibration, {.focal_px = config.survey.mosaic_focal_px}),
      snn_(SnnOptionsFrom(config.segmentation)),
      segmenter_(segmenter),
      labelling_(config.labelling),
      unknown_traversability_(config.unknown_traversability),
      laser_ahead_m_(LaserAheadM(calibration)) {
  if (!segmenter_) {
    own_segmenter_ = std::make_unique<CscSurveySegmenter>(CscOptionsFrom(config.segmentation));
    segmenter_ = own_segmenter_.get();
  }
}

SurveyProcessor::~SurveyProcessor() = default;

void SurveyProcessor::Process(const std::vector<SurveyView>& views, const Pose2& pose,
                              double measured_std_m, RegionLabeller& labeller,
                              TraversabilityMap& map) {
  // Mosaic, smoothing, regions.
  mosaic_builder_.Build(views, mosaic_);
  SnnFilter(mosaic_.bgr, smooth_, snn_);
  const auto segment_start = std::chrono::steady_clock::now();
  segmenter_->Segment(smooth_, segmentation_);
  segment_ms_ = MsSince(segment_start);
  // Labels from the measured patch and the colour memory, then the map.
  measured_rect_ = MeasuredPatchRect(mosaic_, laser_ahead_m_);
  // Colour only: the ground under the robot is taken as traversable (roughness 0).
  const double std_m = labelling_ == Labelling::kColour ? 0.0 : measured_std_m;
  beliefs_ = labeller.Label(segmentation_, measured_rect_, std_m, SurfaceClass::kUnknown);
  // Roughness only: no colour generalises; every region but the measured one is unknown.
  if (labelling_ == Labelling::kRoughness)
    for (RegionBelief& b : beliefs_)
      if (!b.measured) b = RegionBelief{.traversability = unknown_traversability_};
  map.IntegrateSurvey(mosaic_, segmentation_, beliefs_, pose);
}

// ---------------------------------------------------------------------------------------
// NavigationBehaviour

// The survey's head: pan/tilt and laser go to the loop's head, frames through the loop, so
// that survey frames count against the frame budget and reach the loop's observers.
class NavigationBehaviour::LoopHead : public SensorHead {
 public:
  explicit LoopHead(FrameLoop& loop) : loop_(loop) {}
  bool Capture(Frame& frame) override {
    if (!loop_.Capture()) return false;
    frame = loop_.frame();
    return true;
  }
  Status SetLaser(bool on) override { return loop_.head().SetLaser(on); }
  Status SetPanTilt(double pan_rad, double tilt_rad) override {
    return loop_.head().SetPanTilt(pan_rad, tilt_rad);
  }
  const Calibration& calibration() const override { return loop_.head().calibration(); }

 private:
  FrameLoop& loop_;
};

namespace {

// Index of the scale nearest `scale_m` (the first of equals).
std::size_t NearestScale(const std::vector<double>& scales_m, double scale_m) {
  std::size_t best = 0;
  for (std::size_t k = 0; k < scales_m.size(); ++k)
    if (std::abs(scales_m[k] - scale_m) < std::abs(scales_m[best] - scale_m)) best = k;
  return best;
}

}  // namespace

NavigationBehaviour::NavigationBehaviour(const NavigationConfig& config,
                                         const ProcessingConfig& processing,
                                         const Calibration& calibration, double frame_rate_hz,
                                         const MapArea& area, FrameLoop& loop, Platform& platform,
                                         SurveySegmenter* segmenter)
    : config_(config),
      headline_(NearestScale(processing.scales_m, config.headline_scale_m)),
      running_average_frames_(processing.running_average_frames),
      ground_(processing.running_average_frames),
      frame_rate_hz_(frame_rate_hz),
      loop_(loop),
      platform_(platform),
      loop_head_(std::make_unique<LoopHead>(loop)),
      survey_(*loop_head_, SurveyOptionsFrom(config.survey)),
      wide_survey_(*loop_head_, WideSurveyOptionsFrom(config.survey)),
      left_survey_(*loop_head_, SideSurveyOptionsFrom(config, 1.0)),
      right_survey_(*loop_head_, SideSurveyOptionsFrom(config, -1.0)),
      follow_(PathFollowerOptionsFrom(config)),
      processor_(config, calibration, segmenter),
      labeller_(RegionLabellerOptionsFrom(config)),
      map_(area.x_min_m, area.y_min_m, area.x_max_m, area.y_max_m,
           TraversabilityMapOptionsFrom(config)),
      navigator_(NavigatorOptions::FromConfig(config)) {
  if (!(frame_rate_hz > 0))
    throw std::invalid_argument("NavigationBehaviour: frame_rate_hz must be > 0, got " +
                                std::to_string(frame_rate_hz));
  if (config.segmentation.segmenter == Segmenter::kGraph && !segmenter)
    throw std::invalid_argument(
        "navigation.segmentation.segmenter 'graph' needs the OpenCV baseline, which only the "
        "roughscan app provides");
  if (processing.scales_m.empty())
    throw std::invalid_argument("NavigationBehaviour: processing.scales_m is empty");
  dead_reckoned_ = platform_.Odometry().value_or(Pose2{});
}

NavigationBehaviour::~NavigationBehaviour() = default;

void NavigationBehaviour::AddObserver(NavigationObserver& observer) {
  observers_.push_back(&observer);
}

Pose2 NavigationBehaviour::Pose() const { return platform_.Odometry().value_or(dead_reckoned_); }

void NavigationBehaviour::Command(double forward_m_s, double turn_rad_s) {
  if (Status s = platform_.SetVelocity(forward_m_s, turn_rad_s); !s.ok)
    throw std::runtime_error("navigation: the platform refused a velocity command: " + s.message);
  forward_m_s_ = forward_m_s;
  turn_rad_s_ = turn_rad_s;
}

void NavigationBehaviour::AdvanceDeadReckoning() {
  // One frame of the commanded motion: the heading turns at the mid-point (exact for arcs
  // to first order in the step).
  const double dt = 1.0 / frame_rate_hz_;
  const double mid = dead_reckoned_.heading_rad + 0.5 * turn_rad_s_ * dt;
  dead_reckoned_.x_m += forward_m_s_ * dt * std::cos(mid);
  dead_reckoned_.y_m += forward_m_s_ * dt * std::sin(mid);
  dead_reckoned_.heading_rad += turn_rad_s_ * dt;
}

NavigationStop NavigationBehaviour::LoopStop() const {
  return loop_.frames() >= loop_.max_frames() ? NavigationStop::kFrameBudget
                                              : NavigationStop::kStreamEnded;
}

NavigationStop NavigationBehaviour::Run() {
  // Measure the ground in front first, then the loop: survey, decide, act.
  DriveEnd end = DriveEnd::kDistance;
  double measured_std = Drive(config_.drive_distance_m * kFirstDriveFraction, end);
  travel_heading_rad_ = Pose().heading_rad;
  while (tally_.stop == NavigationStop::kRunning) {
    if (loop_.ended()) {
      tally_.stop = LoopStop();
      break;
    }
    if (tally_.surveys >= config_.max_surveys) {
      tally_.stop = NavigationStop::kMaxSurveys;
      break;
    }
    NavigationDecision decision;
    if (!SurveyAndDecide(measured_std, decision)) continue;  // the loop ended mid-survey
    const Pose2 pose = Pose();
    if (config_.follow.enabled) {
      measured_std = FollowAct(decision, pose, end);
      continue;
    }
    // Act: turn toward the patch and drive, or rotate toward the promising side.
    Turn(decision.heading_change_rad);
    const bool drive = decision.kind == NavigationDecision::Kind::kDrive;
    previous_rotation_rad_ = drive ? 0.0 : decision.heading_change_rad;
    CountBlindDecision(drive);
    last_turn_rad_ = decision.heading_change_rad;
    if (tally_.stop != NavigationStop::kRunning) break;
    if (drive) {
      travel_heading_rad_ = pose.heading_rad + decision.heading_change_rad;
      ++tally_.drives;
      tally_.blind_drives += stripe_lost_;
      measured_std = Drive(DriveDistance(decision), end);
    } else {
      ++tally_.rotations;
      measured_std = kNaN;  // the ground in front has not been measured
    }
  }
  Command(0.0, 0.0);
  return tally_.stop;
}

double NavigationBehaviour::DriveDistance(const NavigationDecision& decision) const {
  // A sharp turn means a bend: a shorter drive so that the chord stays on the path.
  const double turn_rad = config_.survey.wide_after_turn_deg * kDegToRad;
  if (config_.bend_drive_distance_m > 0 && turn_rad > 0 &&
      std::abs(decision.heading_change_rad) >= turn_rad)
    return std::min(decision.distance_m, config_.bend_drive_distance_m);
  return decision.distance_m;
}

bool NavigationBehaviour::SurveyAndDecide(double measured_std_m, NavigationDecision& decision) {
  // Plain, or wide after a turn of at least wide_after_turn_deg (on a bend the path is
  // likely to go on bending out of the plain view).
  const NavigationSurveyConfig& c = config_.survey;
  if (config_.follow.enabled) {
    // Look where the traced line goes; no line after it: look wide at once.
    Survey& first = FollowSurvey();
    if (!SurveyOnce(first, measured_std_m, decision)) return false;
    const CentreLine line = TraceCentreLine(map_, Pose(), follow_);
    if (&first != &wide_survey_ && line.reach_m < follow_.lookahead_min_m &&
        tally_.surveys < config_.max_surveys)
      return SurveyOnce(wide_survey_, measured_std_m, decision);
    return true;
  }
  const bool wide_first =
      c.wide_after_turn_deg > 0 && std::abs(last_turn_rad_) >= c.wide_after_turn_deg * kDegToRad;
  if (!SurveyOnce(wide_first ? wide_survey_ : survey_, measured_std_m, decision)) return false;
  // No patch in the plain view: look wider from the same pose before rotating.
  if (!wide_first && c.wide_after_no_patch && decision.kind != NavigationDecision::Kind::kDrive &&
      tally_.surveys < config_.max_surveys)
    return SurveyOnce(wide_survey_, measured_std_m, decision);
  return true;
}

bool NavigationBehaviour::SurveyOnce(Survey& survey, double measured_std_m,
                                     NavigationDecision& decision) {
  // The survey (laser off, pan/tilt steps; its frames go through the loop).
  Command(0.0, 0.0);
  if (Status s = survey.Run(views_); !s.ok) {
    if (loop_.ended()) return false;
    throw std::runtime_error("survey: " + s.message);
  }
  ++tally_.surveys;
  tally_.wide_surveys += &survey == &wide_survey_;
  tally_.side_surveys += &survey == &left_survey_ || &survey == &right_survey_;
  // Mosaic -> SNN -> segment -> label -> map -> decision.
  const Pose2 pose = Pose();
  const auto step_start = std::chrono::steady_clock::now();
  processor_.Process(views_, pose, measured_std_m, labeller_, map_);
  decision = navigator_.Decide(map_, pose, previous_rotation_rad_, travel_heading_rad_);
  const double step_ms = MsSince(step_start);
  const SurveyRecord record{.survey = tally_.surveys,
                            .frame = loop_.frames(),
                            .pose = pose,
                            .measured_std_m = measured_std_m,
                            .processed = processor_,
                            .decision = decision,
                            .step_ms = step_ms};
  for (NavigationObserver* o : observers_) o->OnSurvey(record);
  return true;
}

void NavigationBehaviour::Turn(double angle_rad) {
  // In place at turn_rate_deg_s: n whole frames, the rate adjusted so that n frames turn
  // exactly `angle_rad`.
  const double step_rad = config_.turn_rate_deg_s * kDegToRad / frame_rate_hz_;
  const int n = static_cast<int>(std::ceil(std::abs(angle_rad) / step_rad - kStepCountSlack));
  if (n <= 0) return;
  Command(0.0, angle_rad * frame_rate_hz_ / n);
  for (int i = 0; i < n; ++i) {
    if (!loop_.Capture()) break;
    AdvanceDeadReckoning();
  }
  Command(0.0, 0.0);
}

double NavigationBehaviour::Drive(double distance_m, DriveEnd& end, bool follow) {
  // A new differencing chain at forward_speed_m_s (a fraction of it while the stripe is
  // lost) for the frames the distance takes; the follower steers every frame and may slow
  // down on a bend, so its drive ends on the distance driven (at most kFollowFrameFactor
  // times the frames of a straight drive).
  const double speed_m_s =
      config_.forward_speed_m_s * (stripe_lost_ ? config_.degradation.speed_fraction : 1.0);
  Command(speed_m_s, 0.0);
  loop_.ResetChain();
  ground_.Reset();
  int n = std::max(1, static_cast<int>(std::lround(distance_m / speed_m_s * frame_rate_hz_)));
  if (follow) n *= kFollowFrameFactor;
  int rough_run = 0;
  double last_std = kNaN, driven_m = 0.0;
  Pose2 previous = Pose();
  end = DriveEnd::kDistance;
  for (int i = 0; i < n; ++i) {
    if (follow && (driven_m >= distance_m || !FollowCommand(speed_m_s, driven_m, end))) break;
    const FrameResult* result = loop_.Measure();
    if (!result) {
      end = DriveEnd::kStopped;
      break;
    }
    AdvanceDeadReckoning();
    // Odometry distance.
    const Pose2 pose = Pose();
    const double step_m = std::hypot(pose.x_m - previous.x_m, pose.y_m - previous.y_m);
    tally_.odometry_distance_m += step_m;
    driven_m += step_m;
    if (stripe_lost_) tally_.blind_distance_m += step_m;
    previous = pose;
    // Closed loop: a full running average labels the ground under the stripe; frames that
    // do not see the stripe teach nothing (and may declare it lost).
    const bool seen = ObserveStripe(*result);
    if (tally_.stop != NavigationStop::kRunning) {
      end = DriveEnd::kStopped;
      break;
    }
    if (seen) Learn(*result, rough_run, last_std);
    // Stop rules: the loop ended (an observer, the budget), the distance limit, rough
    // ground ahead.
    if (loop_.ended()) {
      end = DriveEnd::kStopped;
      break;
    }
    if (tally_.odometry_distance_m >= config_.max_distance_m) {
      tally_.stop = NavigationStop::kMaxDistance;
      end = DriveEnd::kStopped;
      break;
    }
    if (config_.stop_after_rough_frames > 0 && rough_run >= config_.stop_after_rough_frames) {
      end = DriveEnd::kRoughAhead;
      break;
    }
  }
  Command(0.0, 0.0);
  // While the stripe is lost the ground in front counts as not measured.
  return stripe_lost_ ? kNaN : last_std;
}

double StripeFraction(const FrameResult& result) {
  std::size_t rows = 0, points = 0;
  for (const Profile& p : result.profiles) {
    rows += p.height_m.size();
    for (double h : p.height_m) points += std::isfinite(h);
  }
  return rows ? static_cast<double>(points) / rows : 0.0;
}

bool NavigationBehaviour::ObserveStripe(const FrameResult& result) {
  const NavigationDegradationConfig& d = config_.degradation;
  // The first frame of a chain cannot see a stripe (nothing to difference against).
  if (result.first_of_chain) return false;
  const double fraction = StripeFraction(result);
  if (result.has_measurement && fraction >= d.min_stripe_fraction) {
    blind_run_ = 0;
    stripe_lost_ = false;
    return true;
  }
  ++tally_.blind_frames;
  ++blind_run_;
  if (d.lost_after_frames > 0 && blind_run_ >= d.lost_after_frames && !stripe_lost_)
    DeclareStripeLost(fraction);
  return false;
}

void NavigationBehaviour::DeclareStripeLost(double last_fraction) {
  // Told once per run; the robot stops at once when it has nothing to fall back on.
  stripe_lost_ = true;
  tally_.stripe_lost = true;
  blind_rotations_ = 0;
  const bool fallback = !labeller_.memory().empty();
  if (!loss_told_) {
    loss_told_ = true;
    const StripeLoss loss{.frame = loop_.frames(),
                          .pose = Pose(),
                          .frames_without_stripe = blind_run_,
                          .last_stripe_fraction = last_fraction,
                          .has_fallback = fallback};
    for (NavigationObserver* o : observers_) o->OnStripeLost(loss);
  }
  if (!fallback) {
    tally_.stop = NavigationStop::kStripeLost;
    tally_.stop_reason = "no stripe in " + std::to_string(blind_run_) +
                         " drive frames and no measured colour to fall back on";
  }
}

void NavigationBehaviour::CountBlindDecision(bool drive) {
  if (!stripe_lost_) return;
  blind_rotations_ = drive ? 0 : blind_rotations_ + 1;
  if (blind_rotations_ < config_.degradation.max_blind_rotations) return;
  tally_.stop = NavigationStop::kStripeLost;
  tally_.stop_reason = "no stripe, and the colour memory found no traversable patch in " +
                       std::to_string(blind_rotations_) + " rotations in a row";
}

void NavigationBehaviour::Learn(const FrameResult& result, int& rough_run, double& last_std_m) {
  // Colour only: the roughness measured teaches nothing.
  if (config_.labelling == Labelling::kColour) return;
  if (!result.has_measurement || headline_ >= result.instant_variance_m2.size()) return;
  // The drive's own window of the pipeline's K frames (the pipeline's average restarts with
  // the chain too), frames of false stripe centres left out (ground_roughness.hpp).
  ground_.Add(result.instant_variance_m2[headline_]);
  if (ground_.count() < running_average_frames_) return;
  last_std_m = ground_.StdM();
  // The stripe's ground point takes the measurement (map cell + colour memory).
  GroundMeasurement m;
  m.pose = Pose();
  m.stripe_world = WorldFromRobot(m.pose, {processor_.laser_ahead_m(), 0.0});
  m.std_m = last_std_m;
  m.has_colour = map_.ColourAt(m.stripe_world, m.colour_bgr);
  if (m.has_colour) labeller_.Remember(m.colour_bgr, last_std_m, SurfaceClass::kUnknown);
  map_.ObserveMeasured(m.stripe_world, m.pose.heading_rad, kMeasuredStripeHalfWidthM,
                       labeller_.TraversabilityOf(last_std_m));
  rough_run = last_std_m > config_.roughness_threshold_m ? rough_run + 1 : 0;
  for (NavigationObserver* o : observers_) o->OnGroundMeasured(m);
}

// ---------------------------------------------------------------------------------------
// The centre-line follower (navigation.follow)

Survey& NavigationBehaviour::FollowSurvey() {
  // Before the first survey the map is empty: the plain view. Then: where the traced line
  // ends, relative to the heading; wide when there is no line (it left the view).
  if (tally_.surveys == 0) return survey_;
  switch (ViewTowardTheLine(TraceCentreLine(map_, Pose(), follow_), follow_.lookahead_min_m,
                            config_.follow.bend_bearing_deg * kDegToRad)) {
    case FollowView::kWide:
      return wide_survey_;
    case FollowView::kLeft:
      return left_survey_;
    case FollowView::kRight:
      return right_survey_;
    case FollowView::kPlain:
      break;
  }
  return survey_;
}

bool NavigationBehaviour::FollowCommand(double speed_m_s, double driven_m, DriveEnd& end) {
  // Re-trace from this pose; no line ahead stops the drive, a short one ends it for a survey
  // once the drive has gone kFollowMinDriveM (a survey that left a short line is driven on:
  // surveying again from the same pose would see the same).
  const CentreLine line = TraceCentreLine(map_, Pose(), follow_);
  const PursuitCommand cmd = PurePursuit(line, Pose(), speed_m_s, follow_);
  if (!cmd.ok) {
    end = DriveEnd::kNoPathAhead;
    ++tally_.no_path_stops;
    return false;
  }
  if (driven_m >= kFollowMinDriveM && line.end != TraceEnd::kLength &&
      line.reach_m < config_.follow.survey_reach_m) {
    end = DriveEnd::kSurveyAhead;
    return false;
  }
  Command(cmd.forward_m_s, cmd.turn_rad_s);
  return true;
}

double NavigationBehaviour::FollowAct(const NavigationDecision& decision, const Pose2& pose,
                                      DriveEnd& end) {
  // A centre line ahead: follow it (no turn in place).
  const CentreLine line = TraceCentreLine(map_, pose, follow_);
  const bool drive = decision.kind == NavigationDecision::Kind::kDrive;
  if (line.reach_m >= follow_.lookahead_min_m) {
    search_rotations_ = 0;
    previous_rotation_rad_ = 0.0;
    last_turn_rad_ = 0.0;
    CountBlindDecision(true);
    ++tally_.drives;
    ++tally_.follow_drives;
    tally_.blind_drives += stripe_lost_;
    const double std_m = Drive(config_.follow.max_drive_m, end, true);
    travel_heading_rad_ = Pose().heading_rad;
    return std_m;
  }
  // No line: the Navigator's patch (turn, straight drive) or its search rotation, which
  // stops after max_search_rotations in a row.
  Turn(decision.heading_change_rad);
  previous_rotation_rad_ = drive ? 0.0 : decision.heading_change_rad;
  last_turn_rad_ = decision.heading_change_rad;
  CountBlindDecision(drive);
  if (tally_.stop != NavigationStop::kRunning) return kNaN;
  if (drive) {
    search_rotations_ = 0;
    travel_heading_rad_ = pose.heading_rad + decision.heading_change_rad;
    ++tally_.drives;
    tally_.blind_drives += stripe_lost_;
    return Drive(DriveDistance(decision), end);
  }
  ++tally_.rotations;
  if (++search_rotations_ >= config_.follow.max_search_rotations) {
    tally_.stop = NavigationStop::kNoTraversableAhead;
    tally_.stop_reason = "no traversable region ahead: no centre line (" +
                         std::string(ChoiceName(line.end)) + ") and no patch in " +
                         std::to_string(search_rotations_) + " rotations in a row";
  }
  return kNaN;
}

}  // namespace roughscan::core
