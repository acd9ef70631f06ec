#include "core/measure/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/base/math.hpp"
#include "core/measure/frame_difference.hpp"
#include "core/measure/ground_motion.hpp"
#include "core/measure/ground_rectifier.hpp"
#include "core/measure/line_survival.hpp"
#include "core/measure/motion_estimator.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/noise_floor.hpp"
#include "core/measure/profile_despiker.hpp"
#include "core/measure/running_average.hpp"
#include "core/measure/stray_rows.hpp"
#include "core/measure/stripe_extractor.hpp"
#include "core/measure/stripe_window.hpp"
#include "core/measure/triangulation.hpp"
#include "core/measure/window_alignment.hpp"

namespace roughscan::core {

namespace {

using core::kNaN;  // core/base/math.hpp
// Slowest frame rate the motion search is sized for (the paper's camera, §2.2): the
// search must cover max_speed / kMinFps of ground travel between frames.
constexpr double kMinFps = 10.0;
constexpr int kSearchMarginPx = 2;  // extra search for jitter and rounding
constexpr int kMinPatchCells = 12;  // smallest texture patch side
// processing.motion_channel "auto": green carries the texture unless its standard
// deviation on the motion grid is below this fraction of red's. Measured on the patch
// region of our renders: 0.8-0.9 without a filter (board, dirt, fBm, full sun), 0.03 behind
// the 10 nm band-pass at 650 nm, where green is ~3 DN of read noise and quantisation.
constexpr double kMinGreenTextureRatio = 0.25;
// A motion grid whose standard deviation is below this (DN) holds no texture to match or
// to cancel: a red plane behind the band-pass filter in shade (rough paper: 0.5 DN about a
// mean of 0.6 DN; dirt in shade 4.2, rough paper in full sun 2.5). The search then returns
// any shift (tens of pixels, rows too) and its warp left false centres near the window's
// edge on the first and last rows; instead the current plane is searched undifferenced.
constexpr double kMinMotionTextureDn = 1.0;
// Exposure guard: a frame whose red channel stays below kDarkRedDn everywhere in the
// stripe region (lens cap, night, exposure far too short), or is saturated on more than
// kSaturatedFraction of that region (exposure far too long, sun glare), carries no stripe
// that differencing could find; it is no measurement and does not serve as the previous
// frame of the next difference.
constexpr int kDarkRedDn = 8;
constexpr double kSaturatedFraction = 0.5;

bool ExposureUsable(const RedExposure& exposure, const cv::Rect& region) {
  return exposure.max_red >= kDarkRedDn &&
         static_cast<double>(exposure.saturated) <= kSaturatedFraction * region.area();
}

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Where and how the motion is measured: a bird's-eye grid (core/ground_rectifier.hpp) in
// the column band outside the stripe windows whose image scale is nearest the windows'
// (see PlanMotion), one cell per pixel at the band centre, holding the texture patch plus the
// search range (max travel between frames in cells, and a quarter of it sideways).
struct MotionPlan {
  Eigen::Vector2d centre_m;
  double cell_m = 0.0;
  int patch_cells = 0, range_x = 0, range_y = 0;
  int cols() const { return patch_cells + 2 * range_x; }
  int rows() const { return patch_cells + 2 * range_y; }
};

MotionPlan PlanMotion(const Calibration& c, const std::vector<cv::Rect>& windows, double travel_m) {
  const cv::Size size(c.camera.width_px, c.camera.height_px);
  const GroundMotion ground(c);
  int left = size.width, right = 0;
  for (const auto& w : windows) {
    left = std::min(left, w.x);
    right = std::max(right, w.x + w.width);
  }
  // Candidate bands [lo, hi) in columns; the ground span of each along the middle row.
  struct Band {
    int lo, hi;
    double span_m = 0, x_mid_m = 0, y_mid_m = 0;
  };
  std::vector<Band> bands;
  const double mid_v = 0.5 * (size.height - 1);
  for (Band band : {Band{0, left - 1}, Band{right + 1, size.width}}) {
    if (band.hi - band.lo < 16) continue;
    Eigen::Vector3d g0, g1;
    if (!ground.BackProject(band.lo + 2, mid_v, g0) || !ground.BackProject(band.hi - 3, mid_v, g1))
      continue;
    band.span_m = std::abs(g1.x() - g0.x()) + std::abs(g1.y() - g0.y());
    band.x_mid_m = 0.5 * (g0.x() + g1.x());
    band.y_mid_m = 0.5 * (g0.y() + g1.y());
    bands.push_back(band);
  }
  if (bands.empty())
    throw std::invalid_argument(
        "pipeline: no room outside the stripe windows for the motion patch");
  // The band whose ground scale is nearest the stripe window's. A rotation
  // of the head between frames (the wheels pitching the robot) moves the image by a nearly
  // uniform R, which the translation model carries from the patch to the window as
  // R (k_w / k_p - 1) (Impl::SplitAlignment). The band covering the most ground, chosen
  // before, is the far one: k_w / k_p = 3.1 on scenarios/webcam.yaml, where the search was
  // then a median 12 px off on gravel; the near band (0.6) is 1.1 px off (docs/roughness.md).
  const Eigen::Vector2d window_centre(0.5 * (left + right), mid_v);
  const double k_window = ground.PixelsPerMetreForward(window_centre).norm();
  const auto amplification = [&](const Band& b) {
    Eigen::Vector2d px;
    if (!ground.Project(Eigen::Vector3d(b.x_mid_m, b.y_mid_m, 0), px))
      return std::numeric_limits<double>::infinity();
    return std::abs(k_window / ground.PixelsPerMetreForward(px).norm() - 1.0);
  };
  const Band band = *std::min_element(
      bands.begin(), bands.end(),
      [&](const Band& a, const Band& b) { return amplification(a) < amplification(b); });
  Eigen::Vector2d centre_px;
  ground.Project(Eigen::Vector3d(band.x_mid_m, band.y_mid_m, 0), centre_px);
  MotionPlan plan;
  plan.centre_m = Eigen::Vector2d(band.x_mid_m, band.y_mid_m);
  plan.cell_m = 1.0 / ground.PixelsPerMetreForward(centre_px).norm();
  // The grid's corners must project inside the band (a homography maps the rectangle to a
  // convex quadrilateral, so the corners bound it).
  const auto fits = [&](const MotionPlan& p) {
    for (double sx : {-0.5, 0.5})
      for (double sy : {-0.5, 0.5}) {
        const Eigen::Vector2d g =
            p.centre_m + p.cell_m * Eigen::Vector2d(sx * (p.cols() + 1), sy * (p.rows() + 1));
        Eigen::Vector2d px;
        if (!ground.Project(Eigen::Vector3d(g.x(), g.y(), 0), px)) return false;
        if (!(px.x() >= band.lo && px.x() < band.hi - 2 && px.y() >= 0 && px.y() < size.height - 2))
          return false;
      }
    return true;
  };
  plan.range_x = static_cast<int>(std::ceil(travel_m / plan.cell_m)) + kSearchMarginPx;
  plan.range_y = std::max(kSearchMarginPx, (plan.range_x + 3) / 4);
  plan.patch_cells = std::max(kMinPatchCells, size.height / 8);
  // Shrink the patch, then the range, until the grid fits (faster travel is then not covered).
  while (!fits(plan) && plan.patch_cells > kMinPatchCells) --plan.patch_cells;
  while (!fits(plan) && plan.range_x > 3) {
    --plan.range_x;
    plan.range_y = std::max(kSearchMarginPx, (plan.range_x + 3) / 4);
  }
  if (!fits(plan))
    throw std::invalid_argument("pipeline: the motion patch does not fit beside the stripe window");
  return plan;
}

}  // namespace

struct RoughnessPipeline::Impl {
  Calibration calibration;
  ProcessingConfig config;
  cv::Size size;
  std::vector<cv::Rect> windows;
  StripeExtractorOptions extractor;
  GroundMotion ground;
  std::vector<Triangulator> triangulators;
  MotionPlan plan;
  GroundRectifier rectifier;
  MotionEstimator motion;
  cv::Rect red_region;
  bool red_minus_green = false;      // processing.stripe_signal
  bool drop_cancelled = false;       // processing.drop_cancelled_rows, for the current chain
  cv::Mat red[2], grid[2];           // [current, previous]: red planes (region only), ground grids
  cv::Mat probe;                     // red ground grid, for the "auto" motion channel choice
  cv::Mat blank;                     // a black plane: the "previous" of an undifferenced frame
  int motion_channel = 1;            // BGR index the grids hold in the current chain
  bool auto_motion_channel = false;  // processing.motion_channel == "auto"
  int cur = 0;
  bool have_previous = false;
  double previous_exposure = 0.0;  // exposure_s x gain of the previous frame (0: not known)
  std::vector<cv::Mat> diff;
  std::vector<WindowAligner> aligners;  // per window; empty with window_alignment_px 0
  MultiscaleVariance multiscale;
  MultiscaleResult ms_result;
  RunningAverage average;
  std::vector<double> stripe_sum;
  std::vector<double> floor_sum;      // per scale, noise floors summed over the stripes
  std::vector<double> noise_scratch;  // EstimateHeightNoise's residuals
  ChordSums chords;                   // the chain's chord residuals, pooled for the floor model
  std::vector<int> stripe_count;
  bool despike = false;  // processing.despike == "hampel"
  DespikeOptions despike_options;
  std::vector<double> despike_scratch;
  StrayRowOptions stray_options;   // core/measure/stray_rows.hpp's defaults
  std::vector<int> stray_scratch;  // DropStrayRows's runs
  bool debug_view = false;         // PipelineOptions::debug_view
  FrameDebugView debug;
  FrameResult result;

