// TruthScorer as a frame-loop observer: without a simulator it adds the estimate alone;
// with one it scores every stripe (rows and variance), skips the rows of a frame that
// opened a differencing chain, averages the stripes' true variances like the estimate and
// takes its timings from the loop. Truth: the simulator's own per-row truth and its
// TrueProfile through core::MultiscaleVariance, stripe by stripe.
#include "eval/truth_scorer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include "core/measure/frame_loop.hpp"
#include "core/measure/pipeline.hpp"
#include "sim/simulator.hpp"

namespace roughscan::eval {
namespace {

// The simulator's frames with a two-stripe head on a small gravel patch, 0.1 m/s.
struct TwoStripeRig {
  sim::SimConfig config;
  std::shared_ptr<const sim::World> world;
  core::Calibration calibration;
  std::unique_ptr<sim::Simulator> simulator;
  core::ProcessingConfig processing;

  TwoStripeRig() {
    config.terrain.base.type = sim::TerrainSurface::kGravel;
    config.terrain.size_m = {1.0, 0.5};
    config.terrain.resolution_m = 0.001;
    config.lighting.sun.irradiance_w_m2 = 0.0;
    config.platform.speed_m_s = 0.1;
    config.platform.follow_terrain = false;
    config.sensor.laser.stripes = 2;
    world = sim::World::Build(config.terrain, 7);
    calibration = sim::DefaultCalibrationFor(config.sensor);
    simulator = std::make_unique<sim::Simulator>(world, config, calibration, 7);
    processing.stripe_signal = core::StripeSignal::kRedGreen;
    processing.extraction = core::Extraction::kGaussian;
  }
};

// Records, per frame the loop measured, the truth of both stripes as the simulator knows
// it during the frame (the observer after the scorer sees the same frame).
class TruthRecorder : public core::FrameObserver {
 public:
  TruthRecorder(const sim::Simulator& simulator, const core::ProcessingConfig& pc)
      : simulator_(simulator), variance_(pc.scales_m, pc.detrend) {}
  void OnFrame(const core::Frame&, const core::FrameResult* result,
               const core::FrameTiming&) override {
    first_of_chain.push_back(result->first_of_chain);
    int visible = 0;
    for (const auto& stripe : simulator_.truth().stripes)
      for (auto v : stripe.visible) visible += v != 0;
    truth_visible_rows.push_back(visible);
    std::vector<RowScore> rows;
    for (std::size_t s = 0; s < result->profiles.size(); ++s)
      rows.push_back(ScoreRows(result->profiles[s], simulator_.truth().stripes[s]));
    stripe_rows.push_back(rows);
    std::vector<std::vector<double>> per_stripe;
    if (result->has_measurement)
      for (std::size_t s = 0; s < result->profiles.size(); ++s) {
        std::vector<double> height;
        simulator_.TrueProfile(static_cast<int>(s), result->profiles[s].lateral_m, height);
        core::MultiscaleResult r;
        variance_.Compute(result->profiles[s].lateral_m, height, r);
        per_stripe.push_back(r.variance_m2);
      }
    stripe_variance_m2.push_back(per_stripe);
    distance_m.push_back(simulator_.truth().distance_m);
  }
  std::vector<bool> first_of_chain;
  std::vector<int> truth_visible_rows;
  std::vector<std::vector<RowScore>> stripe_rows;                    // frame, stripe
  std::vector<std::vector<std::vector<double>>> stripe_variance_m2;  // frame, stripe, scale
  std::vector<double> distance_m;

