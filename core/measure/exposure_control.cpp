#include "core/measure/exposure_control.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/measure/laser_colour.hpp"

namespace roughscan::core {

namespace {

// The darkening step while more samples clip than allowed (the highlight is then unknown).
constexpr double kSaturatedStep = 0.5;
// Levels below this (DN) are read as this, so a black frame asks for the largest step.
constexpr double kDarkestMeanDn = 0.5;
// More than this fraction of the samples at full scale: the frame is clipped (its median
// is), and its mean is only a lower bound of the level; it asks for the largest darkening
// step, as a black frame asks for the largest brightening one. Above 1/2, so that a mean at
// any target below 1/2 leaves the rule (a mean at the target bounds the clipped fraction).
constexpr double kClippedFrameFraction = 0.5;
// The stripe rules act when the meter found the stripe on at least this fraction of rows.
constexpr double kMinStripeRows = 0.2;
// More stripe rows than this clipped: the stripe's peak is unknown; darken by kSaturatedStep.
constexpr double kMaxSaturatedStripeRows = 0.05;
// The percentile of the stripe rows' peaks the stripe target holds.
constexpr double kStripePeakQuantile = 0.9;
// A clipped peak hides how far the stripe stands above the background: a row whose peak
// is at full scale is a stripe row already at this contrast, when the clipped run around
// the peak is line-like — at least kMinClippedRunPx and at most kMaxClippedRunFraction of
// the row wide (a sunlit patch that clips is wider; a single hot grain narrower).
constexpr double kClippedRowContrast = 2.0;
constexpr int kMinClippedRunPx = 2;
constexpr double kMaxClippedRunFraction = 0.1;

// The q-quantile of `v` (nearest rank); 0 when empty. Reorders `v`.
double Quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// Counts of a row's 8-bit levels, and their nearest-rank q-quantile: the value Quantile
// gives on the same samples, in one pass over the row instead of a selection (MeterStripe
// takes three medians per row: 35 ms of a 1280 x 960 frame with nth_element).
using LevelCounts = std::array<int, 256>;

// Counts the whole levels 0..255 of `v` into `counts`, in four interleaved tables so that
// a run of one level does not serialise on one counter.
void CountLevels(const std::vector<double>& v, std::array<LevelCounts, 4>& parts,
                 LevelCounts& counts) {
  for (LevelCounts& part : parts) part.fill(0);
  const std::size_t n = v.size(), n4 = n - n % 4;
  for (std::size_t i = 0; i < n4; i += 4) {
    ++parts[0][static_cast<std::size_t>(v[i])];
    ++parts[1][static_cast<std::size_t>(v[i + 1])];
    ++parts[2][static_cast<std::size_t>(v[i + 2])];
    ++parts[3][static_cast<std::size_t>(v[i + 3])];
  }
  for (std::size_t i = n4; i < n; ++i) ++parts[0][static_cast<std::size_t>(v[i])];
  for (std::size_t l = 0; l < 256; ++l)
    counts[l] = parts[0][l] + parts[1][l] + parts[2][l] + parts[3][l];
}

int LevelQuantile(const LevelCounts& counts, int n, double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(n - 1) + 0.5);
  std::ptrdiff_t seen = 0;
  for (int level = 0; level < 256; ++level) {
    seen += counts[static_cast<std::size_t>(level)];
    if (seen > k) return level;
  }
  return 255;
}

// Whether the row's peak at `at` is clipped (full scale) in a line-like run: the run of
// full-scale samples around it spans kMinClippedRunPx .. kMaxClippedRunFraction of the row.
bool ClippedLine(const std::vector<double>& value, std::size_t at) {
  if (value[at] < 255.0) return false;
  std::size_t lo = at, hi = at;
  while (lo > 0 && value[lo - 1] >= 255.0) --lo;
  while (hi + 1 < value.size() && value[hi + 1] >= 255.0) ++hi;
  const double run = static_cast<double>(hi - lo + 1);
  return run >= kMinClippedRunPx &&
         run <= kMaxClippedRunFraction * static_cast<double>(value.size());
}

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
  // Every pixel; BGR order in memory, so channel c (R, G, B) is at byte 2 - c. Each
  // metered channel counts into a table of its own (no store-to-load chain between them);
  // the levels are whole, so the sum of count x level is LevelHistogram::Add's exact sum.
  std::array<std::array<std::uint32_t, 256>, 3> counts{};
  for (int r = 0; r < bgr.rows; ++r) {
    const unsigned char* row = bgr.ptr<unsigned char>(r);
    for (int c = 0; c < 3; ++c) {
      if (!metered_rgb[c]) continue;
      std::array<std::uint32_t, 256>& table = counts[static_cast<std::size_t>(c)];
      const unsigned char* p = row + (2 - c);
      for (int col = 0; col < bgr.cols; ++col) ++table[p[3 * col]];
    }
  }
  for (int level = 0; level < 256; ++level) {
    const auto l = static_cast<std::size_t>(level);
    const std::uint64_t n = std::uint64_t{counts[0][l]} + counts[1][l] + counts[2][l];
    h.count[l] = n;
    h.total += n;
    h.sum += static_cast<double>(n) * level;
  }
  ExposureMeasurement m = MeasureLevels(h, highlight_fraction);
  MeterStripe(bgr, metered_rgb, m);
  return m;
}

