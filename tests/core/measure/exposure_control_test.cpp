#include "core/measure/exposure_control.hpp"

#include <gtest/gtest.h>

#include "core/measure/laser_colour.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace roughscan::core {
namespace {

// A scripted camera: a linear 8-bit sensor, level = clamp(round(radiance * exposure * gain
// * 255)), grey (R = G = B), over a textured scene whose mean radiance can step. A fraction
// of `highlight_fraction` pixels is `highlight_gain` times brighter (glare, a stripe).
struct ScriptedCamera {
  std::vector<float> texture;  // per pixel factor, mean 1
  double radiance = 1000.0;    // 1/s: 1 ms of exposure at gain 1 is full scale
  int width = 160, height = 120;

  ScriptedCamera(std::uint64_t seed, double highlight_fraction = 0.0, double highlight_gain = 1.0) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.5f, 1.5f);
    std::uniform_real_distribution<double> pick(0.0, 1.0);
    texture.resize(static_cast<std::size_t>(width) * height);
    for (float& t : texture)
      t = u(rng) * static_cast<float>(pick(rng) < highlight_fraction ? highlight_gain : 1.0);
  }

  cv::Mat Take(const ExposureSetting& s) const {
    cv::Mat bgr(height, width, CV_8UC3);
    for (int r = 0; r < height; ++r)
      for (int c = 0; c < width; ++c) {
        const double v = texture[r * width + c] * radiance * s.exposure_s * s.gain * 255.0;
        const auto u = static_cast<unsigned char>(std::clamp(std::lround(v), 0L, 255L));
        bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(u, u, u);
      }
    return bgr;
  }
};

constexpr std::array<bool, 3> kAll{true, true, true};

// The loop closed on the camera: each frame is metered, the next taken with the update.
struct Loop {
  Loop(const ExposureController& c, const ExposureSetting& start) : controller(c), setting(start) {}
  ExposureController controller;
  ExposureSetting setting;
  std::vector<ExposureSetting> history;
  std::vector<ExposureMeasurement> metered;

  void Run(const ScriptedCamera& camera, int frames) {
    for (int i = 0; i < frames; ++i) {
      const ExposureMeasurement m =
          MeterFrame(camera.Take(setting), kAll, controller.config().max_saturated);
      metered.push_back(m);
      setting = controller.Update(m, setting);
      history.push_back(setting);
    }
  }
  double Total(std::size_t i) const { return history[i].exposure_s * history[i].gain; }
};

// Mean level of a frame taken with `s`.
double LevelAt(const ScriptedCamera& camera, const ExposureSetting& s) {
  return MeterFrame(camera.Take(s), kAll, 0.01).mean_level;
}

