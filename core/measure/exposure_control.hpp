// The automatic exposure/gain controller of the head (the paper, §2.2: "camera shutter
// speed and gain were adjusted automatically by the computer"): ONE control law that the
// simulated camera (sim/) and the real camera (hw/camera.cpp) both run, on our side of
// any driver (V4L2 auto modes differ across drivers and would also chase the stripe).
//
// Loop: the backend meters the frame it just took (MeterFrame), feeds the measurement and
// the (exposure, gain) the frame was taken with to ExposureController::Update, and takes
// the next frame with what it returns.
//
// Metering (the simulator's): every pixel of every channel that carries an image (a
// channel left nearly dark by the optics, e.g. green and blue behind a narrow band-pass
// filter at a red laser, is left out); the mean level, the fraction of samples at full
// scale, and the highlight level H: the level that all but the brightest `max_saturated`
// fraction of the samples stay at or below.
//
// Control law, on the total exposure E = exposure_s * gain (a linear sensor's level is
// proportional to E):
//   r_mean = clamp(target / mean, 1 / max_step, max_step) ^ damping
//            ((1 / max_step) ^ damping when more than half the samples clip and the mean is
//            above the target: a clipped frame's mean is only a lower bound of its level)
//   r      = min(r_mean, kHighlightCeiling / H)      (never clip more than max_saturated)
//   r      = min(r, 1 / 2)   while saturated_fraction > max_saturated (H is then unknown)
//   (both highlight rules only for frames taken with the laser on: ExposureMeasurement)
//   E'     = E * r;  exposure' = clamp(E' / min_gain, min_exposure, max_exposure),
//   gain'  = clamp(E' / exposure', min_gain, max_gain)
// The shutter takes E' first (gain adds noise) up to max_exposure_s (motion blur, and one
// frame period); gain takes the rest. Hold (no change): while not tracking and the mean is
// within `deadband` (relative) of the target; once outside, the loop tracks until the mean
// is within deadband / 4 (hysteresis), or until the step left is that small (the highlight
// ceiling or a limit holds the level away from the target).
//
// Why this law, of the two the project had (sim/camera_model.cpp: x8 per frame, damping
// 0.8, no deadband, no saturation rule; hw/auto_exposure.cpp: x4, damping 0.6, an absolute
// deadband, halving while more than 1 % of the pixels clip):
//  - the measurement differences consecutive frames (core/measure/frame_difference.hpp), so
//    an exposure that moves each frame with the texture under the camera leaves a
//    background step in the difference: the deadband (hw's rule) holds it still once
//    settled; relative (10 % of the target) so that a low target (0.1, the exposure study)
//    is not held 40 % off it; with hysteresis so that the loop settles at the target and
//    not at the edge of the band it entered;
//  - the saturation rule (hw's) keeps glare and a clipped stripe from eating the stripe's
//    contrast, but hw's halving alone is a limit cycle when the scene at the target clips
//    (halve, brighten back, clip again); as a ceiling from the highlight level it settles
//    with the highlights just below full scale instead;
//  - the step and damping are the simulator's (x8, 0.8): on a linear sensor the log error
//    shrinks to (1 - damping) of itself per frame (monotone: no overshoot for damping <= 1),
//    so a factor-2 error is inside the band after 2 frames, and a black or clipped frame
//    (the mean says little) recovers by x8^0.8 = 5.3 per frame (a clipped one by its own
//    rule: its mean, at most full scale, would ask for only target / 1 = x0.53).
// The stripe's rules (issue 24, docs/design.md §6 "The exposure loop"): the metering also
// measures the stripe per row (MeterStripe: peak P, background B, clipped rows, width);
// on laser-on frames that found it the darker of the rules above and
//   r_stripe = clamp(stripe_target / P, 1 / max_step, max_step) ^ damping
//              (1 inside the deadband around stripe_target; 1 / 2 while > 5 % of rows clip)
// applies, but no darkening rule takes B below min_background (r >= min_background / B:
// the motion match needs texture). A stripe still too bright at that floor is dimmed where
// the backend can set the laser power L (the simulator): L' = L * q with
//   r * (B + q * (P - B)) = stripe_target,   q in [1 / max_step, 1], damped,
// and L rises back by the same law (up to 1, the configured power) while B is above the
// floor and P below the band.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "core/base/config_schema.hpp"

