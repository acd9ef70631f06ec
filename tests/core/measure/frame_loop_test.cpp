// FrameLoop with a scripted fake SensorHead: the budget ends the stream without asking the
// head again, the end of the head's stream ends it once, observers are told in the order
// they were added with the pipeline's result of that very frame, capture-only frames
// reach them without a result and without stepping the pipeline, and ResetChain opens a
// new differencing chain. Frames are the analytic frames of synthetic_frames.hpp, so the
// real pipeline measures them.
#include "core/measure/frame_loop.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "core/base/calibration.hpp"
#include "core/measure/pipeline.hpp"
#include "tests/core/measure/synthetic_frames.hpp"

namespace roughscan::core {
namespace {

// A head that plays `frames` analytic frames (the robot 13 mm further each frame), then
// reports the end of its stream; counts the Capture calls.
class ScriptedHead : public SensorHead {
 public:
  explicit ScriptedHead(int frames) : calibration_(DefaultCalibration()) {
    for (int f = 0; f < frames; ++f) {
      cv::Mat bgr;
      testing::RenderFrame(calibration_, 0.013 * f, testing::StripeSpec{}, bgr);
      script_.push_back(bgr);
    }
  }
  bool Capture(Frame& frame) override {
    ++captures;
    if (next_ >= script_.size()) return false;
    frame.bgr = script_[next_];
    frame.index = static_cast<std::int64_t>(next_);
    frame.time_s = 0.1 * static_cast<double>(next_);
    ++next_;
    return true;
  }
  Status SetLaser(bool) override { return Status::Ok(); }
  Status SetPanTilt(double, double) override { return Status::Ok(); }
  const Calibration& calibration() const override { return calibration_; }

  int captures = 0;

 private:
  Calibration calibration_;
  std::vector<cv::Mat> script_;
  std::size_t next_ = 0;
};

// Writes what it is told into a log shared by all observers: "name:frame:m" for a
// measured frame, "name:frame:c" for a capture-only one, "name:reset", "name:end:N".
class LoggingObserver : public FrameObserver {
 public:
  LoggingObserver(std::string name, std::vector<std::string>& log) : name_(name), log_(log) {}
  void OnFrame(const Frame& frame, const FrameResult* result, const FrameTiming& timing) override {
    log_.push_back(name_ + ":" + std::to_string(frame.index) + (result ? ":m" : ":c"));
    if (result) {
      EXPECT_EQ(result->frame_index, frame.index);
      results.push_back(*result);
    }
    EXPECT_GE(timing.capture_ms, 0.0);
    if (!result) {
      EXPECT_EQ(timing.core_ms, 0.0);
    }
  }
  void OnReset() override { log_.push_back(name_ + ":reset"); }
  void OnEnd(std::int64_t frames) override {
    log_.push_back(name_ + ":end:" + std::to_string(frames));
  }
  std::vector<FrameResult> results;

