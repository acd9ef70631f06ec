// The `processing:` section of a scenario: how the core turns frames into roughness.
#pragma once

#include <string>
#include <vector>

#include "core/base/choice.hpp"
#include "core/base/config_schema.hpp"
#include "core/base/frame.hpp"
#include "core/measure/line_fit.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/noise_floor.hpp"
#include "core/measure/stripe_extractor.hpp"
#include "core/measure/triangulation.hpp"

namespace roughscan::core {

// processing.stripe_signal: the image plane differenced to find the stripe.
enum class StripeSignal { kRed, kRedGreen };
inline constexpr ChoiceTable<StripeSignal, 2> kStripeSignalNames{
    {{StripeSignal::kRed, "red"}, {StripeSignal::kRedGreen, "red-green"}}};
constexpr const auto& ChoiceNames(StripeSignal) { return kStripeSignalNames; }

// processing.drop_cancelled_rows: the line-survival test of core/measure/line_survival.hpp;
// "auto" applies it to MJPEG frames only (core::PixelFormat of each frame).
enum class CancelledRowPolicy { kAuto, kAlways, kNever };
inline constexpr ChoiceTable<CancelledRowPolicy, 3> kCancelledRowPolicyNames{
    {{CancelledRowPolicy::kAuto, "auto"},
     {CancelledRowPolicy::kAlways, "always"},
     {CancelledRowPolicy::kNever, "never"}}};
constexpr const auto& ChoiceNames(CancelledRowPolicy) { return kCancelledRowPolicyNames; }

// processing.motion_channel: the channel the motion patch is matched in.
enum class MotionChannel { kAuto, kGreen, kRed };
inline constexpr ChoiceTable<MotionChannel, 3> kMotionChannelNames{
    {{MotionChannel::kAuto, "auto"},
     {MotionChannel::kGreen, "green"},
     {MotionChannel::kRed, "red"}}};
constexpr const auto& ChoiceNames(MotionChannel) { return kMotionChannelNames; }

// processing.despike: isolated-spike rejection on each profile.
enum class Despike { kNone, kHampel };
inline constexpr ChoiceTable<Despike, 2> kDespikeNames{
    {{Despike::kNone, "none"}, {Despike::kHampel, "hampel"}}};
constexpr const auto& ChoiceNames(Despike) { return kDespikeNames; }

struct ProcessingConfig {
  // Window widths of the multiscale variance (docs/design.md §5). Default: 8 scales from
  // 10 mm to 180 mm, the widest that fits the 0.2 m default profile (kDefaultScalesM,
  // core/measure/multiscale_variance.hpp; docs/geometry.md).
  std::vector<double> scales_m{kDefaultScalesM.begin(), kDefaultScalesM.end()};
  // The default detrender, named so that other front ends (roughscan analyze) share it.
  static constexpr Detrend kDefaultDetrend = core::kDefaultDetrend;  // multiscale_variance.hpp
  Detrend detrend{kDefaultDetrend};
  // Each window's variance from its residuals: "mean-square" (docs/design.md §5) or "mad",
  // beyond §5: (1.4826 MAD)^2, robust to a minority of outlier rows
  // (core/multiscale_variance.hpp, docs/roughness.md).
  WindowVariance window_variance{WindowVariance::kMeanSquare};
  // The headline sigma of reports: noise-corrected ("subtract": the variance minus the
  // measured noise floor s^2 (n - 2) / n, core/measure/noise_floor.hpp) or the paper's
  // uncorrected value ("off"). Both are always reported; this only picks the headline.
  NoiseCorrection noise_correction{NoiseCorrection::kSubtract};
  Extraction extraction{Extraction::kMax};
  int running_average_frames{20};  // K of the running average (Fig. 4)
  // Exact ray/plane intersection, or linear: the paper's small-angle mode.
  TriangulationMode triangulation{TriangulationMode::kExact};
  // Stripe search window: "auto" derives it from the calibration and the height range;
  // otherwise x,y,w,h in pixels.
  std::string stripe_window{"auto"};
  double max_height_m{0.06};  // height range above/below the ground the window must cover
  double max_speed_m_s{0.5};  // sets the motion search range
  // What is differenced: the red channel (the paper) or red minus green, R - G clamped at
  // 0 (the laser at 650 nm barely reaches the green pixels while grey texture does, so most
  // texture cancels before the frame difference; docs/roughness.md).
  StripeSignal stripe_signal{StripeSignal::kRed};
  // Channel the motion patch is matched in. "auto": green (the laser barely shows in it)
  // unless green is nearly flat on the patch (std below kMinMotionTextureDn, e.g. behind a
  // band-pass filter at the laser line, where only red carries the scene), then red; the
  // choice is made when a differencing chain opens and kept for the whole chain.
  MotionChannel motion_channel{MotionChannel::kAuto};
  // Rows whose differenced line kept less than min_line_survival of the current frame's
  // line (the previous frame's stripe landed on it) are dropped: on MJPEG frames ("auto"),
  // on every frame, or never (core/measure/line_survival.hpp).
  CancelledRowPolicy drop_cancelled_rows{CancelledRowPolicy::kAuto};
  double min_line_survival{0.5};
  // The warp of the difference aligned on the window's own texture by a uniform column
  // shift of up to this many pixels (core/measure/window_alignment.hpp: the head's
  // rotation between frames, which the ground-translation model of the motion search does
  // not hold); 0: off.
  int window_alignment_px{12};
  bool reject_weak_rows{false};
  double weak_row_confidence{0.2};  // rows below this confidence are dropped when rejecting
  // Isolated-spike rejection on each stripe profile before the variance
  // (core/profile_despiker.hpp): "none" (the paper) or "hampel" (a height further than
  // despike_threshold robust sigmas, at least despike_floor_m, from the median of its
  // despike_half_width_rows neighbours on each side is replaced by that median).
  Despike despike{Despike::kNone};
  int despike_half_width_rows{3};
  double despike_threshold{3.0};
  double despike_floor_m{0.0012};
  // The headline sigma times 1 + occlusion_gain f, f the fraction of the measured
  // profiles' rows without a height (core/measure/occlusion_correction.hpp); 0: off.
  double occlusion_gain{0.0};