namespace roughscan::core {

struct ExposureControlConfig {
  bool enabled{true};
  double target{0.45};          // wanted metered mean level, fraction of full scale
  double deadband{0.1};         // hold while |mean / target - 1| < deadband
  double damping{0.8};          // exponent of the per-frame correction, (0, 1]
  double max_step{8.0};         // largest factor on the total exposure per frame
  double max_saturated{0.01};   // fraction of metered samples allowed at full scale
  double min_exposure_s{1e-6};  // shortest shutter time
  double max_exposure_s{0.0};   // longest shutter time; 0: one frame period (always capped there)
  double min_gain{1.0};
  double max_gain{16.0};
  // The stripe's rules (issue 24, docs/design.md §2): laser-on frames where the meter
  // finds the stripe (MeterStripe) keep its peak at `stripe_target` and may darken the
  // background down to `min_background` for it; below that the laser is dimmed instead,
  // where the backend can set its power.
  bool stripe_control{true};
  double stripe_target{0.8};     // wanted stripe peak level, fraction of full scale
  double min_background{0.06};   // darkest background the stripe rule may set (motion match)
  double min_laser_power{0.01};  // lowest laser power, fraction of sensor.laser.power_mw

  template <class V>
  void VisitFields(V& v) {
    v.Field("enabled", enabled,
            {.doc = "run the automatic exposure/gain loop; false: exposure_s and gain stay"});
    v.Field("target", target,
            {.doc = "wanted metered mean level, fraction of full scale", .min = 0.01, .max = 0.99});
    v.Field(
        "deadband", deadband,
        {.doc = "relative tolerance around the target before the loop acts", .min = 0, .max = 0.5});
    v.Field(
        "damping", damping,
        {.doc = "exponent of the per-frame correction", .min = 0, .min_exclusive = true, .max = 1});
    v.Field("max_step", max_step,
            {.doc = "largest factor on exposure x gain per frame", .min = 1.01, .max = 100});
    v.Field("max_saturated", max_saturated,
            {.doc = "fraction of metered samples allowed at full scale (glare, a clipped stripe)",
             .min = 0,
             .max = 1});
    v.Field("min_exposure_s", min_exposure_s,
            {.doc = "shortest shutter time", .unit = "s", .min = 1e-7, .max = 10});
    v.Field("max_exposure_s", max_exposure_s,
            {.doc = "longest shutter time (motion blur); 0: one frame period",
             .unit = "s",
             .min = 0,
             .max = 10});
    v.Field("min_gain", min_gain, {.doc = "lowest gain factor", .min = 1, .max = 64});
    v.Field("max_gain", max_gain, {.doc = "highest gain factor", .min = 1, .max = 64});
    v.Field("stripe_control", stripe_control,
            {.doc = "laser-on frames keep the stripe's peak at stripe_target (darkening the "
                    "background, then dimming a settable laser); false: the mean target only"});
    v.Field("stripe_target", stripe_target,
            {.doc = "wanted stripe peak level (the margin below clipping), fraction of full scale",
             .min = 0.1,
             .max = 0.98});
    v.Field("min_background", min_background,
            {.doc = "darkest background (the stripe rows' median) the stripe rule may set, "
                    "fraction of full scale (the motion match needs texture); below it a "
                    "settable laser is dimmed",
             .min = 0,
             .max = 0.9});
    v.Field("min_laser_power", min_laser_power,
            {.doc = "lowest laser power the loop may set, fraction of sensor.laser.power_mw",
             .min = 0.001,
             .max = 1});
  }
  // Cross-field rules; throws core::ConfigError naming the key (relative to this section).
  void Validate() const;
};

// What the controller is fed per frame (levels as fractions of full scale).
struct ExposureMeasurement {
  double mean_level = 0.0;          // mean of the metered samples
  double saturated_fraction = 0.0;  // metered samples at full scale
  double highlight_level = 0.0;     // all but the brightest max_saturated fraction are <= this
  // The frame was taken with the laser on: its highlights (the stripe, glare on it) are
  // protected by the ceiling and the saturation step. A laser-off frame (the survey's
  // colour views, which look up to the horizon and its bright sky) has no stripe to
  // protect: the loop then holds the mean target only, so the ground keeps its colour.
  bool laser_on = true;
  // The stripe, per row of the frame (MeterStripe): in each row the brightest metered
  // sample is the row's peak and the row's median its background; the row has a stripe
  // when the peak stands kStripeRowContrast robust standard deviations above the median,
  // (with red and another channel metered, the peak and its contrast are those of the
  // laser's colour, red minus the other channels: core/measure/laser_colour.hpp),
  // or, clipped at full scale in a line-like run (2 px to a tenth of the row), 2 of them:
  // the clipped top hides the rest of its height (a sunlit, strongly textured ground).
  double stripe_rows = 0.0;            // fraction of rows with a stripe
  double stripe_peak_level = 0.0;      // 90th percentile of those rows' peaks
  double stripe_saturated_rows = 0.0;  // fraction of those rows whose peak is at full scale
  double stripe_width_px = 0.0;        // median width at half height above the background
  double background_level = 0.0;       // median of the stripe rows' medians
  double stripe_contrast = 0.0;        // median over all rows of (peak - median) / spread
};

// What the next frame is taken with.
struct ExposureSetting {
  double exposure_s = 0.005;
  double gain = 1.0;
  double laser_power = 1.0;  // fraction of the configured laser power (sensor.laser.power_mw)
};

// A row has a stripe when its peak stands this many robust standard deviations
// (1.4826 x the median absolute deviation, plus 1 DN) above its median (2 of them when the
// peak is clipped in a line-like run: ExposureMeasurement).
inline constexpr double kStripeRowContrast = 6.0;

// Which code meters a frame; both give the same measurement, bit for bit (a test checks it).
// kBest: one pass over the frame with AVX2 where the processor has it (checked at run time),
// the row's values as bytes and its medians by bisection on vector counts, the frame's
// levels counted only above a bound of the highlight level that is checked on the frame;
// kReference: the definitions, one pixel at a time, every level counted.
enum class MeterKernel { kBest, kReference };

// Fills the stripe fields of `m` from an 8-bit BGR frame over the channels flagged in
// `metered_rgb` (a pixel's value is its brightest metered channel).
void MeterStripe(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb, ExposureMeasurement& m,
                 MeterKernel kernel = MeterKernel::kBest);

// Counts of the 8-bit levels of the metered samples; MeterFrame fills one from an image,
// the simulator from its noiseless prediction.
struct LevelHistogram {
  std::array<std::uint64_t, 256> count{};
  std::uint64_t total = 0;
  double sum = 0.0;  // sum of the levels (DN), for the exact mean
  // One sample of `level_dn` in [0, 255]; counted in the nearest level, summed exactly.
  void Add(double level_dn) {
    ++count[static_cast<std::size_t>(level_dn + 0.5)];
    ++total;
    sum += level_dn;
  }
};

// The measurement of a histogram; `highlight_fraction` is the controller's max_saturated.
// A sample is saturated at 255 DN.
ExposureMeasurement MeasureLevels(const LevelHistogram& histogram, double highlight_fraction);

// Meters an 8-bit BGR frame over the channels flagged in `metered_rgb` (R, G, B): the
// levels (MeasureLevels) and the stripe (MeterStripe).
ExposureMeasurement MeterFrame(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                               double highlight_fraction, MeterKernel kernel = MeterKernel::kBest);

// Channels (R, G, B) that carry an image in `bgr`: a channel whose mean is below
// `dark_fraction` of the brightest channel's is left out (what the simulator decides from
// its optics; a real camera decides from the frame).
std::array<bool, 3> ImageChannels(const cv::Mat& bgr, double dark_fraction = 0.1);

class ExposureController {
 public:
  // The highlight ceiling: the loop keeps the highlight level at or below this fraction
  // of full scale (a margin below clipping for the next frame's change of scene).
  static constexpr double kHighlightCeiling = 0.95;

