// Survey budgets of issue 6 on mosaics the simulator renders (not synthetic colours): the
// follow_dirt_path layout (a 1 m dirt path winding through grass, gravel patches) is built,
// the robot stands on the path and the sim's pan/tilt unit takes the survey views (laser
// off, tilt 0 .. 45 degrees in 15-degree steps). Cases:
//   BM_SurveyCsc/0        CSC on the SNN-smoothed mosaic at its own size
//   BM_SurveyCsc/1        CSC on that mosaic resized to 320 x 1200 (budget <= 20 ms median)
//   BM_SurveyGraph/0,1    the OpenCV graph-based baseline on the same two images
//   BM_SurveyStep         one survey step end to end, rendering excluded (budget <= 50 ms):
//                         mosaic -> SNN -> CSC -> labels -> map -> navigator, through the
//                         behaviour's own core::SurveyProcessor
// Every setting is the navigation's default (core::NavigationConfig{}), turned into the
// components' options by the same functions the behaviour uses.
// Each case reports cpu_ms (process CPU per iteration, which tells a loaded machine from a
// slow kernel) beside the wall time. Run:
//   build/bench/survey_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <ctime>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include "core/navigation/navigation_behaviour.hpp"
#include "core/navigation/navigator.hpp"
#include "core/navigation/region_labeller.hpp"
#include "core/navigation/traversability_map.hpp"
#include "core/survey/csc_segmenter.hpp"
#include "core/survey/mosaic.hpp"
#include "core/survey/snn_filter.hpp"
#include "core/survey/survey.hpp"
#include "sim/simulator.hpp"

namespace roughscan {
namespace {

constexpr double kDeg = core::kDegToRad;
// The roughness of the measured patch the step labels with: smooth dirt (1.2 mm at the
// 100 mm scale, what follow_dirt_path measures on its path).
constexpr double kMeasuredStdM = 0.0012;

// The survey views, mosaic and settings shared by all cases (built once).
struct SurveyFixture {
  core::NavigationConfig config;  // the defaults
  core::Calibration calibration;
  std::vector<core::SurveyView> views;
  core::Mosaic mosaic;
  cv::Mat smooth;       // SNN of the mosaic
  cv::Mat smooth_1200;  // the same resized to 320 x 1200
  core::Pose2 pose;
};

const SurveyFixture& Fixture() {
  static const std::unique_ptr<SurveyFixture> fixture = [] {
    auto f = std::make_unique<SurveyFixture>();
    sim::SimConfig c;
    c.terrain.base.type = sim::TerrainSurface::kGrass;
    c.terrain.size_m = {8.0, 6.0};
    c.terrain.resolution_m = 0.004;
    sim::RegionConfig path;
    path.type = sim::RegionShape::kPath;
    path.surface = sim::RegionSurface::kDirt;
    path.width_m = 1.0;
    path.amplitude_m = 1.0;
    path.wavelength_m = 10.0;
    sim::RegionConfig gravel;
    gravel.type = sim::RegionShape::kPatch;
    gravel.surface = sim::RegionSurface::kGravel;
    gravel.center_m = {5.0, -1.25};
    gravel.radius_m = 0.5;
    c.terrain.regions = {path, gravel};
    c.lighting.sun.irradiance_w_m2 = 0.0;
    c.platform.jitter.vertical_std_m = 0.0;
    c.platform.jitter.roll_std_deg = 0.0;
    f->calibration = sim::DefaultCalibrationFor(c.sensor);
    sim::Simulator simulator(sim::World::Build(c.terrain, 1), c, f->calibration, 1);
    // On the path past its crest, heading down it toward the gravel patch.
    f->pose = core::Pose2{3.2, 1.0, -30 * kDeg};
    simulator.SetPose(f->pose);
    core::Survey survey(simulator, core::SurveyOptionsFrom(f->config.survey));
    if (!survey.Run(f->views).ok) throw std::runtime_error("survey_benchmark: survey failed");
    core::MosaicBuilder(f->calibration, {.focal_px = f->config.survey.mosaic_focal_px})
        .Build(f->views, f->mosaic);
    core::SnnFilter(f->mosaic.bgr, f->smooth, core::SnnOptionsFrom(f->config.segmentation));
    cv::resize(f->smooth, f->smooth_1200, {320, 1200}, 0, 0, cv::INTER_LINEAR);
    return f;
  }();
  return *fixture;
}

const cv::Mat& Image(const SurveyFixture& f, int which) {
  return which == 0 ? f.smooth : f.smooth_1200;
}

double CpuMsPerIteration(std::clock_t cpu0, const benchmark::State& state) {
  return 1e3 * double(std::clock() - cpu0) / CLOCKS_PER_SEC /
         static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
}

void BM_SurveyCsc(benchmark::State& state) {
  const SurveyFixture& f = Fixture();
  const cv::Mat& image = Image(f, static_cast<int>(state.range(0)));
  core::CscSegmenter csc(core::CscOptionsFrom(f.config.segmentation));
  core::Segmentation seg;
  csc.Segment(image, seg);  // warm-up: buffers sized
  const std::clock_t cpu0 = std::clock();
  for (auto _ : state) {
    csc.Segment(image, seg);
    benchmark::DoNotOptimize(seg.labels.data);
  }
  state.counters["cpu_ms"] = CpuMsPerIteration(cpu0, state);
  state.counters["regions"] = static_cast<double>(seg.regions.size());
  state.counters["width_px"] = image.cols;
  state.counters["height_px"] = image.rows;
}
BENCHMARK(BM_SurveyCsc)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_SurveyGraph(benchmark::State& state) {
  const SurveyFixture& f = Fixture();
  const cv::Mat& image = Image(f, static_cast<int>(state.range(0)));
  const core::NavigationSegmentationConfig& sc = f.config.segmentation;
  auto graph = cv::ximgproc::segmentation::createGraphSegmentation(sc.graph_sigma, sc.graph_k,
                                                                   sc.graph_min_size);
  cv::Mat labels;
  const std::clock_t cpu0 = std::clock();
  for (auto _ : state) {
    graph->processImage(image, labels);
    benchmark::DoNotOptimize(labels.data);
  }
  state.counters["cpu_ms"] = CpuMsPerIteration(cpu0, state);
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  state.counters["regions"] = max_label + 1;
}
BENCHMARK(BM_SurveyGraph)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_SurveyStep(benchmark::State& state) {
  const SurveyFixture& f = Fixture();
  core::SurveyProcessor processor(f.config, f.calibration);
  core::RegionLabeller labeller(core::RegionLabellerOptionsFrom(f.config));
  core::TraversabilityMap map(0, -3, 8, 3, core::TraversabilityMapOptionsFrom(f.config));
  core::Navigator navigator(core::NavigatorOptions::FromConfig(f.config));
  const std::clock_t cpu0 = std::clock();
  for (auto _ : state) {
    processor.Process(f.views, f.pose, kMeasuredStdM, labeller, map);
    const core::NavigationDecision d = navigator.Decide(map, f.pose);
    benchmark::DoNotOptimize(d.heading_change_rad);
  }
  state.counters["cpu_ms"] = CpuMsPerIteration(cpu0, state);
  state.counters["mosaic_px"] = static_cast<double>(processor.mosaic().bgr.total());
  state.counters["regions"] = static_cast<double>(processor.segmentation().regions.size());
}
BENCHMARK(BM_SurveyStep)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roughscan
