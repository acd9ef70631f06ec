#include "core/measure/frame_loop.hpp"

#include <chrono>
#include <stdexcept>
#include <string>

namespace roughscan::core {

namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

FrameLoop::FrameLoop(SensorHead& head, RoughnessPipeline* pipeline, std::int64_t max_frames)
    : head_(head), pipeline_(pipeline), max_frames_(max_frames) {
  if (max_frames < 0)
    throw std::invalid_argument("FrameLoop: max_frames must be >= 0, got " +
                                std::to_string(max_frames));
}

void FrameLoop::AddObserver(FrameObserver& observer) { observers_.push_back(&observer); }

bool FrameLoop::CaptureNext(FrameTiming& timing) {
  if (ended_) return false;
  // The budget first: a head is never asked for a frame the run will not use.
  if (frames_ >= max_frames_) {
    End();
    return false;
  }
  const auto start = std::chrono::steady_clock::now();
  if (!head_.Capture(frame_)) {
    End();
    return false;
  }
  timing.capture_ms = MsSince(start);
  ++frames_;
  return true;
}

const FrameResult* FrameLoop::Measure() {
  FrameTiming timing;
  if (!CaptureNext(timing)) return nullptr;
  const FrameResult* result = nullptr;
  if (pipeline_) {
    const auto start = std::chrono::steady_clock::now();
    result = &pipeline_->Step(frame_);
    timing.core_ms = MsSince(start);
  }
  for (FrameObserver* o : observers_) o->OnFrame(frame_, result, timing);
  return result;
}

bool FrameLoop::Capture() {
  FrameTiming timing;
  if (!CaptureNext(timing)) return false;
  for (FrameObserver* o : observers_) o->OnFrame(frame_, nullptr, timing);
  return true;
}

void FrameLoop::Run() {
  while (!ended_) Measure();
}

void FrameLoop::ResetChain() {
  if (pipeline_) pipeline_->Reset();
  for (FrameObserver* o : observers_) o->OnReset();
}

void FrameLoop::Stop() {
  if (!ended_) End();
}

void FrameLoop::End() {
  ended_ = true;
  for (FrameObserver* o : observers_) o->OnEnd(frames_);
}

}  // namespace roughscan::core
