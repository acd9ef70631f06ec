// The one frame loop of roughscan (docs/design.md §3): capture -> RoughnessPipeline::Step
// -> observers. Every verb that processes frames (run, navigation, templates, record,
// replay) drives its frames through a FrameLoop; what a verb does with a frame (score it
// against truth, record it, classify it, show progress) is a FrameObserver. The loop knows
// only core interfaces, so it runs the same on the simulator, the hardware and a recording.
#pragma once

#include <cstdint>
#include <vector>

#include "core/base/frame.hpp"
#include "core/base/sensor_head.hpp"
#include "core/measure/pipeline.hpp"

namespace roughscan::core {

// Wall time of one frame's two halves, milliseconds.
struct FrameTiming {
  double capture_ms = 0.0;  // SensorHead::Capture (render, camera read or replay)
  double core_ms = 0.0;     // RoughnessPipeline::Step (0 when the frame was not measured)
};

// Told about every frame the loop captures, in order.
class FrameObserver {
 public:
  virtual ~FrameObserver() = default;
  // A frame was captured; `result` is the pipeline's result when the frame was measured,
  // null when it was captured without measuring (turning in place, no pipeline). Both
  // references are valid only during the call.
  virtual void OnFrame(const Frame& frame, const FrameResult* result,
                       const FrameTiming& timing) = 0;
  // The pipeline's differencing chain and running average were reset (a new drive).
  virtual void OnReset() {}
  // The stream ended: the head had no more frames or the frame budget was spent.
  virtual void OnEnd(std::int64_t /*frames*/) {}
};

class FrameLoop {
 public:
  // `pipeline` may be null (a loop that only captures, e.g. recording raw frames).
  // `max_frames` is the frame budget: once that many frames were captured, the next
  // request ends the stream without asking the head. Throws std::invalid_argument when
  // max_frames < 0.
  FrameLoop(SensorHead& head, RoughnessPipeline* pipeline, std::int64_t max_frames);
  FrameLoop(const FrameLoop&) = delete;
  FrameLoop& operator=(const FrameLoop&) = delete;

  // Observers are told in the order they were added; they must outlive the loop's use.
  void AddObserver(FrameObserver& observer);

  // Captures the next frame, steps the pipeline, tells the observers and returns the
  // result (valid until the next call), or null when the stream has ended (then OnEnd
  // has been called once). Without a pipeline it behaves like Capture() and returns null.
  const FrameResult* Measure();
  // Captures the next frame without measuring it and tells the observers (result null);
  // false when the stream has ended. The pipeline does not see the frame: the next
  // measured frame is differenced with the last measured one, so call ResetChain() when
  // the view changed in between (a turn, a survey).
  bool Capture();
  // Measure() until the stream ends.
  void Run();
  // Resets the pipeline (a new differencing chain, an empty running average) and tells
  // the observers (OnReset).
  void ResetChain();
  // Ends the stream now (OnEnd is called once, if not already).
  void Stop();

  bool ended() const { return ended_; }
  std::int64_t frames() const { return frames_; }  // frames captured so far
  std::int64_t max_frames() const { return max_frames_; }
  const Frame& frame() const { return frame_; }  // the last frame captured
  SensorHead& head() { return head_; }

 private:
  bool CaptureNext(FrameTiming& timing);
  void End();

  SensorHead& head_;
  RoughnessPipeline* pipeline_;
  std::int64_t max_frames_;
  std::int64_t frames_ = 0;
  bool ended_ = false;
  Frame frame_;
  std::vector<FrameObserver*> observers_;
};

}  // namespace roughscan::core