  Impl(const Calibration& c, const ProcessingConfig& p, std::vector<cv::Rect> w,
       const MotionPlan& mp)
      : calibration(c),
        config(p),
        size(c.camera.width_px, c.camera.height_px),
        windows(std::move(w)),
        ground(c),
        plan(mp),
        rectifier(c, mp.centre_m, mp.cell_m, mp.cols(), mp.rows()),
        motion(cv::Size(mp.cols(), mp.rows()),
               cv::Rect(mp.range_x, mp.range_y, mp.patch_cells, mp.patch_cells), mp.range_x,
               mp.range_y),
        multiscale(p.scales_m, p.detrend, p.window_variance),
        average(p.running_average_frames, static_cast<int>(p.scales_m.size())) {}

  void ClearResult(const Frame& frame);
  bool ReadPlanes(const Frame& frame);
  void MatchPreviousExposure(double total_exposure);
  MotionEstimate EstimateMotion(Eigen::Matrix3d& h, bool* textured);
  void DifferenceWindows(const MotionEstimate& est, const Eigen::Matrix3d& h, bool textured);
  void ExtractRows();
  bool MultiscaleOfProfiles(FrameResult& res);
  bool SplitAlignment(std::size_t window, const Eigen::Vector3d& t, double shift_px,
                      Eigen::Vector3d& translation, double& rotation_px) const;
};

// The window alignment's shift s split into the head's rotation and the ground's
// translation. A small rotation of the head between frames moves the image by a nearly
// uniform R (columns); the grid measured S_p = T k_p + R at the motion patch (k: image
// pixels per metre of the translation's direction), so the translation t it gives is
// T + R / k_p, and its warp at the window centre is off by s = R (k_w / k_p - 1). Hence
//   R = s / (k_w / k_p - 1),   T = t (S_p - R) / S_p,
// and the warp is T's homography plus the uniform R, right across the window where the
// single shift s is right at its centre only. Taken when the patch saw at least
// kMinSplitShiftPx and the two scales differ by kMinSplitScaleRatio (else the split is
// ill-conditioned and the aligned warp stays).
bool RoughnessPipeline::Impl::SplitAlignment(std::size_t window, const Eigen::Vector3d& t,
                                             double shift_px, Eigen::Vector3d& translation,
                                             double& rotation_px) const {
  constexpr double kMinSplitShiftPx = 2.0;
  constexpr double kMinSplitScaleRatio = 0.3;
  const cv::Rect fp = rectifier.image_footprint();
  const cv::Rect& w = windows[window];
  const double sp =
      ground.ImageShift(Eigen::Vector2d(fp.x + 0.5 * fp.width, fp.y + 0.5 * fp.height), t).x();
  const double sw =
      ground.ImageShift(Eigen::Vector2d(w.x + 0.5 * w.width, w.y + 0.5 * w.height), t).x();
  if (!(std::abs(sp) >= kMinSplitShiftPx)) return false;
  const double ratio = sw / sp;
  if (!(std::abs(ratio - 1.0) >= kMinSplitScaleRatio)) return false;
  rotation_px = shift_px / (ratio - 1.0);
  translation = t * ((sp - rotation_px) / sp);
  return true;
}

RoughnessPipeline::RoughnessPipeline(const Calibration& calibration, const ProcessingConfig& config,
                                     const PipelineOptions& options) {
  calibration.Validate();
  config.Validate();
  const cv::Size size(calibration.camera.width_px, calibration.camera.height_px);
  const int planes = static_cast<int>(calibration.lasers.size());
  // Stripe windows.
  std::vector<cv::Rect> windows;
  if (config.stripe_window == "auto") {
    windows = AutoStripeWindows(calibration, config.max_height_m);
  } else {
    if (planes != 1)
      throw ConfigError("processing.stripe_window", "is one rectangle but the calibration has " +
                                                        std::to_string(planes) +
                                                        " laser planes; use 'auto'");
    try {
      windows.push_back(ParseStripeWindow(config.stripe_window, size));
    } catch (const std::invalid_argument& e) {
      throw ConfigError("processing.stripe_window", e.what());
    }
  }
  // Motion: the bird's-eye grid beside the windows, searched over max_speed / kMinFps.
  const double travel_m = config.max_speed_m_s / kMinFps;
  const MotionPlan plan = PlanMotion(calibration, windows, travel_m);
  // The warp reads the previous red plane up to the largest image shift at the windows.
  const GroundMotion ground(calibration);
  double ru = 0, rv = 0;
  for (const auto& w : windows)
    for (double fu : {0.0, 1.0})
      for (double fv : {0.0, 0.5, 1.0}) {
        const Eigen::Vector2d px = ground.PixelsPerMetreForward(
            Eigen::Vector2d(w.x + fu * (w.width - 1), w.y + fv * (w.height - 1)));
        if (!px.allFinite()) continue;
        ru = std::max(ru, std::abs(px.x()) * travel_m);
        rv = std::max(rv, std::abs(px.y()) * travel_m);
      }
  const int range_u = static_cast<int>(std::ceil(1.1 * ru)) + kSearchMarginPx;
  const int range_v = static_cast<int>(std::ceil(1.1 * rv)) + kSearchMarginPx;
  impl_ = std::make_unique<Impl>(calibration, config, windows, plan);
  Impl& m = *impl_;
  m.extractor.extraction = config.extraction;
  m.red_minus_green = config.stripe_signal == StripeSignal::kRedGreen;
  m.extractor.reject_weak_rows = config.reject_weak_rows;
  m.extractor.weak_row_confidence = config.weak_row_confidence;
  // Rows kept below 0.5 must continue a line seen at 0.6 (core/measure/stray_rows.hpp).
  if (config.reject_weak_rows && config.weak_row_confidence < kStraySeedBelowThreshold)
    m.stray_options.min_seed_confidence = kStraySeedConfidence;
  m.despike = config.despike == Despike::kHampel;
  m.despike_options = {.half_width_rows = config.despike_half_width_rows,
                       .threshold = config.despike_threshold,
                       .floor_m = config.despike_floor_m};
  const TriangulationMode mode = config.triangulation;
  for (int p = 0; p < planes; ++p) m.triangulators.emplace_back(calibration, p, mode);
  // The red region the warp may read.
  const cv::Rect image({0, 0}, size);
  cv::Rect bound = windows[0];
  for (const auto& w : windows) bound |= w;
  // The window alignment reads up to window_alignment_px further along the rows.
  const int align_px = config.window_alignment_px;
  m.red_region =
      cv::Rect(bound.x - range_u - align_px - 2, bound.y - range_v - 2,
               bound.width + 2 * (range_u + align_px) + 4, bound.height + 2 * range_v + 4) &
      image;
  if (align_px > 0)
    for (const auto& w : windows)
      m.aligners.emplace_back(w, WindowAlignmentOptions{.range_px = align_px});
  for (int i = 0; i < 2; ++i) {
    m.red[i] = cv::Mat::zeros(size, CV_8UC1);
    m.grid[i] = cv::Mat::zeros(plan.rows(), plan.cols(), CV_8UC1);
  }
  m.probe = cv::Mat::zeros(plan.rows(), plan.cols(), CV_8UC1);
  m.blank = cv::Mat::zeros(size, CV_8UC1);
  m.motion_channel = config.motion_channel == MotionChannel::kRed ? 2 : 1;
  m.auto_motion_channel = config.motion_channel == MotionChannel::kAuto;
  m.diff.resize(planes);
  for (int p = 0; p < planes; ++p) m.diff[p].create(windows[p].size(), CV_16UC1);
  // The debug view's headers, sized once (Step only re-points them).
  m.debug_view = options.debug_view;
  if (m.debug_view) m.debug.difference = m.diff;
  // Result storage, sized once.
  const std::size_t scales = config.scales_m.size();
  m.result.profiles.resize(planes);
  for (int p = 0; p < planes; ++p) {
    Profile& pr = m.result.profiles[p];
    const int rows = windows[p].height;
    pr.row.resize(rows);
    for (int r = 0; r < rows; ++r) pr.row[r] = windows[p].y + r;
    pr.col_px.assign(rows, kNaN);
    pr.confidence.assign(rows, 0.0f);
    pr.lateral_m.assign(rows, kNaN);
    pr.height_m.assign(rows, kNaN);
  }
  m.result.instant_variance_m2.assign(scales, kNaN);
  m.result.average_variance_m2.assign(scales, kNaN);
  m.stripe_sum.assign(scales, 0.0);
  m.stripe_count.assign(scales, 0);
  m.floor_sum.assign(scales, 0.0);
  m.result.noise_floor_variance_m2.assign(scales, kNaN);
  m.noise_scratch.reserve(size.height);
  m.stray_scratch.assign(2 * size.height, 0);
  // Warm the multiscale kernel's storage on a profile of the largest size.
  std::vector<double> x(size.height), z(size.height, 0.0);
  for (int i = 0; i < size.height; ++i) x[i] = 0.001 * i;
  m.multiscale.Compute(x, z, m.ms_result);
  if (m.despike) DespikeProfile(z, m.despike_options, m.despike_scratch);
}

RoughnessPipeline::~RoughnessPipeline() = default;

void RoughnessPipeline::Reset() {
  impl_->have_previous = false;
  impl_->average.Reset();
  impl_->chords = ChordSums{};
}

const std::vector<cv::Rect>& RoughnessPipeline::stripe_windows() const { return impl_->windows; }
cv::Rect RoughnessPipeline::motion_patch() const { return impl_->rectifier.image_footprint(); }

// Multiscale variance per stripe, averaged over the stripes; with it each stripe's height
// noise s^2 and the floor s^2 FloorFactor(n) it puts under each scale, the floor model fitted
// to the chord residuals of every profile of the chain so far (this frame's included: the
// noise's correlation is the sensor's, the level s^2 each profile's own; a frame of false
// centres is kept out of the pool, PoolFrameChords). True when some scale has a variance.
bool RoughnessPipeline::Impl::MultiscaleOfProfiles(FrameResult& res) {
  ChordSums frame_chords;
  for (const auto& pr : res.profiles) AddChordResiduals(pr.lateral_m, pr.height_m, frame_chords);
  PoolFrameChords(frame_chords, chords);
  const FloorModel floor_model = FitFloorModel(chords);
  std::fill(stripe_sum.begin(), stripe_sum.end(), 0.0);
  std::fill(stripe_count.begin(), stripe_count.end(), 0);
  std::fill(floor_sum.begin(), floor_sum.end(), 0.0);
  double noise_sum = 0.0, noise_mad_sum = 0.0;
  int noise_count = 0;
  for (auto& pr : res.profiles) {
    multiscale.Compute(pr.lateral_m, pr.height_m, ms_result);
    const HeightNoise noise = EstimateHeightNoise(pr.lateral_m, pr.height_m, noise_scratch);
    const double s2 = noise.variance_m2;
    if (std::isfinite(s2)) {
      noise_sum += s2;
      noise_mad_sum += noise.mad_variance_m2;
      ++noise_count;
    }
    for (std::size_t k = 0; k < stripe_sum.size(); ++k)
      if (std::isfinite(ms_result.variance_m2[k])) {
        stripe_sum[k] += ms_result.variance_m2[k];
        const double fl = NoiseFloorVariance(s2, ms_result.samples[k], floor_model);
        floor_sum[k] += std::isfinite(fl) ? fl : 0.0;
        ++stripe_count[k];
      }
  }
  res.noise_variance_m2 = noise_count > 0 ? noise_sum / noise_count : kNaN;
  res.noise_mad_variance_m2 = noise_count > 0 ? noise_mad_sum / noise_count : kNaN;
  bool any = false;
  for (std::size_t k = 0; k < stripe_sum.size(); ++k) {
    res.noise_floor_variance_m2[k] = kNaN;
    if (stripe_count[k] > 0) {
      res.instant_variance_m2[k] = stripe_sum[k] / stripe_count[k];
      res.noise_floor_variance_m2[k] = floor_sum[k] / stripe_count[k];
      any = true;
    }
  }
  return any;
}

// The result's per-frame fields back to "nothing measured" (no allocation).
void RoughnessPipeline::Impl::ClearResult(const Frame& frame) {
  FrameResult& res = result;
  res.frame_index = frame.index;
  res.has_measurement = false;
  res.first_of_chain = false;
  res.motion_px = kNaN;
  res.motion_rows_px = kNaN;
  res.ground_motion_m = {kNaN, kNaN};
  res.stage_ms.fill(0.0);
  if (debug_view) {
    debug.differenced = false;
    debug.prev_from_cur.setIdentity();
    res.debug = &debug;
  }
  std::fill(res.instant_variance_m2.begin(), res.instant_variance_m2.end(), kNaN);
  std::fill(res.noise_floor_variance_m2.begin(), res.noise_floor_variance_m2.end(), kNaN);
  res.noise_variance_m2 = kNaN;
  res.noise_mad_variance_m2 = kNaN;
  for (auto& pr : res.profiles) {
    std::fill(pr.col_px.begin(), pr.col_px.end(), kNaN);
    std::fill(pr.confidence.begin(), pr.confidence.end(), 0.0f);
    std::fill(pr.lateral_m.begin(), pr.lateral_m.end(), kNaN);
    std::fill(pr.height_m.begin(), pr.height_m.end(), kNaN);
  }
}

// The plane to difference (slot cur), with the red exposure of the region measured on the
// way, and the motion grid; false when the exposure leaves no stripe to find (the slot is
// then overwritten by the next frame).
bool RoughnessPipeline::Impl::ReadPlanes(const Frame& frame) {
  RedExposure exposure;
  // The line-survival test: always, never, or (auto) on MJPEG frames, decided when a chain
  // opens from how its first frame was delivered and kept for the chain.
  if (!have_previous)
    drop_cancelled = config.drop_cancelled_rows == CancelledRowPolicy::kAlways ||
                     (config.drop_cancelled_rows == CancelledRowPolicy::kAuto &&
                      frame.pixel_format == PixelFormat::kMjpeg);
  if (red_minus_green)
    ExtractRedMinusGreen(frame.bgr, red_region, red[cur], &exposure);
  else
    ExtractChannel(frame.bgr, 2, red_region, red[cur], &exposure);
  if (!ExposureUsable(exposure, red_region)) return false;
  if (!have_previous && auto_motion_channel) {
    // A chain opens: green (the laser barely shows in it) unless it is nearly flat.
    rectifier.Rectify(frame.bgr, 1, grid[cur]);
    rectifier.Rectify(frame.bgr, 2, probe);
    cv::Scalar mean, green_std, red_std;
    cv::meanStdDev(grid[cur], mean, green_std);
    cv::meanStdDev(probe, mean, red_std);
    motion_channel = green_std[0] < kMinGreenTextureRatio * red_std[0] ? 2 : 1;
    if (motion_channel == 2) cv::swap(probe, grid[cur]);
  } else {
    rectifier.Rectify(frame.bgr, motion_channel, grid[cur]);
  }
  return true;
}

// The exposure loop stepped between the two frames: the previous planes are brought to
// this frame's exposure (a linear sensor's level is proportional to exposure x gain), so
// that the texture matches in the motion search and cancels in the difference. Without
// it a step of x1.8 moved the search's minimum by tens of pixels and left the texture in
// the difference as false stripe centres (scenarios/outdoor.yaml, docs/design.md §6).
void RoughnessPipeline::Impl::MatchPreviousExposure(double total_exposure) {
  const int prev = 1 - cur;
  if (total_exposure > 0 && previous_exposure > 0 && total_exposure != previous_exposure) {
    const double k = total_exposure / previous_exposure;
    grid[prev].convertTo(grid[prev], -1, k);
    cv::Mat region = red[prev](red_region);
    region.convertTo(region, -1, k);
  }
  previous_exposure = total_exposure;
}

// Motion: the grid shift (cells) is the ground translation; it gives the homography h of
// the warp and the image shift at the principal point. A grid without texture has no
// motion to measure (motion_px NaN, *textured false) and nothing to cancel.
MotionEstimate RoughnessPipeline::Impl::EstimateMotion(Eigen::Matrix3d& h, bool* textured) {
  const int prev = 1 - cur;
  FrameResult& res = result;
  cv::Scalar grid_mean, grid_std;
  cv::meanStdDev(grid[cur], grid_mean, grid_std);
  *textured = grid_std[0] >= kMinMotionTextureDn;
  const MotionEstimate est = *textured ? motion.Estimate(grid[prev], grid[cur]) : MotionEstimate{};
  h = Eigen::Matrix3d::Identity();
  if (est.ok) {
    // The texture now at cell c was at c + d before: the ground moved by -d cells.
    const Eigen::Vector3d t(-est.du_px * plan.cell_m, -est.dv_px * plan.cell_m, 0.0);
    h = ground.PrevFromCur(t);
    const Eigen::Vector2d centre(calibration.camera.cx_px, calibration.camera.cy_px);
    const Eigen::Vector2d shift = ground.ImageShift(centre, t);
    res.motion_px = shift.x();
    res.motion_rows_px = shift.y();
    res.ground_motion_m = {t.x(), t.y()};
  }
  return est;
}

// Difference inside each stripe window, its warp aligned on the window's texture
// (core/measure/window_alignment.hpp); the image shift reported is the first window's.
void RoughnessPipeline::Impl::DifferenceWindows(const MotionEstimate& est, const Eigen::Matrix3d& h,
                                                bool textured) {
  const int prev = 1 - cur;
  FrameResult& res = result;
  Eigen::Matrix3d h_first = h;  // the first window's warp, for the debug view
  for (std::size_t p = 0; p < windows.size(); ++p) {
    Eigen::Matrix3d hp = h;
    bool split = false;  // the shift was split into rotation and translation
    if (!textured) {
      // The current plane against nothing: D = R_cur.
      RedDifference(red[cur], blank, windows[p], hp, diff[p]);
      continue;
    }
    if (!aligners.empty()) {
      const WindowAlignment a = aligners[p].Align(red[cur], red[prev], hp);
      if (a.taken && est.ok) {
        const Eigen::Vector3d t(-est.du_px * plan.cell_m, -est.dv_px * plan.cell_m, 0.0);
        double rotation_px = 0.0;
        Eigen::Vector3d translation;
        if (SplitAlignment(p, t, a.shift_px, translation, rotation_px)) {
          hp = ground.PrevFromCur(translation);
          hp.row(0) -= rotation_px * hp.row(2);
          if (p == 0) {
            const Eigen::Vector2d centre(calibration.camera.cx_px, calibration.camera.cy_px);
            res.motion_px = ground.ImageShift(centre, translation).x() + rotation_px;
          }
          split = true;
        }
      }
      if (p == 0 && a.taken && !split && std::isfinite(res.motion_px)) res.motion_px -= a.shift_px;
    }
    RedDifference(red[cur], red[prev], windows[p], hp, diff[p]);
    if (p == 0) h_first = hp;
  }
  if (debug_view) {
    // Header copies of the pipeline's buffers: no allocation.
    for (std::size_t p = 0; p < windows.size(); ++p) debug.difference[p] = diff[p];
    debug.prev_from_cur = h_first;
    debug.differenced = true;
  }
}

// Stripe per row, then the rows where the previous frame's stripe cancelled the line
// (core/measure/line_survival.hpp) and those whose centre is off the line of light
// (core/measure/stray_rows.hpp).
void RoughnessPipeline::Impl::ExtractRows() {
  FrameResult& res = result;
  for (std::size_t p = 0; p < windows.size(); ++p)
    ExtractStripe(diff[p], windows[p].x, extractor, res.profiles[p].col_px,
                  res.profiles[p].confidence);
  if (drop_cancelled)
    for (std::size_t p = 0; p < windows.size(); ++p)
      DropCancelledRows(red[cur], diff[p], windows[p], config.min_line_survival, extractor.guard_px,
                        res.profiles[p].col_px, res.profiles[p].confidence);
  for (auto& pr : res.profiles)
    DropStrayRows(stray_options, pr.col_px, pr.confidence, stray_scratch);
}

const FrameResult& RoughnessPipeline::Step(const Frame& frame) {
  Impl& m = *impl_;
  FrameResult& res = m.result;
  m.ClearResult(frame);
  if (frame.bgr.type() != CV_8UC3 || frame.bgr.size() != m.size)
    throw std::invalid_argument("pipeline: frame " + std::to_string(frame.index) +
                                " must be 8-bit BGR " + std::to_string(m.size.width) + "x" +
                                std::to_string(m.size.height));
  // Frames without the laser (survey) break the differencing chain, and so does a frame
  // whose exposure leaves no stripe.
  const auto t0 = Clock::now();
  if (!frame.laser_on || !m.ReadPlanes(frame)) {
    m.have_previous = false;
    m.average.Mean(res.average_variance_m2);
    return res;
  }
  const int prev = 1 - m.cur;
  const double total_exposure =
      frame.exposure_s > 0 && frame.gain > 0 ? frame.exposure_s * frame.gain : 0.0;
  // The first frame of a chain is only kept as the next one's previous.
  if (!m.have_previous) {
    res.first_of_chain = true;
    m.have_previous = true;
    m.previous_exposure = total_exposure;
    m.cur = prev;
    m.average.Mean(res.average_variance_m2);
    res.stage_ms[static_cast<int>(Stage::kMotion)] = Ms(t0, Clock::now());
    return res;
  }
  m.MatchPreviousExposure(total_exposure);

  // Motion.
  Eigen::Matrix3d h;
  bool textured = false;
  const MotionEstimate est = m.EstimateMotion(h, &textured);
  const auto t1 = Clock::now();
  res.stage_ms[static_cast<int>(Stage::kMotion)] = Ms(t0, t1);

  // Difference in the stripe windows.
  m.DifferenceWindows(est, h, textured);
  const auto t2 = Clock::now();
  res.stage_ms[static_cast<int>(Stage::kDifference)] = Ms(t1, t2);

  // Stripe per row.
  m.ExtractRows();
  const auto t3 = Clock::now();
  res.stage_ms[static_cast<int>(Stage::kExtraction)] = Ms(t2, t3);

  // Triangulation.
  for (std::size_t p = 0; p < m.windows.size(); ++p) {
    Profile& pr = res.profiles[p];
    for (std::size_t i = 0; i < pr.row.size(); ++i)
      m.triangulators[p].ToRobot(pr.row[i], pr.col_px[i], pr.lateral_m[i], pr.height_m[i]);
  }
  const auto t4 = Clock::now();
  res.stage_ms[static_cast<int>(Stage::kTriangulation)] = Ms(t3, t4);

  // Isolated spikes (a row whose centre landed off the stripe) replaced by the median of
  // their neighbours (processing.despike, core/profile_despiker.hpp).
  if (m.despike)
    for (auto& pr : res.profiles) DespikeProfile(pr.height_m, m.despike_options, m.despike_scratch);

  // Multiscale variance per stripe, averaged over the stripes, with its noise floor.
  const bool any = m.MultiscaleOfProfiles(res);
  const auto t5 = Clock::now();
  res.stage_ms[static_cast<int>(Stage::kMultiscale)] = Ms(t4, t5);

  // Running average.
  if (any) m.average.Add(res.instant_variance_m2);
  m.average.Mean(res.average_variance_m2);
  res.has_measurement = any;
  res.stage_ms[static_cast<int>(Stage::kAverage)] = Ms(t5, Clock::now());
  m.cur = prev;
  return res;
}

}  // namespace roughscan::core
