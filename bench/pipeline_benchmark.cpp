// One full measuring-core frame (DESIGN.md §8): motion + difference + extraction +
// triangulation + 8 scales + running average, single thread, on synthetic frames made
// here (textured ground moving 10 mm per frame under a bumpy stripe profile).
// Budgets: median <= 0.25 ms at 320 x 240, <= 2 ms at 1280 x 960.
//   bench/pipeline_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <array>
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "core/pipeline.hpp"
#include "tests/core/synthetic_frames.hpp"

namespace roughscan::core {
namespace {

constexpr int kFrames = 4;  // cycled; the jump back is within the motion search range

void BM_PipelineFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  const int width = static_cast<int>(state.range(0));
  const int height = width * 3 / 4;
  const double focal = 450.0 * width / 320.0;  // the paper's field of view at any size
  const Calibration cal = DefaultCalibration(width, height, focal);
  ProcessingConfig pc;
  pc.extraction = state.range(1) ? "gaussian" : "max";
  RoughnessPipeline pipeline(cal, pc);
  testing::StripeSpec stripe;
  stripe.sigma_px = 1.2 * width / 320.0;
  stripe.height_of_lateral = [](double y) { return 0.004 * std::sin(y / 0.021); };
  std::vector<cv::Mat> images(kFrames);
  for (int f = 0; f < kFrames; ++f) testing::RenderFrame(cal, 0.01 * f, stripe, images[f]);
  Frame frame;
  std::int64_t index = 0;
  // Warm up (first frames size the buffers).
  for (int f = 0; f < kFrames; ++f) {
    frame.bgr = images[f];
    frame.index = index++;
    pipeline.Step(frame);
  }
  std::int64_t measured = 0;
  std::array<double, static_cast<int>(Stage::kCount)> stage_ms{};
  for (auto _ : state) {
    frame.bgr = images[index % kFrames];
    frame.index = index++;
    const FrameResult& r = pipeline.Step(frame);
    measured += r.has_measurement;
    for (int s = 0; s < static_cast<int>(Stage::kCount); ++s) stage_ms[s] += r.stage_ms[s];
    benchmark::DoNotOptimize(r.average_variance_m2.data());
  }
  // Mean wall time per stage (the pipeline's own timers) beside the benchmark's time.
  const double n = static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
  state.counters["measured"] = static_cast<double>(measured) / n;
  const char* names[] = {"motion_ms", "diff_ms", "extract_ms", "triang_ms", "scales_ms", "avg_ms"};
  for (int s = 0; s < static_cast<int>(Stage::kCount); ++s)
    state.counters[names[s]] = stage_ms[s] / n;
}
BENCHMARK(BM_PipelineFrame)
    ->ArgNames({"width", "subpixel"})
    ->Args({320, 0})
    ->Args({320, 1})
    ->Args({1280, 0})
    ->Args({1280, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roughscan::core
