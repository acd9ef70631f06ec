// The measuring core against the simulator's ground truth (issue 4, "What must hold"): the
// default head, no sun, 0.1 m/s, the quickstart processing (red-green signal, Gaussian
// centres, rows of confidence < 0.6 dropped, as scenarios/quickstart.yaml ships it): at
// 0.5 a few false rows per run on gravel (occluded rows whose brightest residual wins with
// confidence 0.51-0.54, 30-58 mm off) push the run average 12-20 % over the truth on two
// of three seeds (docs/roughness.md). On dirt, gravel and rough paper the
// run-averaged multiscale std, sqrt(mean over frames of the variance), is within 10 % of
// the truth at every scale >= 20 mm; the truth is the same computation on the true profile
// under the laser at the measured lateral positions (docs/design.md §5), paired frame by frame
// as eval/scoring.hpp does. Short runs (a 0.5 m drive) on small terrains keep this to
// seconds; docs/roughness.md has the full-length figures through `roughscan run`.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/measure/line_fit.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/pipeline.hpp"
#include "core/measure/processing_config.hpp"
#include "sim/simulator.hpp"

namespace roughscan::core {
namespace {

struct RunAverage {
  std::vector<double> scales_m, estimated_std_m, true_std_m;
  int measured_frames = 0;
};

RunAverage DriveOver(const std::string& surface, int frames, std::uint64_t seed) {
  sim::SimConfig c;
  c.terrain.base.type = *ParseChoice<sim::TerrainSurface>(surface);
  c.terrain.size_m = {1.2, 0.5};
  c.terrain.resolution_m = 0.001;
  c.lighting.sun.irradiance_w_m2 = 0.0;
  c.platform.speed_m_s = 0.1;
  c.platform.follow_terrain = false;
  const auto world = sim::World::Build(c.terrain, seed);
  const Calibration calibration = sim::DefaultCalibrationFor(c.sensor);
  sim::Simulator simulator(world, c, calibration, seed);
  ProcessingConfig pc;
  pc.stripe_signal = StripeSignal::kRedGreen;
  pc.extraction = Extraction::kGaussian;
  pc.reject_weak_rows = true;
  pc.weak_row_confidence = 0.6;
  RoughnessPipeline pipeline(calibration, pc);
  MultiscaleVariance truth(pc.scales_m, pc.detrend);
  MultiscaleResult truth_result;
  const std::size_t scales = pc.scales_m.size();
  std::vector<double> est_sum(scales, 0.0), true_sum(scales, 0.0);
  std::vector<int> count(scales, 0);
  std::vector<double> true_height;
  RunAverage out;
  Frame frame;
  for (int f = 0; f < frames; ++f) {
    EXPECT_TRUE(simulator.Capture(frame));
    const FrameResult& r = pipeline.Step(frame);
    if (!r.has_measurement) continue;
    ++out.measured_frames;
    const Profile& profile = r.profiles[0];
    simulator.TrueProfile(0, profile.lateral_m, true_height);
    truth.Compute(profile.lateral_m, true_height, truth_result);
    // Paired run averages: frames where both values exist at that scale.
    for (std::size_t k = 0; k < scales; ++k)
      if (std::isfinite(r.instant_variance_m2[k]) && std::isfinite(truth_result.variance_m2[k])) {
        est_sum[k] += r.instant_variance_m2[k];
        true_sum[k] += truth_result.variance_m2[k];
        ++count[k];
      }
  }
  out.scales_m = pc.scales_m;
  for (std::size_t k = 0; k < scales; ++k) {
    out.estimated_std_m.push_back(count[k] ? std::sqrt(est_sum[k] / count[k]) : NAN);
    out.true_std_m.push_back(count[k] ? std::sqrt(true_sum[k] / count[k]) : NAN);
  }
  return out;
}

class PipelineSimTest : public ::testing::TestWithParam<const char*> {};

TEST_P(PipelineSimTest, RunAveragedStdWithinTenPercentAtScalesFrom20mm) {
  const RunAverage run = DriveOver(GetParam(), 50, 4);
  EXPECT_GE(run.measured_frames, 45);
  for (std::size_t k = 0; k < run.scales_m.size(); ++k) {
    if (run.scales_m[k] < 0.020 - 1e-9) continue;
    ASSERT_TRUE(std::isfinite(run.estimated_std_m[k]) && run.true_std_m[k] > 0) << run.scales_m[k];
    const double error = run.estimated_std_m[k] / run.true_std_m[k] - 1.0;
    EXPECT_LE(std::abs(error), 0.10)
        << GetParam() << " at " << 1000 * run.scales_m[k] << " mm: estimated "
        << 1000 * run.estimated_std_m[k] << " mm, true " << 1000 * run.true_std_m[k] << " mm";
  }
}

INSTANTIATE_TEST_SUITE_P(Surfaces, PipelineSimTest,
                         ::testing::Values("dirt", "gravel", "rough_paper"));

}  // namespace
}  // namespace roughscan::core
