// Cost per frame of the exposure loop's metering (core/measure/exposure_control.hpp:
// MeterFrame = the levels of every metered sample + MeterStripe's per-row stripe, both run on
// every frame the head takes, on the robot's camera thread and in the simulator) against one
// copy of the same frame, single thread. A textured frame (levels 20-90 DN) with a red line
// drifting across the rows; 320 x 240 (the simulator's) and 1280 x 960 (a webcam's):
//   bench/exposure_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cstdlib>
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "core/measure/exposure_control.hpp"

namespace roughscan::core {
namespace {

cv::Mat TexturedFrameWithALine(int width, int height) {
  cv::Mat bgr(height, width, CV_8UC3);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> level(20, 90);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      cv::Vec3b& px = bgr.at<cv::Vec3b>(r, c);
      px = cv::Vec3b(static_cast<unsigned char>(level(rng)), static_cast<unsigned char>(level(rng)),
                     static_cast<unsigned char>(level(rng)));
      if (std::abs(c - width / 2 - r / 8) < width / 200 + 2) px = cv::Vec3b(40, 60, 250);
    }
  return bgr;
}

// Third argument: the kernel, 1 the best the processor runs (MeterKernel::kBest), 0 the
// per-pixel reference (the same measurement).
void BM_MeterFrame(benchmark::State& state) {
  const cv::Mat bgr =
      TexturedFrameWithALine(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const MeterKernel kernel = state.range(2) ? MeterKernel::kBest : MeterKernel::kReference;
  for (auto _ : state) benchmark::DoNotOptimize(MeterFrame(bgr, {true, true, true}, 0.01, kernel));
}

void BM_MeterFrameCopy(benchmark::State& state) {
  const cv::Mat bgr =
      TexturedFrameWithALine(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat copy;
  for (auto _ : state) {
    bgr.copyTo(copy);
    benchmark::DoNotOptimize(copy.data);
  }
}

BENCHMARK(BM_MeterFrame)
    ->ArgsProduct({{320}, {240}, {1, 0}})
    ->ArgsProduct({{1280}, {960}, {1, 0}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeterFrameCopy)->Args({320, 240})->Args({1280, 960})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roughscan::core
