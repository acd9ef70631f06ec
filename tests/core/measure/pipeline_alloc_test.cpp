// No heap allocation per frame after warm-up: this binary replaces the global operator new
// to count allocations while RoughnessPipeline::Step runs.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "core/measure/pipeline.hpp"
#include "tests/core/measure/synthetic_frames.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replacements pair malloc with free; GCC at -O1 (the tests' level, tests/CMakeLists.txt)
// sees free() on what `operator new` returned and warns, which is a false alarm here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace roughscan::core {
namespace {

long CountStepAllocations(const ProcessingConfig& pc, const Calibration& cal, int frames,
                          const PipelineOptions& options = {}) {
  RoughnessPipeline pipeline(cal, pc, options);
  testing::StripeSpec stripe;
  stripe.height_of_lateral = [](double y) { return 0.003 * std::sin(y / 0.013); };
  // Frames rendered beforehand, so only Step is counted.
  std::vector<cv::Mat> images(frames);
  for (int f = 0; f < frames; ++f) testing::RenderFrame(cal, 0.011 * f, stripe, images[f]);
  long after_warmup = 0;
  for (int f = 0; f < frames; ++f) {
    Frame frame;
    frame.bgr = images[f];
    frame.index = f;
    const long before = g_allocations.load();
    const FrameResult& r = pipeline.Step(frame);
    if (f >= 2) {
      after_warmup += g_allocations.load() - before;
      EXPECT_TRUE(r.has_measurement);
    }
  }
  return after_warmup;
}

TEST(PipelineAllocTest, TheDebugViewAllocatesNothingEither) {
  EXPECT_EQ(CountStepAllocations(ProcessingConfig{}, DefaultCalibration(), 8, {.debug_view = true}),
            0);
}

TEST(PipelineAllocTest, StepAllocatesNothingAfterWarmUp) {
  const Calibration cal = DefaultCalibration();
  // Every variant starts as a copy of one default config: GCC 12 reports a false
  // -Wmaybe-uninitialized on each inlined default constructor (the scales_m initializer
  // list) when several are built in one function.
  const ProcessingConfig defaults;
  for (const Extraction extraction : {Extraction::kMax, Extraction::kGaussian}) {
    ProcessingConfig pc = defaults;
    pc.extraction = extraction;
    EXPECT_EQ(CountStepAllocations(pc, cal, 8), 0) << ChoiceName(extraction);
  }
  ProcessingConfig robust = defaults;
  robust.detrend = Detrend::kHuber;
  robust.triangulation = TriangulationMode::kLinear;
  EXPECT_EQ(CountStepAllocations(robust, cal, 5), 0);
  EXPECT_EQ(CountStepAllocations(defaults, DefaultCalibration(320, 240, 450, 3, 0.03), 5), 0);
  // The beyond-paper profile cleaning and window statistic (the experiment scenarios' setting).
  ProcessingConfig cleaned = defaults;
  cleaned.extraction = Extraction::kGaussian;
  cleaned.stripe_signal = StripeSignal::kRedGreen;
  cleaned.despike = Despike::kHampel;
  cleaned.window_variance = WindowVariance::kMad;
  cleaned.motion_channel = MotionChannel::kRed;
  EXPECT_EQ(CountStepAllocations(cleaned, cal, 5), 0);
}

// The counter itself works (so the zero above means something).
TEST(PipelineAllocTest, CounterSeesAllocations) {
  const long before = g_allocations.load();
  auto* v = new std::vector<int>(100);
  EXPECT_GE(g_allocations.load() - before, 2);
  delete v;
}

}  // namespace
}  // namespace roughscan::core