TEST(ExposureControlTest, MeterFrameMatchesTheLevelsItCounts) {
  // Half the pixels at 51 DN, half at 255 DN, in red only; green and blue dark.
  cv::Mat bgr(10, 10, CV_8UC3, cv::Scalar(0, 0, 51));
  bgr(cv::Rect(0, 0, 10, 5)).setTo(cv::Scalar(0, 0, 255));
  const std::array<bool, 3> channels = ImageChannels(bgr);
  EXPECT_TRUE(channels[0]);
  EXPECT_FALSE(channels[1]);
  EXPECT_FALSE(channels[2]);
  const ExposureMeasurement m = MeterFrame(bgr, channels, 0.01);
  EXPECT_NEAR(m.mean_level, (51.0 + 255.0) / 2 / 255.0, 1e-12);
  EXPECT_NEAR(m.saturated_fraction, 0.5, 1e-12);
  EXPECT_NEAR(m.highlight_level, 1.0, 1e-12);  // half the samples clip: the top is full scale
  // Metering all three channels counts the dark ones: a third of the samples clip.
  const ExposureMeasurement all = MeterFrame(bgr, kAll, 0.5);
  EXPECT_NEAR(all.saturated_fraction, 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(all.highlight_level, 0.0, 1e-12);  // the brightest half includes 51 DN and up
}

TEST(ExposureControlTest, HighlightLevelIsTheQuantileOfTheBrightestFraction) {
  LevelHistogram h;
  for (int i = 0; i < 990; ++i) h.Add(100.0);
  for (int i = 0; i < 10; ++i) h.Add(200.0);
  // 1 % of the samples may lie above H: exactly the 200 DN ones, so H is 100 DN.
  EXPECT_NEAR(MeasureLevels(h, 0.01).highlight_level, 100.0 / 255.0, 1e-12);
  EXPECT_NEAR(MeasureLevels(h, 0.02).highlight_level, 100.0 / 255.0, 1e-12);
  // Less than 1 %: some 200 DN samples stay below H, so H is 200 DN.
  EXPECT_NEAR(MeasureLevels(h, 0.009).highlight_level, 200.0 / 255.0, 1e-12);
  EXPECT_NEAR(MeasureLevels(h, 0.01).mean_level, (990 * 100.0 + 10 * 200.0) / 1000 / 255.0, 1e-12);
}

TEST(ExposureControlTest, SettlesOnABrightnessStepWithinFourFramesWithoutOvershoot) {
  ExposureControlConfig config;  // target 0.45, damping 0.8, deadband 10 %
  ScriptedCamera camera(1);
  Loop loop{ExposureController(config, 0.1), {0.2e-3, 1.0}};
  loop.Run(camera, 20);
  // Settled: within a quarter of the deadband of the target (hysteresis), gain 1.
  const double settled = LevelAt(camera, loop.setting);
  EXPECT_NEAR(settled, config.target, 0.25 * config.deadband * config.target + 0.005);
  EXPECT_DOUBLE_EQ(loop.setting.gain, 1.0);
  // The scene darkens by a factor 3 (a cloud): the loop settles again within 4 frames,
  // approaching from one side (the total exposure only rises), then holds still.
  camera.radiance /= 3.0;
  const std::size_t step = loop.history.size();
  loop.Run(camera, 30);
  for (std::size_t i = step + 1; i < loop.history.size(); ++i)
    EXPECT_GE(loop.Total(i), loop.Total(i - 1) * (1 - 1e-12)) << "frame " << i;
  EXPECT_NEAR(LevelAt(camera, loop.history[step + 3]), config.target,
              0.25 * config.deadband * config.target + 0.005);
  for (std::size_t i = step + 4; i < loop.history.size(); ++i)
    EXPECT_EQ(loop.Total(i), loop.Total(step + 4)) << "frame " << i;
}

TEST(ExposureControlTest, HoldsInsideTheDeadbandAndTracksOutsideIt) {
  ExposureControlConfig config;
  ExposureController controller(config, 0.1);
  const ExposureSetting s{0.01, 1.0};
  // 5 % above the target: inside the 10 % band, no change.
  ExposureMeasurement m{0.45 * 1.05, 0.0, 0.6};
  ExposureSetting next = controller.Update(m, s);
  EXPECT_EQ(next.exposure_s, s.exposure_s);
  EXPECT_FALSE(controller.tracking());
  // 20 % above: the loop darkens by (1 / 1.2)^0.8 and keeps tracking.
  m.mean_level = 0.45 * 1.2;
  next = controller.Update(m, s);
  EXPECT_NEAR(next.exposure_s, 0.01 * std::pow(1.0 / 1.2, 0.8), 1e-12);
  EXPECT_TRUE(controller.tracking());
  // Still tracking at 5 % above (hysteresis): it steps on, down to within 2.5 %.
  m.mean_level = 0.45 * 1.05;
  next = controller.Update(m, s);
  EXPECT_NEAR(next.exposure_s, 0.01 * std::pow(1.0 / 1.05, 0.8), 1e-12);
  m.mean_level = 0.45 * 1.01;
  next = controller.Update(m, s);
  EXPECT_EQ(next.exposure_s, s.exposure_s);
  EXPECT_FALSE(controller.tracking());
}

TEST(ExposureControlTest, UsesGainOnlyWhenTheShutterIsAtItsLimit) {
  ExposureControlConfig config;
  config.max_exposure_s = 0.02;
  // Dim: full scale needs 0.2 s; target 0.45 needs 0.09 s = 20 ms shutter x gain 4.5.
  ScriptedCamera camera(2);
  camera.radiance = 5.0;
  Loop loop{ExposureController(config, 0.1), {0.001, 1.0}};
  loop.Run(camera, 30);
  EXPECT_DOUBLE_EQ(loop.setting.exposure_s, 0.02);
  EXPECT_NEAR(loop.setting.gain, 4.5, 0.25 * config.deadband * 4.5 + 0.1);
  // A frame period shorter than max_exposure_s caps the shutter at the period.
  EXPECT_DOUBLE_EQ(ExposureController(config, 0.01).max_exposure_s(), 0.01);
  EXPECT_DOUBLE_EQ(ExposureController(ExposureControlConfig{}, 0.1).max_exposure_s(), 0.1);
}

TEST(ExposureControlTest, RespectsTheLimitsInTheDarkAndInGlare) {
  ExposureControlConfig config;
  config.max_exposure_s = 0.02;
  config.max_gain = 8.0;
  config.min_exposure_s = 1e-4;
  // Far too dark for any setting: shutter and gain at their limits, and held there.
  ScriptedCamera dark(3);
  dark.radiance = 0.5;
  Loop night{ExposureController(config, 0.1), {0.005, 1.0}};
  night.Run(dark, 20);
  EXPECT_DOUBLE_EQ(night.setting.exposure_s, 0.02);
  EXPECT_DOUBLE_EQ(night.setting.gain, 8.0);
  // Far too bright: the shortest shutter at gain 1.
  ScriptedCamera glare(4);
  glare.radiance = 1e6;
  Loop sun{ExposureController(config, 0.1), {0.005, 4.0}};
  sun.Run(glare, 20);
  EXPECT_DOUBLE_EQ(sun.setting.exposure_s, 1e-4);
  EXPECT_DOUBLE_EQ(sun.setting.gain, 1.0);
}

// 5 % of the pixels are 4x brighter than the rest: at the target mean they would clip
// (4 x 1.5 x 0.45 > 1). The saturation rule keeps them at or below the ceiling, and the
// loop settles there (no halve-and-brighten limit cycle) with the mean below the target.
TEST(ExposureControlTest, SaturationRuleSettlesWithTheHighlightsBelowFullScale) {
  ExposureControlConfig config;
  ScriptedCamera camera(5, 0.05, 4.0);
  Loop loop{ExposureController(config, 0.1), {2e-3, 1.0}};  // starts with most pixels clipped
  loop.Run(camera, 60);
  EXPECT_GT(loop.metered[0].saturated_fraction, 0.5);
  const ExposureMeasurement last = loop.metered.back();
  EXPECT_LE(last.saturated_fraction, config.max_saturated);
  EXPECT_LE(last.highlight_level, ExposureController::kHighlightCeiling + 1.0 / 255);
  EXPECT_LT(last.mean_level, config.target);
  // Still after settling: the last 40 frames all use the same setting.
  for (std::size_t i = 20; i < loop.history.size(); ++i)
    EXPECT_EQ(loop.Total(i), loop.Total(19)) << "frame " << i;
  // Without the rule (every sample may clip) the same scene settles at the target.
  config.max_saturated = 1.0;
  Loop free{ExposureController(config, 0.1), {2e-3, 1.0}};
  free.Run(camera, 60);
  EXPECT_NEAR(free.metered.back().mean_level, config.target, 0.03);
}

TEST(ExposureControlTest, LaserOffFramesHoldTheMeanTargetDespiteClippedHighlights) {
  // A survey view: 5 % of the scene (sky) 4x brighter than the ground. With the laser on
  // the ceiling keeps the sky unclipped and the mean low; laser off, the mean settles at
  // the target and the sky may clip (no stripe to protect).
  ExposureControlConfig config;
  ScriptedCamera camera(5, 0.05, 4.0);
  Loop loop{ExposureController(config, 0.1), {2e-3, 1.0}};
  for (int i = 0; i < 60; ++i) {
    ExposureMeasurement m =
        MeterFrame(camera.Take(loop.setting), kAll, loop.controller.config().max_saturated);
    m.laser_on = false;
    loop.metered.push_back(m);
    loop.setting = loop.controller.Update(m, loop.setting);
  }
  EXPECT_NEAR(loop.metered.back().mean_level, config.target, config.deadband * config.target);
  EXPECT_GT(loop.metered.back().saturated_fraction, config.max_saturated);
}

TEST(ExposureControlTest, AClippedFrameRecoversAsFastAsABlackOne) {
  // The survey's colour view in sun: the band-pass filter swings out for laser-off frames,
  // so the first is taken with the filtered exposure, 40x too long, and clips to white; the
  // survey keeps the view after 3 settle frames (issue 18's layout 201 learned that white
  // as the dirt's colour). A frame 40x too dark, the mirror case, for comparison.
  ExposureControlConfig config;
  ScriptedCamera camera(7);
  const double settled_s = config.target / camera.radiance;       // texture mean 1
  const double step = std::pow(config.max_step, config.damping);  // 5.28
  for (const double start : {40.0, 1.0 / 40.0}) {
    SCOPED_TRACE(start > 1 ? "clipped start" : "dark start");
    Loop loop{ExposureController(config, 0.1), {start * settled_s, 1.0}};
    std::vector<double> ratio;
    for (int i = 0; i < 4; ++i) {
      ExposureMeasurement m =
          MeterFrame(camera.Take(loop.setting), kAll, loop.controller.config().max_saturated);
      m.laser_on = false;
      loop.metered.push_back(m);
      const ExposureSetting before = loop.setting;
      loop.setting = loop.controller.Update(m, loop.setting);
      ratio.push_back(loop.setting.exposure_s / before.exposure_s);
    }
    // The first frame is all white (all black, nearly): the step is the largest, x5.3.
    if (start > 1) {
      EXPECT_EQ(loop.metered[0].saturated_fraction, 1.0);
      EXPECT_NEAR(ratio[0], 1.0 / step, 1e-9);
    } else {
      EXPECT_LT(loop.metered[0].mean_level, config.target / config.max_step);
      EXPECT_NEAR(ratio[0], step, 1e-9);
    }
    // The view kept (the 4th frame) is at the target within the deadband and clips nowhere.
    EXPECT_NEAR(loop.metered.back().mean_level, config.target, config.deadband * config.target);
    EXPECT_EQ(loop.metered.back().saturated_fraction, 0.0);
  }
}

TEST(ExposureControlTest, DisabledLoopNeverChangesAnything) {
  ExposureControlConfig config;
  config.enabled = false;
  ExposureController controller(config, 0.1);
  const ExposureSetting next = controller.Update(ExposureMeasurement{0.0, 0.0, 0.0}, {0.01, 2.0});
  EXPECT_EQ(next.exposure_s, 0.01);
  EXPECT_EQ(next.gain, 2.0);
}

TEST(ExposureControlTest, ValidateNamesTheKeyAndTheValues) {
  ExposureControlConfig config;
  config.min_gain = 4.0;
  config.max_gain = 2.0;
  try {
    config.Validate();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "min_gain");
    EXPECT_STREQ(e.what(), "key 'min_gain' must be <= max_gain (2), got 4");
  }
  config = {};
  config.min_exposure_s = 0.05;
  config.max_exposure_s = 0.01;
  EXPECT_THROW(config.Validate(), ConfigError);
  config.max_exposure_s = 0.0;  // one frame period: checked when the period is known
  EXPECT_NO_THROW(config.Validate());
}

