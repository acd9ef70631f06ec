#include "core/measure/exposure_control.hpp"

#include <algorithm>
#include <cmath>

namespace roughscan::core {

namespace {

// The darkening step while more samples clip than allowed (the highlight is then unknown).
constexpr double kSaturatedStep = 0.5;
// Levels below this (DN) are read as this, so a black frame asks for the largest step.
constexpr double kDarkestMeanDn = 0.5;

std::string Number(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

void ExposureControlConfig::Validate() const {
  if (max_exposure_s > 0 && min_exposure_s > max_exposure_s)
    throw ConfigError("min_exposure_s", "must be <= max_exposure_s (" + Number(max_exposure_s) +
                                            "), got " + Number(min_exposure_s));
  if (min_gain > max_gain)
    throw ConfigError("min_gain",
                      "must be <= max_gain (" + Number(max_gain) + "), got " + Number(min_gain));
}

ExposureMeasurement MeasureLevels(const LevelHistogram& h, double highlight_fraction) {
  ExposureMeasurement m;
  if (h.total == 0) return m;
  const double n = static_cast<double>(h.total);
  m.mean_level = h.sum / (255.0 * n);
  m.saturated_fraction = static_cast<double>(h.count[255]) / n;
  // Highlight: walk down from full scale until more than the allowed fraction is above.
  const double allowed = highlight_fraction * n;
  std::uint64_t above = 0;
  int level = 255;
  for (; level > 0; --level) {
    if (static_cast<double>(above + h.count[level]) > allowed) break;
    above += h.count[level];
  }
  m.highlight_level = level / 255.0;
  return m;
}

ExposureMeasurement MeterFrame(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                               double highlight_fraction) {
  LevelHistogram h;
  if (bgr.empty() || bgr.type() != CV_8UC3) return {};
  // Every pixel; BGR order in memory, so channel c (R, G, B) is at 2 - c.
  for (int r = 0; r < bgr.rows; ++r) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    for (int col = 0; col < bgr.cols; ++col)
      for (int c = 0; c < 3; ++c)
        if (metered_rgb[c]) h.Add(row[col][2 - c]);
  }
  return MeasureLevels(h, highlight_fraction);
}

std::array<bool, 3> ImageChannels(const cv::Mat& bgr, double dark_fraction) {
  std::array<bool, 3> metered{true, true, true};
  if (bgr.empty() || bgr.type() != CV_8UC3) return metered;
  const cv::Scalar mean = cv::mean(bgr);  // B, G, R
  const double strongest = std::max({mean[0], mean[1], mean[2]});
  if (strongest <= 0) return metered;
  for (int c = 0; c < 3; ++c) metered[c] = mean[2 - c] >= dark_fraction * strongest;
  return metered;
}

ExposureController::ExposureController(const ExposureControlConfig& config, double frame_period_s)
    : config_(config),
      max_exposure_s_(config.max_exposure_s > 0 ? std::min(config.max_exposure_s, frame_period_s)
                                                : frame_period_s) {
  max_exposure_s_ = std::max(max_exposure_s_, config_.min_exposure_s);
}

ExposureSetting ExposureController::Split(double total) const {
  // Shutter first (gain adds noise), then gain.
  ExposureSetting s;
  s.exposure_s = std::clamp(total / config_.min_gain, config_.min_exposure_s, max_exposure_s_);
  s.gain = std::clamp(total / s.exposure_s, config_.min_gain, config_.max_gain);
  return s;
}

ExposureSetting ExposureController::Limit(const ExposureSetting& setting) const {
  return Split(setting.exposure_s * setting.gain);
}

ExposureSetting ExposureController::Update(const ExposureMeasurement& m,
                                           const ExposureSetting& taken_with) {
  if (!config_.enabled) return taken_with;
  // The correction towards the target, damped and bounded.
  const double mean = std::max(m.mean_level, kDarkestMeanDn / 255.0);
  const double r_mean = std::pow(
      std::clamp(config_.target / mean, 1.0 / config_.max_step, config_.max_step), config_.damping);
  // The ceiling: the highlight level must stay at or below kHighlightCeiling; while more
  // samples clip than allowed, darken by a fixed step.
  // Laser-off frames have no stripe whose highlights need protecting (ExposureMeasurement).
  const bool saturated = m.laser_on && m.saturated_fraction > config_.max_saturated;
  const double r_high = m.laser_on && m.highlight_level > 0 ? kHighlightCeiling / m.highlight_level
                                                            : config_.max_step;
  double r = std::min(r_mean, r_high);
  if (saturated) r = std::min(r, kSaturatedStep);

  // Hold inside the deadband (when the highlights allow it); once outside, track until the
  // step left is below deadband / 4.
  if (!tracking_) {
    const bool in_band = std::abs(m.mean_level / config_.target - 1.0) < config_.deadband;
    if (in_band && !saturated && r_high >= 1.0) return taken_with;
    tracking_ = true;
  }
  if (!saturated && std::abs(std::log(r)) < std::log1p(0.25 * config_.deadband)) {
    tracking_ = false;
    return taken_with;
  }
  // Scale the total exposure and split it; at a limit the setting stays.
  const double total = std::max(taken_with.exposure_s, config_.min_exposure_s) *
                       std::max(taken_with.gain, config_.min_gain) * r;
  return Split(total);
}

}  // namespace roughscan::core