 private:
  std::string name_;
  std::vector<std::string>& log_;
};

using Log = std::vector<std::string>;

TEST(FrameLoopTest, TheBudgetEndsTheStreamWithoutAskingTheHeadAgain) {
  ScriptedHead head(5);
  RoughnessPipeline pipeline(head.calibration(), ProcessingConfig{});
  Log log;
  LoggingObserver a("a", log);
  FrameLoop loop(head, &pipeline, 3);
  loop.AddObserver(a);
  loop.Run();
  EXPECT_TRUE(loop.ended());
  EXPECT_EQ(loop.frames(), 3);
  EXPECT_EQ(head.captures, 3);
  EXPECT_EQ(log, (Log{"a:0:m", "a:1:m", "a:2:m", "a:end:3"}));
  // Past the end nothing is captured and nobody is told again.
  EXPECT_EQ(loop.Measure(), nullptr);
  EXPECT_FALSE(loop.Capture());
  loop.Stop();
  EXPECT_EQ(head.captures, 3);
  EXPECT_EQ(log.size(), 4u);
}

TEST(FrameLoopTest, TheEndOfTheHeadsStreamEndsTheLoopOnce) {
  ScriptedHead head(2);
  RoughnessPipeline pipeline(head.calibration(), ProcessingConfig{});
  Log log;
  LoggingObserver a("a", log);
  FrameLoop loop(head, &pipeline, 100);
  loop.AddObserver(a);
  EXPECT_NE(loop.Measure(), nullptr);
  EXPECT_NE(loop.Measure(), nullptr);
  EXPECT_FALSE(loop.ended());
  EXPECT_EQ(loop.Measure(), nullptr);  // the head has no third frame
  EXPECT_TRUE(loop.ended());
  loop.Run();
  EXPECT_EQ(head.captures, 3);
  EXPECT_EQ(log, (Log{"a:0:m", "a:1:m", "a:end:2"}));
}

TEST(FrameLoopTest, ObserversAreToldInOrderWithThatFramesResult) {
  ScriptedHead head(3);
  RoughnessPipeline pipeline(head.calibration(), ProcessingConfig{});
  Log log;
  LoggingObserver a("a", log), b("b", log);
  FrameLoop loop(head, &pipeline, 3);
  loop.AddObserver(a);
  loop.AddObserver(b);
  loop.Run();
  EXPECT_EQ(log, (Log{"a:0:m", "b:0:m", "a:1:m", "b:1:m", "a:2:m", "b:2:m", "a:end:3", "b:end:3"}));
  // The first frame opens the chain; the next ones are measured (the pipeline's own
  // behaviour on these frames, seen through the loop).
  ASSERT_EQ(a.results.size(), 3u);
  EXPECT_FALSE(a.results[0].has_measurement);
  EXPECT_TRUE(a.results[1].has_measurement);
  EXPECT_TRUE(a.results[2].has_measurement);
  EXPECT_EQ(b.results[2].instant_variance_m2, a.results[2].instant_variance_m2);
}

TEST(FrameLoopTest, CaptureOnlyFramesReachObserversWithoutStepping) {
  ScriptedHead head(4);
  RoughnessPipeline pipeline(head.calibration(), ProcessingConfig{});
  Log log;
  LoggingObserver a("a", log);
  FrameLoop loop(head, &pipeline, 4);
  loop.AddObserver(a);
  EXPECT_TRUE(loop.Capture());
  EXPECT_TRUE(loop.Capture());
  EXPECT_EQ(loop.frames(), 2);
  EXPECT_EQ(loop.frame().index, 1);
  // The pipeline saw neither: the first measured frame has no previous frame.
  const FrameResult* r = loop.Measure();
  ASSERT_NE(r, nullptr);
  EXPECT_FALSE(r->has_measurement);
  r = loop.Measure();
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->has_measurement);
  EXPECT_EQ(log, (Log{"a:0:c", "a:1:c", "a:2:m", "a:3:m"}));
}

TEST(FrameLoopTest, ResetChainOpensANewDifferencingChain) {
  ScriptedHead head(5);
  RoughnessPipeline pipeline(head.calibration(), ProcessingConfig{});
  Log log;
  LoggingObserver a("a", log), b("b", log);
  FrameLoop loop(head, &pipeline, 5);
  loop.AddObserver(a);
  loop.AddObserver(b);
  loop.Measure();
  ASSERT_TRUE(loop.Measure()->has_measurement);
  ASSERT_TRUE(loop.Measure()->average_variance_m2.size() > 0);
  loop.ResetChain();
  // After the reset: no previous frame and an empty running average.
  const FrameResult* r = loop.Measure();
  ASSERT_NE(r, nullptr);
  EXPECT_FALSE(r->has_measurement);
  EXPECT_TRUE(r->first_of_chain);
  for (double v : r->average_variance_m2) EXPECT_TRUE(std::isnan(v));
  EXPECT_TRUE(loop.Measure()->has_measurement);
  EXPECT_EQ(log[6], "a:reset");
  EXPECT_EQ(log[7], "b:reset");
  EXPECT_EQ(log[8], "a:3:m");
}

TEST(FrameLoopTest, WithoutAPipelineEveryFrameIsCaptureOnly) {
  ScriptedHead head(2);
  Log log;
  LoggingObserver a("a", log);
  FrameLoop loop(head, nullptr, 10);
  loop.AddObserver(a);
  loop.Run();
  EXPECT_EQ(loop.frames(), 2);
  EXPECT_EQ(log, (Log{"a:0:c", "a:1:c", "a:end:2"}));
}

TEST(FrameLoopTest, ANegativeBudgetIsRefusedWithItsValue) {
  ScriptedHead head(0);
  try {
    FrameLoop loop(head, nullptr, -1);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "FrameLoop: max_frames must be >= 0, got -1");
  }
}

}  // namespace
}  // namespace roughscan::core