// A scripted stripe camera: a textured background (grey, level radiance * texture * E)
// plus a laser stripe, a Gaussian across the columns (sigma 1.5 px) at a column that
// wanders with the row, of peak radiance `stripe_radiance` * laser_power on every row;
// red carries the laser, so red is the only metered channel (a band-pass filter).
struct StripeCamera {
  std::vector<float> texture;
  double radiance = 1000.0;  // background, 1/s (1 ms at gain 1 is full scale)
  double stripe_radiance = 3000.0;
  int width = 160, height = 120;

  // The texture is uniform in 1 +- texture_spread (0.2: a grey ground in the shade).
  explicit StripeCamera(std::uint64_t seed, float texture_spread = 0.2f) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(1.0f - texture_spread, 1.0f + texture_spread);
    texture.resize(static_cast<std::size_t>(width) * height);
    for (float& t : texture) t = u(rng);
  }
  double Column(int row) const { return 80.0 + 10.0 * std::sin(0.05 * row); }
  // The noiseless level (fraction of full scale, unclipped) at (row, col).
  double Level(int r, int c, const ExposureSetting& s) const {
    const double d = c - Column(r);
    const double stripe = stripe_radiance * s.laser_power * std::exp(-0.5 * d * d / (1.5 * 1.5));
    return (texture[r * width + c] * radiance + stripe) * s.exposure_s * s.gain;
  }
  cv::Mat Take(const ExposureSetting& s) const {
    cv::Mat bgr(height, width, CV_8UC3, cv::Scalar::all(0));
    for (int r = 0; r < height; ++r)
      for (int c = 0; c < width; ++c) {
        const long v = std::clamp(std::lround(Level(r, c, s) * 255.0), 0L, 255L);
        bgr.at<cv::Vec3b>(r, c)[2] = static_cast<unsigned char>(v);
      }
    return bgr;
  }
  // The stripe's true peak above the background, DN (unclipped).
  double PeakDn(const ExposureSetting& s) const {
    return stripe_radiance * s.laser_power * s.exposure_s * s.gain * 255.0;
  }
};

