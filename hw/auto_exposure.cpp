#include "hw/auto_exposure.hpp"

#include <algorithm>
#include <cmath>

namespace roughscan::hw {

void AutoExposureConfig::Validate(const std::string& prefix) const {
  if (min_exposure_s > max_exposure_s)
    throw core::ConfigError(prefix + "min_exposure_s",
                            "must be <= max_exposure_s (" + std::to_string(max_exposure_s) +
                                "), got " + std::to_string(min_exposure_s));
  if (min_gain > max_gain)
    throw core::ConfigError(
        prefix + "min_gain",
        "must be <= max_gain (" + std::to_string(max_gain) + "), got " + std::to_string(min_gain));
}

Metering Meter(const cv::Mat& bgr) {
  Metering m;
  if (bgr.empty() || bgr.type() != CV_8UC3) return m;
  double sum = 0.0;
  std::size_t n = 0, saturated = 0;
  for (int r = 0; r < bgr.rows; r += 2) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < bgr.cols; c += 2) {
      const cv::Vec3b& p = row[c];
      sum += p[1];
      if (p[0] >= 254 || p[1] >= 254 || p[2] >= 254) ++saturated;
      ++n;
    }
  }
  m.mean_level = sum / (255.0 * static_cast<double>(n));
  m.saturated_fraction = static_cast<double>(saturated) / static_cast<double>(n);
  return m;
}

AutoExposure::AutoExposure(AutoExposureConfig config) : config_(config) {}

bool AutoExposure::Update(const cv::Mat& bgr, double& exposure_s, double& gain) const {
  return Update(Meter(bgr), exposure_s, gain);
}

bool AutoExposure::Update(const Metering& m, double& exposure_s, double& gain) const {
  if (!config_.enabled) return false;
  // Correction factor: towards the target level; halve when too many pixels clip.
  double ratio;
  if (m.saturated_fraction > config_.max_saturated) {
    ratio = 0.5;
  } else if (std::abs(m.mean_level - config_.target_level) < config_.deadband) {
    return false;
  } else {
    ratio = config_.target_level / std::max(m.mean_level, 1.0 / 255.0);
    ratio = std::pow(std::clamp(ratio, 0.25, 4.0), config_.damping);
  }
  // Split the wanted total exposure: shutter first, then gain.
  const double total =
      std::max(exposure_s, config_.min_exposure_s) * std::max(gain, config_.min_gain) * ratio;
  const double new_exposure =
      std::clamp(total / config_.min_gain, config_.min_exposure_s, config_.max_exposure_s);
  const double new_gain = std::clamp(total / new_exposure, config_.min_gain, config_.max_gain);
  const bool changed = std::abs(new_exposure - exposure_s) > 1e-3 * exposure_s ||
                       std::abs(new_gain - gain) > 1e-3 * gain;
  exposure_s = new_exposure;
  gain = new_gain;
  return changed;
}

}  // namespace roughscan::hw