void MeterStripe(const cv::Mat& bgr, const std::array<bool, 3>& metered_rgb,
                 ExposureMeasurement& m) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols < 3) return;
  std::vector<double> value(static_cast<std::size_t>(bgr.cols)), colour;
  std::vector<double> peaks, widths, backgrounds, contrasts;
  LevelCounts value_counts{}, located_counts{}, deviation_counts{};
  std::array<LevelCounts, 4> parts{};
  // The metered channels (R, G, B) as masks of a pixel's bytes: 0 leaves a channel out.
  const std::array<int, 3> mask = {metered_rgb[0] ? 0xff : 0, metered_rgb[1] ? 0xff : 0,
                                   metered_rgb[2] ? 0xff : 0};
  int saturated_rows = 0;
  // With red and another channel metered, the stripe is located by the laser's colour
  // (core/measure/laser_colour.hpp: sunlit texture can outshine it); else by brightness.
  const bool by_colour = LaserColourMetered(metered_rgb);
  for (int r = 0; r < bgr.rows; ++r) {
    // The row's values: each pixel's brightest metered channel (DN).
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b& px = row[col];
      const int v = std::max({px[2] & mask[0], px[1] & mask[1], px[0] & mask[2]});
      value[static_cast<std::size_t>(col)] = v;
    }
    if (by_colour) LaserColourRow(row, bgr.cols, metered_rgb, colour);
    const std::vector<double>& located = by_colour ? colour : value;
    // Contrast of the located signal's peak: (peak - median) / spread, spread = 1.4826 *
    // median |s - median| + 1 DN (a flat row); the background is the brightness median.
    // Both signals are whole levels 0..255, so the medians come from their counts.
    const int n = bgr.cols;
    CountLevels(value, parts, value_counts);
    if (by_colour) CountLevels(located, parts, located_counts);
    const LevelCounts& counts = by_colour ? located_counts : value_counts;
    const int located_median = LevelQuantile(counts, n, 0.5);
    deviation_counts.fill(0);
    for (int level = 0; level < 256; ++level)
      deviation_counts[static_cast<std::size_t>(std::abs(level - located_median))] +=
          counts[static_cast<std::size_t>(level)];
    const double spread = 1.4826 * LevelQuantile(deviation_counts, n, 0.5) + 1.0;
    const auto at = std::max_element(located.begin(), located.end()) - located.begin();
    const double contrast = (located[static_cast<std::size_t>(at)] - located_median) / spread;
    const double peak = value[static_cast<std::size_t>(at)];
    const double median = by_colour ? LevelQuantile(value_counts, n, 0.5) : located_median;
    contrasts.push_back(contrast);
    if (by_colour && !LaserRed(row[at], metered_rgb)) continue;
    if (contrast < kStripeRowContrast &&
        !(contrast >= kClippedRowContrast && ClippedLine(value, static_cast<std::size_t>(at))))
      continue;
    // A stripe row: its peak, background and width at half height above the background.
    const double half = 0.5 * (peak + median);
    std::ptrdiff_t lo = at, hi = at;
    while (lo > 0 && value[static_cast<std::size_t>(lo - 1)] > half) --lo;
    while (hi + 1 < bgr.cols && value[static_cast<std::size_t>(hi + 1)] > half) ++hi;
    peaks.push_back(peak / 255.0);
    backgrounds.push_back(median / 255.0);
    widths.push_back(static_cast<double>(hi - lo + 1));
    if (peak >= 255.0) ++saturated_rows;
  }
  const double rows = std::max(bgr.rows, 1);
  m.stripe_rows = static_cast<double>(peaks.size()) / rows;
  m.stripe_saturated_rows =
      peaks.empty() ? 0.0 : static_cast<double>(saturated_rows) / static_cast<double>(peaks.size());
  m.stripe_peak_level = Quantile(peaks, kStripePeakQuantile);
  m.stripe_width_px = Quantile(widths, 0.5);
  m.background_level = Quantile(backgrounds, 0.5);
  m.stripe_contrast = Quantile(contrasts, 0.5);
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