 private:
  const sim::Simulator& simulator_;
  core::MultiscaleVariance variance_;
};

TEST(TruthScorerTest, ScoresEveryStripeAndSkipsTheRowsOfAChainsFirstFrame) {
  TwoStripeRig rig;
  core::RoughnessPipeline pipeline(rig.calibration, rig.processing);
  TruthScorer scorer(rig.processing, rig.simulator.get());
  TruthRecorder truth(*rig.simulator, rig.processing);
  core::FrameLoop loop(*rig.simulator, &pipeline, 6);
  loop.AddObserver(scorer);
  loop.AddObserver(truth);
  loop.Run();

  const auto& frames = scorer.frames();
  ASSERT_EQ(frames.size(), 6u);
  ASSERT_TRUE(truth.first_of_chain[0]);
  const std::size_t scales = rig.processing.scales_m.size();
  int measured = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    SCOPED_TRACE(f);
    EXPECT_DOUBLE_EQ(frames[f].distance_m, truth.distance_m[f]);
    EXPECT_GT(truth.truth_visible_rows[f], 0);
    if (truth.first_of_chain[f]) {
      // The camera saw the lit rows, but no stripe could be sought: not counted as missed.
      EXPECT_EQ(frames[f].rows.visible, 0);
      continue;
    }
    // Both stripes' rows are scored, summed.
    const auto& rows = truth.stripe_rows[f];
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_GT(rows[0].visible, 0);
    EXPECT_GT(rows[1].visible, 0);
    EXPECT_EQ(frames[f].rows.visible, rows[0].visible + rows[1].visible);
    EXPECT_EQ(frames[f].rows.detected, rows[0].detected + rows[1].detected);
    EXPECT_EQ(frames[f].rows.compared, rows[0].compared + rows[1].compared);
    EXPECT_GT(frames[f].rows.detected, frames[f].rows.visible * 8 / 10);
    if (!frames[f].has_measurement) continue;
    ++measured;
    // The frame's true variance is the mean of the two stripes' (finite) variances.
    const auto& per_stripe = truth.stripe_variance_m2[f];
    ASSERT_EQ(per_stripe.size(), 2u);
    for (std::size_t k = 0; k < scales; ++k) {
      const double a = per_stripe[0][k], b = per_stripe[1][k];
      const double want = std::isfinite(a) && std::isfinite(b) ? 0.5 * (a + b)
                          : std::isfinite(a)                   ? a
                                                               : b;
      if (std::isfinite(want))
        EXPECT_NEAR(frames[f].true_variance_m2[k], want, 1e-12 * std::abs(want)) << k;
      else
        EXPECT_TRUE(std::isnan(frames[f].true_variance_m2[k])) << k;
    }
    // The stripes lie on different ground: their variances differ, so averaging matters.
    EXPECT_NE(per_stripe[0][0], per_stripe[1][0]);
  }
  EXPECT_GE(measured, 3);
  const RunScores r = scorer.Finish();
  EXPECT_TRUE(r.has_truth);
  EXPECT_EQ(r.frames, 6);
}

// The ground truth does not depend on what was detected: the same run with weak rows
// rejected (confidence below 0.7) and with none rejected has the same ground truth on every
// frame, bit for bit, while the paired truth (at the measured positions) differs.
TEST(TruthScorerTest, GroundTruthIsIndependentOfWhatWasDetected) {
  std::vector<std::vector<FrameScore>> runs;
  for (const double threshold : {0.0, 0.7}) {
    TwoStripeRig rig;
    rig.processing.reject_weak_rows = true;
    rig.processing.weak_row_confidence = threshold;
    core::RoughnessPipeline pipeline(rig.calibration, rig.processing);
    TruthScorer scorer(rig.processing, rig.simulator.get());
    core::FrameLoop loop(*rig.simulator, &pipeline, 4);
    loop.AddObserver(scorer);
    loop.Run();
    runs.push_back(scorer.frames());
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  int compared = 0, paired_differs = 0;
  for (std::size_t f = 0; f < runs[0].size(); ++f) {
    const FrameScore &a = runs[0][f], &b = runs[1][f];
    if (!a.has_measurement || !b.has_measurement) continue;
    for (std::size_t k = 0; k < a.ground_variance_m2.size(); ++k) {
      if (!std::isfinite(a.ground_variance_m2[k])) continue;
      EXPECT_EQ(a.ground_variance_m2[k], b.ground_variance_m2[k]) << f << " " << k;
      ++compared;
      paired_differs += a.true_variance_m2[k] != b.true_variance_m2[k];
    }
  }
  EXPECT_GE(compared, 8);
  EXPECT_GT(paired_differs, 0);
}

// On gravel with weak rows rejected (quickstart's threshold 0.6) the rows lost are the
// stones' dim flanks and the hidden valleys, the roughest part of the profile: the paired
// truth (at the measured positions) is then below the ground truth at every scale, the
// sign issue 21 reports (0.685 against 0.854 mm at 30 mm); without the weak-row rule the
// paired truth is nearer the ground at the scales >= 20 mm (at 10 mm the few wrong rows
// that rejection would have dropped sample the truth off its uniform grid).
TEST(TruthScorerTest, OnGravelTheRejectedRowsMakeThePairedTruthLowerThanTheGround) {
  std::vector<RunScores> runs;
  for (const double threshold : {0.0, 0.6}) {
    TwoStripeRig rig;
    rig.processing.reject_weak_rows = threshold > 0;
    rig.processing.weak_row_confidence = threshold;
    core::RoughnessPipeline pipeline(rig.calibration, rig.processing);
    TruthScorer scorer(rig.processing, rig.simulator.get());
    core::FrameLoop loop(*rig.simulator, &pipeline, 6);
    loop.AddObserver(scorer);
    loop.Run();
    runs.push_back(scorer.Finish());
  }
  const RunScores &kept = runs[0], &rejected = runs[1];
  int compared = 0;
  for (std::size_t k = 0; k < rejected.scales_m.size(); ++k) {
    const double ground = rejected.ground_true_std_m[k], paired = rejected.paired_true_std_m[k];
    if (!std::isfinite(ground) || !std::isfinite(paired)) continue;
    SCOPED_TRACE(rejected.scales_m[k]);
    ++compared;
    // Measured (seed 7, 6 frames): 0.75-0.78 of the ground at every scale.
    EXPECT_LT(paired, 0.9 * ground) << paired << " " << ground;
    // The ground truth does not depend on the rejection; without the weak-row rule the
    // paired truth is nearer to it (0.89-0.90 at 20-180 mm since the stray-row rule,
    // core/measure/stray_rows.hpp, drops the centres of rows where the line is hidden even
    // then; within 3 % of it before).
    EXPECT_EQ(kept.ground_true_std_m[k], ground);
    if (rejected.scales_m[k] >= 0.02) {
      EXPECT_GT(kept.paired_true_std_m[k] / ground, paired / ground + 0.05);
      EXPECT_LT(kept.paired_true_std_m[k] / ground, 1.03);
    }
  }
  EXPECT_GE(compared, 4);
  EXPECT_GT(rejected.missing_fraction, kept.missing_fraction + 0.03);
}

// A heightmap z = A sin(2 pi y / lambda), constant along travel, 1 mm cells (32-bit float
// EXR named by process, as ctest runs this binary's tests as parallel processes).
std::string SinusoidHeightmap(double amplitude_m, double wavelength_m, int nx, int ny, double y0_m,
                              double cell_m) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("roughscan_sinusoid_test_" + std::to_string(::getpid()) + ".exr"))
                               .string();
  std::vector<float> px(static_cast<std::size_t>(nx) * ny);
  for (int v = 0; v < ny; ++v)
    for (int u = 0; u < nx; ++u)
      px[static_cast<std::size_t>(v) * nx + u] =
          static_cast<float>(amplitude_m * std::sin(2 * M_PI * (y0_m + v * cell_m) / wavelength_m));
  auto out = OIIO::ImageOutput::create(path);
  EXPECT_TRUE(out);
  EXPECT_TRUE(out->open(path, OIIO::ImageSpec(nx, ny, 1, OIIO::TypeDesc::FLOAT)));
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
  return path;
}

