// Cost per frame of each stripe extraction (core/measure/stripe_extractor.hpp) on one
// window of a synthetic webcam stripe (tests/core/measure/webcam_stripe.hpp: saturated,
// blooming, speckled), as the pipeline gives it: the 16-bit 8.8 difference. Windows of
// 320 x 240 (a 3 px line, as the simulator's) and 1280 x 960 (a 12 px line, a webcam's);
// single thread. Compare the medians of one run (the ratio to `max` is what docs/roughness.md
// quotes):
//   bench/stripe_extractor_benchmark --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one command line)
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "core/measure/stripe_extractor.hpp"
#include "tests/core/measure/webcam_stripe.hpp"

namespace roughscan::core {
namespace {

// The difference image of one webcam stripe of the given width, in 8.8 fixed point.
cv::Mat WebcamDiff(int width) {
  testing::WebcamStripeSpec spec;
  spec.width = width;
  spec.height = width * 3 / 4;
  spec.line_width_px = 12.0 * width / 1280.0;
  spec.peak_dn = 400;
  spec.seed = 11;
  const testing::WebcamStripe s = testing::MakeWebcamStripe(spec);
  cv::Mat fixed;
  s.diff.convertTo(fixed, CV_16UC1, 256.0);
  return fixed;
}

void BM_ExtractStripe(benchmark::State& state) {
  cv::setNumThreads(1);
  const int width = static_cast<int>(state.range(0));
  const cv::Mat diff = WebcamDiff(width);
  StripeExtractorOptions options;
  options.extraction = static_cast<Extraction>(state.range(1));
  std::vector<double> col(diff.rows);
  std::vector<float> confidence(diff.rows);
  for (auto _ : state) {
    ExtractStripe(diff, 0, options, col, confidence);
    benchmark::DoNotOptimize(col.data());
    benchmark::ClobberMemory();
  }
}
// kind: 0 max, 1 parabola, 2 gaussian, 3 centroid, 4 flanks, 5 cog, 6 steger, 7 apex (the
// Extraction values).
BENCHMARK(BM_ExtractStripe)
    ->ArgNames({"width", "kind"})
    ->ArgsProduct({{320, 1280}, {0, 1, 2, 3, 4, 5, 6, 7}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace roughscan::core