ExposureController::ExposureController(const ExposureControlConfig& config, double frame_period_s,
                                       bool laser_power_settable)
    : config_(config),
      max_exposure_s_(config.max_exposure_s > 0 ? std::min(config.max_exposure_s, frame_period_s)
                                                : frame_period_s),
      laser_power_settable_(laser_power_settable) {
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
  ExposureSetting s = Split(setting.exposure_s * setting.gain);
  s.laser_power =
      laser_power_settable_ ? std::clamp(setting.laser_power, config_.min_laser_power, 1.0) : 1.0;
  return s;
}

bool ExposureController::StripeActive(const ExposureMeasurement& m) const {
  return config_.stripe_control && m.laser_on && m.stripe_rows >= kMinStripeRows;
}

double ExposureController::StripeBound(const ExposureMeasurement& m, double r_dark,
                                       bool& floored) const {
  floored = false;
  if (!StripeActive(m)) return r_dark;
  // Towards the stripe target, outside a deadband around it (the peak then holds); halving
  // while too many stripe rows clip (their peak is unknown).
  double r = 1.0;
  const double peak = std::max(m.stripe_peak_level, kDarkestMeanDn / 255.0);
  if (m.stripe_saturated_rows > kMaxSaturatedStripeRows)
    r = kSaturatedStep;
  else if (std::abs(peak / config_.stripe_target - 1.0) >= config_.deadband)
    r = std::pow(std::clamp(config_.stripe_target / peak, 1.0 / config_.max_step, config_.max_step),
                 config_.damping);
  r = std::min(r, r_dark);
  // The floor: the stripe and the highlight rules may darken the background (the stripe
  // rows' median, which the stripe itself does not lift) down to min_background, no
  // further.
  const double r_floor =
      config_.min_background / std::max(m.background_level, kDarkestMeanDn / 255.0);
  if (r < r_floor) {
    floored = true;
    r = std::max(r_floor, std::min(r, 1.0));
  }
  return r;
}