  // `frame_period_s` caps the shutter (a frame cannot expose longer than its period).
  // `laser_power_settable`: the backend sets ExposureSetting::laser_power (the simulated
  // laser); otherwise the loop leaves it at 1.
  ExposureController(const ExposureControlConfig& config, double frame_period_s,
                     bool laser_power_settable = false);

  // The setting for the next frame, from the measurement of the frame just taken with
  // `taken_with`. With the loop disabled, returns `taken_with` unchanged.
  ExposureSetting Update(const ExposureMeasurement& measurement, const ExposureSetting& taken_with);

  // `setting` moved into the limits (the split of its total exposure, shutter first).
  ExposureSetting Limit(const ExposureSetting& setting) const;

  const ExposureControlConfig& config() const { return config_; }
  double max_exposure_s() const { return max_exposure_s_; }
  bool tracking() const { return tracking_; }

 private:
  ExposureSetting Split(double total) const;
  // The stripe's rules apply: stripe control on, a laser-on frame, the stripe found.
  bool StripeActive(const ExposureMeasurement& m) const;
  // The darkening bound on the exposure factor: `r_dark` (the highlight rules) and, on
  // laser-on frames that found the stripe, the stripe's, held at the background floor;
  // sets `floored` when the floor stopped them.
  double StripeBound(const ExposureMeasurement& m, double r_dark, bool& floored) const;
  // The laser power for the next frame, after the exposure factor `r`.
  double NextLaserPower(const ExposureMeasurement& m, double power, double r, bool floored) const;

  ExposureControlConfig config_;
  double max_exposure_s_;
  bool laser_power_settable_ = false;
  bool tracking_ = false;  // outside the deadband: stepping until within deadband / 4
};

}  // namespace roughscan::core
