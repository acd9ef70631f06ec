// The ground truth of a simulator recording (docs/hardware.md, "Recordings"): what
// eval::TruthScorer reads of each frame, kept beside the frames so that replaying the
// recording scores like the live run.
//
// truth.jsonl, one JSON line per recorded frame, written before the frame's line in
// frames.jsonl (so every replayable frame has its truth; a cut last line is skipped):
//   {"frame":12,"distance_m":..,"true_shift_px":..,"class":"gravel","pose":[x_m,y_m,yaw_rad],
//    "stripes":[{"lateral_m":[..],"height_m":[..],"lit":[..],"visible":[..],"col_px":[..],
//                "profile_y0_m":..,"profile_dy_m":..,"profile_z_m":[..]}, ...]}
// Per stripe the per-row truth (sim::StripeTruth; null for NaN) and the true profile
// (Simulator::TrueProfile) sampled every kTrueProfileStep_m from profile_y0_m over the
// stripe's lateral span plus 5 % each side; and "queries": every TrueProfile call the
// recorder's own scoring made on the frame ({stripe, lateral_m, height_m}: `record` runs
// the pipeline with the scenario's processing and scores it as `run` does). Replay answers
// a TrueProfile call whose positions equal a recorded query exactly (a replay with the
// recording's processing: the same profiles, bit for bit) with the recorded heights, and
// any other by linear interpolation of the samples (NaN outside them or next to a NaN
// sample; about 0.5 % on the 10 mm std of the quickstart fBm, whose true profile is not
// linear between 0.25 mm samples). Numbers are shortest round-trip, so they read back
// exactly. Not kept: the per-pixel depth and label images, which truth scoring does not read.
#pragma once

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/measure/frame_loop.hpp"
#include "sim/simulator.hpp"

namespace roughscan::app {

// Spacing of the kept true profile (the terrains' finest resolution is 1 mm).
inline constexpr double kTrueProfileStep_m = 0.25e-3;

// The file name inside the recording folder.
inline constexpr const char* kTruthFileName = "truth.jsonl";

// The simulator as a TruthSource that keeps every TrueProfile call of the current frame
// (the recorder's scoring queries), for TruthRecorder to write.
class QueryLog : public sim::TruthSource {
 public:
  explicit QueryLog(const sim::Simulator& simulator) : simulator_(simulator) {}
  const sim::GroundTruth& truth() const override { return simulator_.truth(); }
  void TrueProfile(int stripe, const std::vector<double>& lateral_m,
                   std::vector<double>& height_m) const override;

  struct Query {
    int stripe = 0;
    std::vector<double> lateral_m, height_m;
  };
  const std::vector<Query>& queries() const { return queries_; }
  void Clear() const { queries_.clear(); }

 private:
  const sim::Simulator& simulator_;
  mutable std::vector<Query> queries_;
};

// Writes truth.jsonl while recording from the simulator; add it to the loop after the
// scoring observers that use `log` and before the frame writer. Throws std::runtime_error
// naming the file when it cannot be written.
class TruthRecorder : public core::FrameObserver {
 public:
  TruthRecorder(const std::filesystem::path& dir, const sim::Simulator& simulator,
                const QueryLog* log = nullptr);
  ~TruthRecorder() override;
  TruthRecorder(const TruthRecorder&) = delete;
  TruthRecorder& operator=(const TruthRecorder&) = delete;

  void OnFrame(const core::Frame& frame, const core::FrameResult*,
               const core::FrameTiming&) override;

 private:
  std::filesystem::path path_;
  const sim::Simulator& simulator_;
  const QueryLog* log_;
  std::FILE* file_ = nullptr;
};

// A recording's kept truth as a TruthSource. Add it to the replay's loop before the truth
// scorer: on each frame it selects that frame's truth (by frame index).
class RecordedTruth : public sim::TruthSource, public core::FrameObserver {
 public:
  // Reads DIR/truth.jsonl. Throws InputError "PATH:LINE: ..." for a bad line other than a
  // cut last one.
  explicit RecordedTruth(const std::filesystem::path& dir);

  void OnFrame(const core::Frame& frame, const core::FrameResult*,
               const core::FrameTiming&) override;
  const sim::GroundTruth& truth() const override { return current_->truth; }
  void TrueProfile(int stripe, const std::vector<double>& lateral_m,
                   std::vector<double>& height_m) const override;

  std::size_t frames() const { return frames_.size(); }

 private:
  struct SampledProfile {
    double y0_m = 0.0, dy_m = 0.0;
    std::vector<double> z_m;
  };
  struct FrameTruth {
    sim::GroundTruth truth;
    std::vector<SampledProfile> profiles;  // per stripe
    std::vector<QueryLog::Query> queries;  // the recorder's exact answers
  };
  std::map<std::int64_t, FrameTruth> frames_;
  FrameTruth empty_;
  const FrameTruth* current_ = &empty_;
};

// True when DIR holds a truth.jsonl.
bool HasRecordedTruth(const std::filesystem::path& dir);

}  // namespace roughscan::app