constexpr std::array<bool, 3> kRed{true, false, false};

// Runs the loop closed on a stripe camera for `frames` frames; returns the last setting
// and, in `settle_frames`, the frames until the setting stopped changing.
ExposureSetting RunStripe(ExposureController& controller, const StripeCamera& camera,
                          ExposureSetting s, int frames, int* settle_frames = nullptr) {
  int last_change = 0;
  for (int i = 0; i < frames; ++i) {
    const ExposureSetting next =
        controller.Update(MeterFrame(camera.Take(s), kRed, controller.config().max_saturated), s);
    if (next.exposure_s != s.exposure_s || next.gain != s.gain || next.laser_power != s.laser_power)
      last_change = i + 1;
    s = next;
  }
  if (settle_frames) *settle_frames = last_change;
  return s;
}

TEST(ExposureControlTest, MeterStripeFindsThePeakWidthAndBackgroundOfEachRow) {
  // 40 rows at 50 DN, the upper 20 with a stripe 5 px wide at 200 DN (one at 255).
  cv::Mat bgr(40, 100, CV_8UC3, cv::Scalar(0, 0, 50));
  for (int r = 0; r < 20; ++r) bgr(cv::Rect(40, r, 5, 1)).setTo(cv::Scalar(0, 0, 200));
  bgr.at<cv::Vec3b>(0, 42)[2] = 255;
  ExposureMeasurement m;
  MeterStripe(bgr, kRed, m);
  EXPECT_NEAR(m.stripe_rows, 0.5, 1e-12);
  EXPECT_NEAR(m.stripe_peak_level, 200.0 / 255.0, 1e-12);  // the 90th percentile row
  EXPECT_NEAR(m.stripe_saturated_rows, 1.0 / 20.0, 1e-12);
  EXPECT_NEAR(m.stripe_width_px, 5.0, 1e-12);
  EXPECT_NEAR(m.background_level, 50.0 / 255.0, 1e-12);
  // Flat rows have contrast 0 (spread 1 DN), stripe rows 150: the median row is between.
  EXPECT_GT(m.stripe_contrast, kStripeRowContrast);
  // Green alone carries nothing: no stripe.
  ExposureMeasurement g;
  MeterStripe(bgr, {false, true, false}, g);
  EXPECT_EQ(g.stripe_rows, 0.0);
}