double ExposureController::NextLaserPower(const ExposureMeasurement& m, double power, double r,
                                          bool floored) const {
  if (!laser_power_settable_ || !config_.stripe_control || !m.laser_on) return power;
  // Laser-on frame without a stripe: back towards full power.
  double q = 1.0;
  if (!StripeActive(m)) {
    q = std::pow(config_.max_step, config_.damping);
  } else if (m.stripe_saturated_rows > kMaxSaturatedStripeRows) {
    // The stripe clips: dim it when the background cannot go darker.
    q = floored ? kSaturatedStep : 1.0;
  } else {
    // The power that puts the peak at the target after the exposure step r: the peak is
    // the background plus the laser's part, which scales with both:
    //   peak' = r * (background + q * (peak - background)) = stripe_target.
    const double bg = m.background_level * r;
    const double laser = std::max(m.stripe_peak_level - m.background_level, 1.0 / 255.0) * r;
    const double wanted =
        std::clamp((config_.stripe_target - bg) / laser, 1.0 / config_.max_step, config_.max_step);
    const double peak_after = bg + laser;
    // Dimmer only at the floor; brighter only while below full power and below the band.
    if (floored && wanted < 1.0) q = std::pow(wanted, config_.damping);
    if (!floored && power < 1.0 && peak_after < config_.stripe_target * (1.0 - config_.deadband))
      q = std::pow(std::max(wanted, 1.0), config_.damping);
  }
  if (std::abs(std::log(q)) < std::log1p(0.25 * config_.deadband)) return power;
  return std::clamp(power * q, config_.min_laser_power, 1.0);
}

ExposureSetting ExposureController::Update(const ExposureMeasurement& m,
                                           const ExposureSetting& taken_with) {
  if (!config_.enabled) return taken_with;
  // The correction towards the target, damped and bounded.
  const double mean = std::max(m.mean_level, kDarkestMeanDn / 255.0);
  double r_mean = std::pow(
      std::clamp(config_.target / mean, 1.0 / config_.max_step, config_.max_step), config_.damping);
  // A clipped frame (laser on or off: the survey's view after the filter swings out) is
  // darkened by the largest step; its mean would ask for only target / 1 (x0.53 per frame).
  if (m.saturated_fraction > kClippedFrameFraction && m.mean_level > config_.target)
    r_mean = std::pow(1.0 / config_.max_step, config_.damping);
  // The ceiling: the highlight level must stay at or below kHighlightCeiling; while more
  // samples clip than allowed, darken by a fixed step.
  // Laser-off frames have no stripe whose highlights need protecting (ExposureMeasurement).
  const bool saturated = m.laser_on && m.saturated_fraction > config_.max_saturated;
  const double r_high = m.laser_on && m.highlight_level > 0 ? kHighlightCeiling / m.highlight_level
                                                            : config_.max_step;
  // The darkening bound of the highlights and of the stripe (laser-on frames that found
  // it), down to the background floor; a floored bound no longer counts as saturated.
  double r_dark = r_high;
  if (saturated) r_dark = std::min(r_dark, kSaturatedStep);
  bool floored = false;
  const double r_stripe = StripeBound(m, r_dark, floored);
  const bool clipping = saturated && !floored;
  const double r = std::min(r_mean, r_stripe);

  // Hold inside the deadband (when the highlights and the stripe allow it: a stripe at its
  // target holds a mean below its target); once outside, track until the step left is
  // below deadband / 4.
  bool hold = false;
  if (!tracking_) {
    const bool in_band = std::abs(m.mean_level / config_.target - 1.0) < config_.deadband;
    const bool stripe_holds = StripeActive(m) && r_stripe == 1.0 && r_mean >= 1.0;
    hold =
        !clipping && r_stripe >= 1.0 && ((in_band && (r_high >= 1.0 || floored)) || stripe_holds);
    tracking_ = !hold;
  }
  if (!hold && !clipping && std::abs(std::log(r)) < std::log1p(0.25 * config_.deadband)) {
    tracking_ = false;
    hold = true;
  }
  // Scale the total exposure and split it (at a limit the setting stays); the laser power
  // follows the step taken.
  ExposureSetting next = taken_with;
  if (!hold)
    next = Split(std::max(taken_with.exposure_s, config_.min_exposure_s) *
                 std::max(taken_with.gain, config_.min_gain) * r);
  next.laser_power = NextLaserPower(m, taken_with.laser_power, hold ? 1.0 : r, floored);
  return next;
}

}  // namespace roughscan::core