// The ground truth in closed form. For z = A sin(k y + phi) over a window of width
// W = m lambda (whole periods), the least-squares line has slope
//   b = cov(y, z) / var(y) = (-A cos(phi) / k) / (W^2 / 12),
// so the residual variance is A^2 / 2 - b^2 W^2 / 12 = A^2 (1/2 - 12 cos^2(phi) / (kW)^2);
// stride-one windows over many periods average cos^2 to 1/2. The simulator's surface is
// the heightfield interpolated linearly between cells of size h: on a cell with end values
// a, b the mean square is (a^2 + ab + b^2) / 3, which over the phases of the sine is
// A^2 (2 + cos(kh)) / 6 instead of A^2 / 2 (1.6 % less at 20 cells per period). So
//   v(W) = A^2 ((2 + cos(kh)) / 6 - 6 / (2 pi m)^2).
// No relief hides or dims the stripe, so the paired truth agrees with it too; the estimate
// is a few per cent low (measured -6 %: the optics blur the stripe across rows, smoothing a
// 20 mm wavelength), well inside the 10 % check.
TEST(TruthScorerTest, GroundTruthOfASinusoidIsItsClosedForm) {
  const double amplitude_m = 1e-3, wavelength_m = 0.02;
  sim::SimConfig config;
  config.terrain.base.type = sim::TerrainSurface::kHeightmap;
  config.terrain.size_m = {0.9, 0.5};
  config.terrain.resolution_m = 0.001;
  config.terrain.base.cell_m = 0.001;
  config.terrain.base.file = SinusoidHeightmap(amplitude_m, wavelength_m, 900, 500, -0.25, 0.001);
  config.lighting.sun.irradiance_w_m2 = 0.0;
  config.platform.speed_m_s = 0.1;
  config.platform.follow_terrain = false;
  const auto world = sim::World::Build(config.terrain, 3);
  const core::Calibration calibration = sim::DefaultCalibrationFor(config.sensor);
  sim::Simulator simulator(world, config, calibration, 3);
  core::ProcessingConfig processing;
  processing.stripe_signal = core::StripeSignal::kRedGreen;
  processing.extraction = core::Extraction::kGaussian;
  processing.scales_m = {0.04, 0.06, 0.10};  // m = 2, 3, 5 periods
  core::RoughnessPipeline pipeline(calibration, processing);
  TruthScorer scorer(processing, &simulator);
  core::FrameLoop loop(simulator, &pipeline, 5);
  loop.AddObserver(scorer);
  loop.Run();
  std::filesystem::remove(config.terrain.base.file);
  const RunScores r = scorer.Finish();
  for (std::size_t k = 0; k < processing.scales_m.size(); ++k) {
    const double m = processing.scales_m[k] / wavelength_m;
    const double kh = 2 * M_PI * config.terrain.base.cell_m / wavelength_m;
    const double want_m =
        amplitude_m * std::sqrt((2 + std::cos(kh)) / 6 - 6.0 / std::pow(2 * M_PI * m, 2));
    SCOPED_TRACE(processing.scales_m[k]);
    EXPECT_NEAR(r.ground_true_std_m[k] / want_m, 1.0, 0.005) << r.ground_true_std_m[k];
    EXPECT_NEAR(r.paired_true_std_m[k] / want_m, 1.0, 0.01) << r.paired_true_std_m[k];
    EXPECT_NEAR(r.estimated_std_m[k] / want_m, 1.0, 0.10) << r.estimated_std_m[k];
  }
  EXPECT_LT(r.missing_fraction, 0.01);
}