// The nearest-rank median of `v` by sorting (the definition MeterStripe's counts follow).
double SortedMedian(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(0.5 * static_cast<double>(v.size() - 1) + 0.5)];
}

TEST(ExposureControlTest, MeterStripesRowMediansAreTheSortedMedians) {
  // One-row frames of random texture with a red line, odd and even widths, by brightness
  // (red alone metered) and by the laser's colour (all three): the row's contrast and
  // background equal those computed from sorted copies of the row.
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    const int cols = 20 + static_cast<int>(rng() % 300);
    std::uniform_int_distribution<int> level(0, 120 + static_cast<int>(rng() % 136));
    cv::Mat bgr(1, cols, CV_8UC3);
    for (int c = 0; c < cols; ++c)
      bgr.at<cv::Vec3b>(0, c) = cv::Vec3b(static_cast<unsigned char>(level(rng)),
                                          static_cast<unsigned char>(level(rng)),
                                          static_cast<unsigned char>(level(rng)));
    const int at = static_cast<int>(rng() % static_cast<unsigned>(cols - 4));
    bgr(cv::Rect(at, 0, 3, 1)).setTo(cv::Scalar(20, 30, 250));
    for (const std::array<bool, 3>& metered : {kRed, std::array<bool, 3>{true, true, true}}) {
      const bool by_colour = metered[1];
      std::vector<double> value(static_cast<std::size_t>(cols)), located;
      for (int c = 0; c < cols; ++c) {
        const cv::Vec3b px = bgr.at<cv::Vec3b>(0, c);
        value[static_cast<std::size_t>(c)] = by_colour ? std::max({px[0], px[1], px[2]}) : px[2];
      }
      if (by_colour)
        LaserColourRow(bgr.ptr<cv::Vec3b>(0), cols, metered, located);
      else
        located = value;
      const double med = SortedMedian(located);
      std::vector<double> deviation;
      for (double v : located) deviation.push_back(std::abs(v - med));
      const double spread = 1.4826 * SortedMedian(deviation) + 1.0;
      const double peak = *std::max_element(located.begin(), located.end());
      ExposureMeasurement m;
      MeterStripe(bgr, metered, m);
      EXPECT_DOUBLE_EQ(m.stripe_contrast, (peak - med) / spread) << "trial " << trial;
      if (m.stripe_rows > 0) {
        EXPECT_DOUBLE_EQ(m.background_level, SortedMedian(value) / 255.0) << "trial " << trial;
      }
    }
  }
}

