// One full measuring-core frame (docs/design.md §8): motion + difference + extraction +
// triangulation + 8 scales + running average, single thread, on synthetic frames made
// here (textured ground moving 10 mm per frame under a bumpy stripe profile).
// Budgets: median <= 0.25 ms at 320 x 240, <= 2 ms at 1280 x 960, on one core: compare the
// CPU column (the thread's own time; the wall time counts the waits of a loaded machine).
// Baselines in the same run: BM_FrameCopy (one BGR frame copied; BM_FrameCopyCycled: one of
// four, so from memory at 1280 x 960) and BM_RedDifference with
// the scalar code that the vector kernels reproduce bit for bit; BM_PipelineFrameLineSurvival
// adds the line-survival test (processing.drop_cancelled_rows: always); BM_MotionSearch is
// the motion search alone, by the AVX2 kernel and by the scalar reference.
//   bench/pipeline_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <array>
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "core/measure/frame_difference.hpp"
#include "core/measure/ground_motion.hpp"
#include "core/measure/motion_estimator.hpp"
#include "core/measure/pipeline.hpp"
#include "core/measure/stripe_window.hpp"
#include "tests/core/measure/synthetic_frames.hpp"

namespace roughscan::core {
namespace {

constexpr int kFrames = 4;  // cycled; the jump back is within the motion search range

// `survival`: the line-survival test of core/measure/line_survival.hpp on every row
// (processing.drop_cancelled_rows `always`; the default `auto` runs it on MJPEG frames
// only, and these are rgb).
// `align`: processing.window_alignment_px (the default 12, or 0: off).
void PipelineFrame(benchmark::State& state, bool survival,
                   int align = ProcessingConfig{}.window_alignment_px) {
  cv::setNumThreads(1);
  const int width = static_cast<int>(state.range(0));
  const int height = width * 3 / 4;
  const double focal = 450.0 * width / 320.0;  // the paper's field of view at any size
  const Calibration cal = DefaultCalibration(width, height, focal);
  ProcessingConfig pc;
  pc.extraction = state.range(1) ? Extraction::kGaussian : Extraction::kMax;
  if (survival) pc.drop_cancelled_rows = CancelledRowPolicy::kAlways;
  pc.window_alignment_px = align;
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
// Both frame sizes, each with integer and sub-pixel extraction.
void FrameSizesAndModes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"width", "subpixel"});
  for (int width : {320, 1280})
    for (int subpixel : {0, 1}) b->Args({width, subpixel});
  b->Unit(benchmark::kMillisecond);
}

void BM_PipelineFrame(benchmark::State& state) { PipelineFrame(state, false); }
BENCHMARK(BM_PipelineFrame)->Apply(FrameSizesAndModes);

// The same frame without the window alignment (processing.window_alignment_px 0,
// core/measure/window_alignment.hpp): its cost is the difference to BM_PipelineFrame, its
// ratio BM_PipelineFrame / BM_PipelineFrameNoAlignment of one run (the synthetic frames have
// no rotation: the alignment searches every shift and takes none).
void BM_PipelineFrameNoAlignment(benchmark::State& state) { PipelineFrame(state, false, 0); }
BENCHMARK(BM_PipelineFrameNoAlignment)->Apply(FrameSizesAndModes);

// The same frame with the line-survival test (issue 15): its cost is the difference to
// BM_PipelineFrame at the same arguments, in the same run.
void BM_PipelineFrameLineSurvival(benchmark::State& state) { PipelineFrame(state, true); }
BENCHMARK(BM_PipelineFrameLineSurvival)
    ->ArgNames({"width", "subpixel"})
    ->Args({320, 1})
    ->Args({1280, 1})
    ->Unit(benchmark::kMillisecond);

// Baseline measured in the same run: copying one BGR frame (what any per-frame consumer
// pays at least once), at the same sizes.
void BM_FrameCopy(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const cv::Mat src(width * 3 / 4, width, CV_8UC3, cv::Scalar(40, 90, 160));
  cv::Mat dst(src.size(), CV_8UC3);
  for (auto _ : state) {
    src.copyTo(dst);
    benchmark::DoNotOptimize(dst.data);
  }
}
BENCHMARK(BM_FrameCopy)->ArgName("width")->Arg(320)->Arg(1280)->Unit(benchmark::kMillisecond);

// The same copy of one frame of kFrames cycled, as BM_PipelineFrame reads its frames: at
// 1280 x 960 the four frames (14.7 MB) are larger than the caches, so each copy reads its
// 3.7 MB from memory (the bound of a core that reads the frame once), where BM_FrameCopy
// copies one frame that stays in the cache.
void BM_FrameCopyCycled(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  std::vector<cv::Mat> src;
  for (int f = 0; f < kFrames; ++f)
    src.emplace_back(width * 3 / 4, width, CV_8UC3, cv::Scalar(40 + f, 90, 160));
  cv::Mat dst(src[0].size(), CV_8UC3);
  std::int64_t index = 0;
  for (auto _ : state) {
    src[index++ % kFrames].copyTo(dst);
    benchmark::DoNotOptimize(dst.data);
  }
}
BENCHMARK(BM_FrameCopyCycled)->ArgName("width")->Arg(320)->Arg(1280)->Unit(benchmark::kMillisecond);