TEST(TruthScorerTest, WithoutASimulatorAddsTheEstimateAloneWithTheLoopsTimings) {
  core::ProcessingConfig pc;
  pc.scales_m = {0.02, 0.05};
  TruthScorer scorer(pc, nullptr);
  core::Frame frame;
  frame.index = 4;
  frame.time_s = 0.4;
  core::FrameResult result;
  result.has_measurement = true;
  result.instant_variance_m2 = {1e-6, 4e-6};
  result.average_variance_m2 = {1e-6, 4e-6};
  result.profiles.resize(1);
  scorer.OnFrame(frame, &result, {.capture_ms = 7.0, .core_ms = 0.5});
  // A frame captured without measuring (turning in place) is not scored.
  scorer.OnFrame(frame, nullptr, {.capture_ms = 100.0, .core_ms = 0.0});
  frame.index = 5;
  scorer.OnFrame(frame, &result, {.capture_ms = 9.0, .core_ms = 1.5});

  ASSERT_EQ(scorer.frames().size(), 2u);
  const FrameScore& f = scorer.frames()[0];
  EXPECT_EQ(f.frame, 4);
  EXPECT_DOUBLE_EQ(f.time_s, 0.4);
  EXPECT_TRUE(std::isnan(f.distance_m));
  EXPECT_TRUE(std::isnan(f.true_shift_px));
  EXPECT_TRUE(std::isnan(f.true_variance_m2[0]));
  EXPECT_EQ(f.true_class, "unknown");
  EXPECT_EQ(f.rows.visible, 0);
  const RunScores r = scorer.Finish();
  EXPECT_FALSE(r.has_truth);
  EXPECT_EQ(r.frames, 2);
  EXPECT_DOUBLE_EQ(r.estimated_std_m[1], 2e-3);
  EXPECT_DOUBLE_EQ(r.core_ms_median, 1.0);    // (0.5 + 1.5) / 2
  EXPECT_DOUBLE_EQ(r.render_ms_median, 8.0);  // (7 + 9) / 2: the capture time
}

}  // namespace
}  // namespace roughscan::eval