// Every field of two measurements, bit for bit.
void ExpectSameMeasurement(const ExposureMeasurement& a, const ExposureMeasurement& b,
                           const std::string& what) {
  EXPECT_EQ(a.mean_level, b.mean_level) << what;
  EXPECT_EQ(a.saturated_fraction, b.saturated_fraction) << what;
  EXPECT_EQ(a.highlight_level, b.highlight_level) << what;
  EXPECT_EQ(a.stripe_rows, b.stripe_rows) << what;
  EXPECT_EQ(a.stripe_peak_level, b.stripe_peak_level) << what;
  EXPECT_EQ(a.stripe_saturated_rows, b.stripe_saturated_rows) << what;
  EXPECT_EQ(a.stripe_width_px, b.stripe_width_px) << what;
  EXPECT_EQ(a.background_level, b.background_level) << what;
  EXPECT_EQ(a.stripe_contrast, b.stripe_contrast) << what;
}

TEST(ExposureControlTest, FusedMeterGivesTheReferenceMeasurementBitForBit) {
  // MeterKernel::kBest (one AVX2 pass where the processor has it: byte rows, medians by
  // bisection, levels counted above a checked bound of the highlight) against the per-pixel
  // reference, on frames that take each of its paths: random and textured frames with red
  // lines (the bound from the subsample holds), saturated, half-saturated, flat and black
  // frames (no useful bound: every level counted), bright pixels only on rows the
  // subsample skips (the bound is checked and fails) or only on the rows it reads (too
  // high a bound), widths off the 32-pixel vectors and narrower than one, a row wider than
  // 255 vectors (the byte counters' flush), every set of metered channels.
  std::mt19937_64 rng(11);
  std::vector<std::pair<std::string, cv::Mat>> frames;
  const auto random_frame = [&](int rows, int cols, int lo, int hi) {
    cv::Mat bgr(rows, cols, CV_8UC3);
    std::uniform_int_distribution<int> level(lo, hi);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        for (int k = 0; k < 3; ++k)
          bgr.at<cv::Vec3b>(r, c)[k] = static_cast<unsigned char>(level(rng));
    return bgr;
  };
  const auto with_line = [&](cv::Mat bgr, cv::Vec3b colour, int half_width) {
    for (int r = 0; r < bgr.rows; ++r) {
      const int centre = (bgr.cols / 3 + r / 4) % bgr.cols;
      for (int c = std::max(0, centre - half_width);
           c <= std::min(bgr.cols - 1, centre + half_width); ++c)
        bgr.at<cv::Vec3b>(r, c) = colour;
    }
    return bgr;
  };
  frames.emplace_back("random 0-255", random_frame(47, 131, 0, 255));
  frames.emplace_back("texture with a line",
                      with_line(random_frame(96, 160, 20, 90), cv::Vec3b(40, 60, 250), 2));
  frames.emplace_back("texture with a clipped line",
                      with_line(random_frame(64, 97, 30, 120), cv::Vec3b(255, 255, 255), 3));
  frames.emplace_back("narrow", with_line(random_frame(33, 29, 10, 200), cv::Vec3b(0, 0, 255), 1));
  frames.emplace_back("three columns", random_frame(20, 3, 0, 255));
  frames.emplace_back("wide row",
                      with_line(random_frame(3, 8300, 0, 140), cv::Vec3b(0, 0, 240), 4));
  frames.emplace_back("saturated", cv::Mat(40, 70, CV_8UC3, cv::Scalar::all(255)));
  frames.emplace_back("black", cv::Mat(40, 70, CV_8UC3, cv::Scalar::all(0)));
  frames.emplace_back("flat", cv::Mat(40, 70, CV_8UC3, cv::Scalar(60, 61, 62)));
  cv::Mat half = random_frame(64, 100, 0, 255);
  half(cv::Rect(0, 0, 100, 32)).setTo(cv::Scalar::all(255));
  frames.emplace_back("half saturated", half);
  // Bright pixels (10 % of a row) on every sixteenth row from row 8: the subsample's rows.
  cv::Mat sampled = random_frame(160, 96, 20, 90), skipped = sampled.clone();
  for (int r = 0; r < sampled.rows; ++r)
    for (int c = 0; c < 96; c += 10) {
      if (r % 16 == 8) sampled.at<cv::Vec3b>(r, c) = cv::Vec3b(200, 200, 200);
      if (r % 16 != 8 && c % 30 == 0) skipped.at<cv::Vec3b>(r, c) = cv::Vec3b(230, 230, 230);
    }
  frames.emplace_back("bright on the subsampled rows", sampled);
  frames.emplace_back("bright off the subsampled rows", skipped);
  int compared = 0;
  for (const auto& [name, bgr] : frames)
    for (int set = 0; set < 8; ++set) {
      const std::array<bool, 3> metered = {(set & 1) != 0, (set & 2) != 0, (set & 4) != 0};
      for (double fraction : {0.0, 0.01, 0.2, 1.0}) {
        const std::string what =
            name + " channels " + std::to_string(set) + " fraction " + std::to_string(fraction);
        ExpectSameMeasurement(MeterFrame(bgr, metered, fraction, MeterKernel::kBest),
                              MeterFrame(bgr, metered, fraction, MeterKernel::kReference), what);
        ++compared;
      }
      ExposureMeasurement best, reference;
      MeterStripe(bgr, metered, best, MeterKernel::kBest);
      MeterStripe(bgr, metered, reference, MeterKernel::kReference);
      ExpectSameMeasurement(best, reference,
                            name + " stripe only, channels " + std::to_string(set));
    }
  EXPECT_EQ(compared, 12 * 8 * 4);
  // The textured frame's stripe is found (the comparison is not of empty measurements).
  ExposureMeasurement m;
  MeterStripe(frames[1].second, kAll, m);
  EXPECT_GT(m.stripe_rows, 0.9);
}