// The red plane alone (ExtractChannel with the exposure, as the pipeline reads every frame)
// over the whole frame, from one frame (`cycled` 0: it stays in the cache) or from one of
// kFrames cycled (1: from memory at 1280 x 960, as BM_PipelineFrame reads them).
void BM_RedPlane(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const int height = width * 3 / 4;
  const Calibration cal = DefaultCalibration(width, height, 450.0 * width / 320.0);
  const int frames = state.range(1) == 0 ? 1 : state.range(1) == 1 ? kFrames : 16;
  std::vector<cv::Mat> bgr(frames);
  for (int f = 0; f < frames; ++f)
    testing::RenderFrame(cal, 0.01 * f, testing::StripeSpec{}, bgr[f]);
  cv::Mat red = cv::Mat::zeros(height, width, CV_8UC1);
  std::int64_t index = 0;
  for (auto _ : state) {
    RedExposure exposure;
    ExtractChannel(bgr[index++ % frames], 2, cv::Rect(0, 0, width, height), red, &exposure);
    benchmark::DoNotOptimize(exposure);
    benchmark::DoNotOptimize(red.data);
  }
  state.counters["px"] = static_cast<double>(width) * height;
}
BENCHMARK(BM_RedPlane)
    ->ArgNames({"width", "cycled"})
    ->ArgsProduct({{320, 1280}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);

// The red difference alone over the auto stripe window, by each kernel (all give the same
// bits): 0 the scalar per-pixel code, 1 eight-lane vectors, 2 the best the processor runs
// (sixteen lanes with AVX2). The ground moved 10 mm.
void BM_RedDifference(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const int height = width * 3 / 4;
  const Calibration cal = DefaultCalibration(width, height, 450.0 * width / 320.0);
  const cv::Rect window = AutoStripeWindows(cal, 0.06).front();
  testing::StripeSpec stripe;
  cv::Mat bgr[2], red[2];
  for (int f = 0; f < 2; ++f) {
    testing::RenderFrame(cal, 0.01 * f, stripe, bgr[f]);
    red[f] = cv::Mat::zeros(height, width, CV_8UC1);
    ExtractChannel(bgr[f], 2, cv::Rect(0, 0, width, height), red[f]);
  }
  const Eigen::Matrix3d h = GroundMotion(cal).PrevFromCur(Eigen::Vector3d(-0.01, 0, 0));
  const DifferenceKernel kernels[] = {DifferenceKernel::kScalar, DifferenceKernel::kVector128,
                                      DifferenceKernel::kBest};
  const DifferenceKernel kernel = kernels[state.range(1)];
  cv::Mat diff(window.size(), CV_16UC1);
  for (auto _ : state) {
    RedDifference(red[1], red[0], window, h, diff, kernel);
    benchmark::DoNotOptimize(diff.data);
  }
  state.counters["px"] = window.area();
}
BENCHMARK(BM_RedDifference)
    ->ArgNames({"width", "kernel"})
    ->Args({320, 0})
    ->Args({320, 1})
    ->Args({320, 2})
    ->Args({1280, 0})
    ->Args({1280, 1})
    ->Args({1280, 2})
    ->Unit(benchmark::kMillisecond);

// The motion search alone, on the ground grid BM_PipelineFrame's plan makes at each width
// (core/measure/pipeline.cpp PlanMotion: a 12-cell patch, searched +-46 x +-12 cells at
// 320 x 240 and +-217 x +-55 at 1280 x 960, every offset at full resolution), by the AVX2
// kernel (1) and the scalar reference (0), which give the same estimate. Texture of
// tests/core/measure/synthetic_frames.hpp at 1 mm per cell, moved 10 cells and 2 rows.
void BM_MotionSearch(benchmark::State& state) {
  const bool wide = state.range(0) == 1280;
  const int range_u = wide ? 217 : 46, range_v = wide ? 55 : 12, patch = 12;
  const cv::Size size(patch + 2 * range_u, patch + 2 * range_v);
  cv::Mat grid[2];
  for (int f = 0; f < 2; ++f) {
    grid[f].create(size, CV_8UC1);
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c)
        grid[f].at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(
            testing::GroundTexture(0.001 * (c - 10 * f), 0.001 * (r - 2 * f)));
  }
  MotionEstimator motion(size, cv::Rect(range_u, range_v, patch, patch), range_u, range_v,
                         state.range(1) == 1);
  for (auto _ : state) {
    const MotionEstimate e = motion.Estimate(grid[1], grid[0]);
    benchmark::DoNotOptimize(e);
  }
  // Checked outside the loop: DoNotOptimize on the estimate's double member (GCC 12,
  // libbenchmark 1.7) left a wrong value in it.
  const MotionEstimate est = motion.Estimate(grid[1], grid[0]);
  if (!est.ok || est.du_px != 10.0 || est.dv_px != 2.0)
    state.SkipWithError("the search missed the texture's shift");
  state.counters["offsets"] = static_cast<double>((2 * range_u + 1) * (2 * range_v + 1));
  state.counters["avx2"] = motion.vector_kernel();
}
BENCHMARK(BM_MotionSearch)
    ->ArgNames({"width", "vector"})
    ->ArgsProduct({{320, 1280}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roughscan::core
