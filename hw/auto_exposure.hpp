// The automatic shutter/gain adjustment of the paper (§2.2: "camera shutter speed and gain
// were adjusted automatically by the computer"), run by our code rather than by the
// camera (V4L2 auto modes differ across drivers and would also chase the laser stripe).
//
// Metering: the mean of the green channel (the 650 nm stripe barely reaches green, so the
// stripe does not drive the loop) and the fraction of saturated pixels. Control: the total
// exposure E = exposure_s * gain is scaled by (target / measured)^damping per frame,
// clamped to a factor of 4; the shutter takes E up to max_exposure_s (motion blur limit),
// gain takes the rest. Noise is lowest with gain 1, so gain rises only when the shutter
// is at its limit, and falls first when the scene brightens.
#pragma once

#include <opencv2/core.hpp>

#include "core/base/config_schema.hpp"

namespace roughscan::hw {

struct AutoExposureConfig {
  bool enabled{true};
  double target_level{0.40};   // wanted mean green level, fraction of full scale
  double deadband{0.04};       // no change while |level - target| < deadband
  double damping{0.6};         // exponent of the correction per frame (0..1]
  double max_saturated{0.01};  // above this fraction of saturated pixels, darken
  double min_exposure_s{50e-6};
  double max_exposure_s{0.02};  // 20 ms: 2 mm of blur at 0.1 m/s
  double min_gain{1.0};
  double max_gain{16.0};

  template <class V>
  void VisitFields(V& v) {
    v.Field("enabled", enabled, {.doc = "run roughscan's own exposure/gain loop"});
    v.Field("target_level", target_level,
            {.doc = "wanted mean green level (fraction of full scale)", .min = 0.05, .max = 0.95});
    v.Field("deadband", deadband,
            {.doc = "tolerance around the target before adjusting", .min = 0, .max = 0.5});
    v.Field(
        "damping", damping,
        {.doc = "exponent of the per-frame correction", .min = 0, .min_exclusive = true, .max = 1});
    v.Field(
        "max_saturated", max_saturated,
        {.doc = "fraction of saturated pixels above which the loop darkens", .min = 0, .max = 1});
    v.Field(
        "min_exposure_s", min_exposure_s,
        {.doc = "shortest shutter time", .unit = "s", .min = 0, .min_exclusive = true, .max = 1});
    v.Field("max_exposure_s", max_exposure_s,
            {.doc = "longest shutter time (motion blur limit)",
             .unit = "s",
             .min = 0,
             .min_exclusive = true,
             .max = 1});
    v.Field("min_gain", min_gain,
            {.doc = "lowest gain factor", .min = 0, .min_exclusive = true, .max = 1000});
    v.Field("max_gain", max_gain,
            {.doc = "highest gain factor", .min = 0, .min_exclusive = true, .max = 1000});
  }
  void Validate(const std::string& prefix) const;  // throws core::ConfigError
};

struct Metering {
  double mean_level = 0.0;  // mean green / 255
  double saturated_fraction = 0.0;
};

// Measures a BGR 8-bit image (every 2nd pixel of every 2nd row: plenty for a mean).
Metering Meter(const cv::Mat& bgr);

class AutoExposure {
 public:
  explicit AutoExposure(AutoExposureConfig config);
  // Updates exposure_s and gain from the image just taken with them; returns true when
  // they changed.
  bool Update(const cv::Mat& bgr, double& exposure_s, double& gain) const;
  // The pure control law on a metering.
  bool Update(const Metering& m, double& exposure_s, double& gain) const;
  const AutoExposureConfig& config() const { return config_; }

 private:
  AutoExposureConfig config_;
};

}  // namespace roughscan::hw