TEST(ExposureControlTest, ClippedStripeOnAStronglyTexturedGroundIsFoundAndBroughtBelowFullScale) {
  // Sunlit dirt: texture 1 +- 0.7 (clods and their shadows), a stripe 6x the background.
  // At the mean target the stripe clips and the texture's spread (about 60 DN) leaves
  // its clipped top only ~2.3 spreads above the row's median, below kStripeRowContrast:
  // the clipped line-like run still makes it a stripe row, so the stripe rule darkens
  // (at the stripe target the background is ~29 DN, its spread ~16 DN: ~11 spreads).
  ExposureControlConfig config;
  ExposureController controller(config, 0.1);
  StripeCamera camera(5, 0.7f);
  camera.stripe_radiance = 6000.0;
  const ExposureSetting start{0.45e-3, 1.0};  // the mean target: background median 0.45
  ExposureMeasurement m;
  MeterStripe(camera.Take(start), kRed, m);
  EXPECT_LT(m.stripe_contrast, kStripeRowContrast);
  EXPECT_GT(m.stripe_rows, 0.8);
  EXPECT_GT(m.stripe_saturated_rows, 0.9);
  const ExposureSetting s = RunStripe(controller, camera, start, 40);
  const double peak = (camera.PeakDn(s) + camera.radiance * s.exposure_s * s.gain * 255.0) / 255.0;
  EXPECT_NEAR(peak, config.stripe_target, 0.15 * config.stripe_target);
  EXPECT_LT(peak, 1.0);
  // Without the laser, one hot grain per row at full scale (a single clipped pixel, not a
  // line) is no stripe row: its contrast is as low, and its run is 1 px.
  StripeCamera dark = camera;
  dark.stripe_radiance = 0.0;
  cv::Mat grains = dark.Take(start);
  for (int r = 0; r < dark.height; ++r) grains.at<cv::Vec3b>(r, (37 * r) % dark.width)[2] = 255;
  ExposureMeasurement g;
  MeterStripe(grains, kRed, g);
  EXPECT_EQ(g.stripe_rows, 0.0);
}