  template <class V>
  void VisitFields(V& v) {
    v.Field("scales_m", scales_m,
            {.doc = "window widths of the multiscale variance",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 10,
             .min_items = 1,
             .max_items = 64});
    v.Field("detrend", detrend, {.doc = "trend removed in each window before the variance"});
    v.Field("window_variance", window_variance,
            {.doc = "each window's variance from its residuals: the mean square (docs/design.md "
                    "section 5) or, beyond it, the squared MAD scale (1.4826 MAD)^2, robust "
                    "to outlier rows"});
    v.Field("noise_correction", noise_correction,
            {.doc = "headline sigma: subtract the measured noise floor s^2 (n-2)/n from each "
                    "scale's variance, or off (the paper's uncorrected value); both are "
                    "reported"});
    v.Field("extraction", extraction,
            {.doc = "stripe position per row: the paper's maximum or a sub-pixel centre"});
    v.Field("running_average_frames", running_average_frames,
            {.doc = "frames in the running average of the roughness",
             .unit = "frames",
             .min = 1,
             .max = 100000});
    v.Field("triangulation", triangulation,
            {.doc = "exact ray/plane intersection or the paper's small-angle linear model"});
    v.Field("stripe_window", stripe_window,
            {.doc = "stripe search rectangle: 'auto' or 'x,y,w,h' in pixels"});
    v.Field("max_height_m", max_height_m,
            {.doc = "height excursion the auto stripe window covers",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 1});
    v.Field("max_speed_m_s", max_speed_m_s,
            {.doc = "fastest ground speed the motion search must follow",
             .unit = "m/s",
             .min = 0,
             .min_exclusive = true,
             .max = 10});
    v.Field(
        "stripe_signal", stripe_signal,
        {.doc = "image plane differenced to find the stripe: the red channel, or red minus green"});
    v.Field("motion_channel", motion_channel,
            {.doc = "channel the motion patch is matched in: green, red, or auto (green unless "
                    "it is nearly flat on the patch, then red)"});
    v.Field("drop_cancelled_rows", drop_cancelled_rows,
            {.doc = "drop rows whose differenced line kept less than min_line_survival of the "
                    "current frame's line: auto (MJPEG frames only), always or never"});
    v.Field("min_line_survival", min_line_survival,
            {.doc = "fraction of the current frame's line the difference must keep "
                    "(drop_cancelled_rows)",
             .min = 0,
             .max = 1});
    v.Field("window_alignment_px", window_alignment_px,
            {.doc = "largest column shift that aligns the previous frame's texture with the "
                    "current one inside the stripe window, on top of the motion search's warp "
                    "(the head's rotation between frames); 0: off "
                    "(core/measure/window_alignment.hpp)",
             .unit = "px",
             .min = 0,
             .max = 64});
    v.Field("reject_weak_rows", reject_weak_rows,
            {.doc = "drop rows whose stripe confidence is below weak_row_confidence"});
    v.Field("weak_row_confidence", weak_row_confidence,
            {.doc = "confidence threshold used when reject_weak_rows is true", .min = 0, .max = 1});
    v.Field("despike", despike,
            {.doc = "isolated-spike rejection on each profile before the variance: none or "
                    "hampel (core/profile_despiker.hpp)"});
    v.Field("despike_half_width_rows", despike_half_width_rows,
            {.doc = "rows on each side of a sample that form its neighbourhood (hampel)",
             .unit = "rows",
             .min = 1,
             .max = 100});
    v.Field("despike_threshold", despike_threshold,
            {.doc = "a spike lies more than this many robust sigmas from the neighbourhood median",
             .min = 0,
             .min_exclusive = true,
             .max = 100});
    v.Field("despike_floor_m", despike_floor_m,
            {.doc = "smallest robust sigma used by the spike test (one stripe pixel by default)",
             .unit = "m",
             .min = 0,
             .max = 1});
    v.Field("occlusion_gain", occlusion_gain,
            {.doc = "headline sigma times 1 + gain x (fraction of profile rows without a height); "
                    "0: off (core/measure/occlusion_correction.hpp)",
             .min = 0,
             .max = 10});
  }
  void Validate() const;  // throws ConfigError
};

}  // namespace roughscan::core