TEST(ExposureControlTest, StripeTargetKeepsABrightStripeBelowFullScale) {
  // The stripe is 3x the background: at the mean target (0.45) its peak would be at
  // 0.45 * (1 + 3) = 1.8 of full scale. The loop holds the peak near stripe_target.
  ExposureControlConfig config;
  ExposureController controller(config, 0.1);  // laser power not settable
  StripeCamera camera(2);
  int settle = 0;
  const ExposureSetting s = RunStripe(controller, camera, {0.2e-3, 1.0}, 40, &settle);
  const double peak = (camera.PeakDn(s) + camera.radiance * s.exposure_s * s.gain * 255.0) / 255.0;
  EXPECT_NEAR(peak, config.stripe_target, config.deadband * config.stripe_target);
  EXPECT_LT(peak, 1.0);
  EXPECT_EQ(s.laser_power, 1.0);
  EXPECT_LE(settle, 10);  // docs/design.md §2: settle time
  // The mean is below its target: the stripe, not the mean, set the level.
  EXPECT_LT(MeterFrame(camera.Take(s), kRed, 0.01).mean_level, 0.8 * config.target);
}

TEST(ExposureControlTest, WeakStripeLeavesTheMeanTargetInCharge) {
  ExposureControlConfig config;
  ExposureController controller(config, 0.1, true);
  StripeCamera camera(3);
  camera.stripe_radiance = 300.0;  // 0.3 x the background: peak 0.45 * 1.3 = 0.6
  const ExposureSetting s = RunStripe(controller, camera, {0.2e-3, 1.0}, 40);
  EXPECT_NEAR(MeterFrame(camera.Take(s), kRed, 0.01).mean_level, config.target,
              config.deadband * config.target);
  EXPECT_EQ(s.laser_power, 1.0);  // a dim stripe keeps the full laser
}

TEST(ExposureControlTest, TooBrightALaserIsDimmedOnceTheBackgroundIsAtItsFloor) {
  // A stripe 60x the background: putting its peak at 0.8 would leave the background at
  // 0.013, below min_background; the loop holds the floor and dims the laser instead.
  ExposureControlConfig config;
  ExposureController controller(config, 0.1, true);
  StripeCamera camera(4);
  camera.stripe_radiance = 60000.0;
  int settle = 0;
  const ExposureSetting s = RunStripe(controller, camera, {0.45e-3, 1.0}, 60, &settle);
  const double background = camera.radiance * s.exposure_s * s.gain;  // the true background
  EXPECT_NEAR(background, config.min_background, config.deadband * config.min_background);
  // Analytically: the stripe's part of the peak, 0.8 - 0.06, over its part at full power
  // at this exposure, 0.06 * 60: 0.206 (the sampled peak and the deadband: 15 %).
  const double wanted =
      (config.stripe_target - config.min_background) / (config.min_background * 60);
  EXPECT_NEAR(s.laser_power, wanted, 0.15 * wanted);
  const double peak = background + camera.PeakDn(s) / 255.0;
  EXPECT_NEAR(peak, config.stripe_target, config.deadband * config.stripe_target);
  EXPECT_LE(settle, 20);
  // Without a settable laser the stripe clips at the floor (the floor wins).
  ExposureController fixed(config, 0.1, false);
  const ExposureSetting f = RunStripe(fixed, camera, {0.45e-3, 1.0}, 60);
  EXPECT_EQ(f.laser_power, 1.0);
  EXPECT_NEAR(camera.radiance * f.exposure_s * f.gain, config.min_background,
              config.deadband * config.min_background);
}

TEST(ExposureControlTest, MoreLaserPowerNeverGivesLessStripeAmplitudeOrClips) {
  // Configured power x1 .. x256 on the scripted camera: the settled stripe never clips and
  // its height above the background (DN) never falls with more power (beyond the deadband).
  ExposureControlConfig config;
  double previous_dn = 0.0;
  for (double scale : {1.0, 4.0, 16.0, 64.0, 256.0}) {
    ExposureController controller(config, 0.1, true);
    StripeCamera camera(5);
    camera.stripe_radiance = 300.0 * scale;
    const ExposureSetting s = RunStripe(controller, camera, {0.45e-3, 1.0}, 80);
    const double dn = camera.PeakDn(s);
    const ExposureMeasurement m = MeterFrame(camera.Take(s), kRed, 0.01);
    EXPECT_EQ(m.stripe_saturated_rows, 0.0) << "x" << scale;
    EXPECT_GE(dn, previous_dn * (1 - config.deadband)) << "x" << scale;
    previous_dn = std::max(previous_dn, dn);
  }
}

}  // namespace
}  // namespace roughscan::core
