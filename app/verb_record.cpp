#include "app/verb_record.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <system_error>
#include <vector>

#include "app/backend.hpp"
#include "app/fault_guard.hpp"
#include "app/navigation_run.hpp"
#include "app/runner.hpp"
#include "app/profile_report.hpp"
#include "app/progress.hpp"
#include "app/recorded_truth.hpp"
#include "app/scenario_loader.hpp"
#include "app/sweep_store.hpp"
#include "app/verbs.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/pipeline.hpp"
#include "eval/truth_scorer.hpp"
#include "hw/recording.hpp"

namespace roughscan::app {

namespace {

// The recording as a frame observer: every captured frame is written, in order.
class RecordingObserver : public core::FrameObserver {
 public:
  explicit RecordingObserver(hw::RecordingWriter& writer) : writer_(writer) {}
  void OnFrame(const core::Frame& frame, const core::FrameResult*,
               const core::FrameTiming&) override {
    writer_.Write(frame);
  }

 private:
  hw::RecordingWriter& writer_;
};

}  // namespace

std::int64_t RecordScenario(const Scenario& scenario, const std::filesystem::path& out_dir,
                            const std::string& format) {
  if (scenario.backend.rfind("replay:", 0) == 0)
    throw InputError("record: --backend must be sim or hw (a recording is already recorded)");
  // The folder first: a file in its place, or one that cannot be made, is the user's --out.
  std::error_code ec;
  if (std::filesystem::exists(out_dir, ec) && !std::filesystem::is_directory(out_dir, ec))
    throw InputError("--out " + out_dir.string() + ": is a file, not a folder for a recording");
  std::filesystem::create_directories(out_dir, ec);
  if (ec)
    throw InputError("--out " + out_dir.string() + ": cannot create the recording folder (" +
                     ec.message() + ")");
  if (scenario.navigation.enabled) {
    // The navigation loop drives, surveys and turns; every frame is recorded with the
    // platform's odometry and command (app/navigation_run.hpp), and the live run's report
    // goes to live/ inside the recording, to compare a replay with.
    RunOptions options;
    options.out_dir = out_dir / "live";
    options.figures = false;
    options.summary = nullptr;
    std::filesystem::create_directories(options.out_dir);
    NavigationRecordingOptions recording{out_dir, format};
    const RunOutcome outcome = RunNavigation(scenario, options, &recording);
    return outcome.report["navigation"]["frames"].get<std::int64_t>();
  }
  const core::Calibration calibration = CalibrationFor(scenario);
  Backend backend = MakeBackend(scenario, calibration);
  if (backend.platform) backend.platform->SetVelocity(scenario.platform.speed_m_s, 0.0);
  hw::RecordingWriter writer(out_dir.string(), backend.head->calibration(), format);
  // The frame loop without a pipeline: capture -> record, up to the frame budget (or a
  // stop signal, or the camera lost: every frame recorded so far stays replayable).
  RecordingObserver recorder(writer);
  // From the simulator the frames are also measured and scored as `run` does, and each
  // frame's truth, with the exact answers that scoring got, goes before the frame
  // (app/recorded_truth.hpp).
  std::unique_ptr<core::RoughnessPipeline> pipeline;
  std::unique_ptr<QueryLog> log;
  std::unique_ptr<eval::TruthScorer> scorer;
  std::unique_ptr<ProfileParameterObserver> parameters;
  std::unique_ptr<TruthRecorder> truth;
  if (backend.simulator) {
    pipeline = std::make_unique<core::RoughnessPipeline>(
        PipelineCalibration(scenario, backend, calibration), scenario.processing);
    log = std::make_unique<QueryLog>(*backend.simulator);
    scorer = std::make_unique<eval::TruthScorer>(scenario.processing, log.get());
    parameters = std::make_unique<ProfileParameterObserver>(log.get());
    truth = std::make_unique<TruthRecorder>(out_dir, *backend.simulator, log.get());
  }
  GuardedHead head(backend.head, EndlessStream(scenario.backend, scenario.hardware.camera.device),
                   "camera");
  core::FrameLoop loop(head, pipeline.get(), scenario.frames);
  if (truth) {
    loop.AddObserver(*scorer);
    loop.AddObserver(*parameters);
    loop.AddObserver(*truth);
  }
  loop.AddObserver(recorder);
  loop.Run();
  if (head.ended_early()) {
    // partial.json beside frames.jsonl marks the recording as cut short (absent otherwise).
    const EarlyEnd& end = head.early_end();
    nlohmann::ordered_json partial;
    MarkPartial(end, partial);
    WriteFileAtomic(out_dir / "partial.json", partial["partial"].dump(1) + "\n");
    std::fprintf(stderr, "%s\n",
                 EarlyEndLine("record", end, "recording in " + out_dir.string()).c_str());
    throw EarlyEndExit{EarlyEndExitCode(end)};
  }
  return loop.frames();
}

namespace {
struct RecordArgs {
  std::string scenario;
  std::string backend;
  std::string out;
  std::string frames, seed;
  std::vector<std::string> sets;
  std::string format = "png";
};
}  // namespace

void AddRecordVerb(CLI::App& root, VerbAction& action) {
  auto args = std::make_shared<RecordArgs>();
  CLI::App* rec = root.add_subcommand(
      "record",
      "Record frames from the simulator or the real head (replay with --backend replay:DIR)");
  rec->add_option("scenario", args->scenario,
                  "scenario file (YAML); default: the built-in defaults");
  rec->add_option("--backend", args->backend, "sim | hw")
      ->required()
      ->check(CLI::IsMember({"sim", "hw"}));
  rec->add_option("--out", args->out, "recording folder (created; must not hold a recording)")
      ->required();
  rec->add_option("--frames", args->frames, "frames to record (overrides `frames`)");
  rec->add_option("--seed", args->seed, "seed (overrides `seed`)");
  rec->add_option("--set", args->sets, "KEY=VALUE: set a scenario key by its dotted path")
      ->expected(1)
      ->take_all();
  rec->add_option("--format", args->format, "png | exr (linear)")
      ->check(CLI::IsMember({"png", "exr"}));
  rec->callback([args, &action] {
    action = [args] {
      const std::vector<ScenarioOverride> overrides =
          CommandLineOverrides(args->sets, args->seed, args->frames, args->backend);
      const Scenario scenario =
          args->scenario.empty()
              ? LoadScenarioFromText("name: record\n", "(built-in defaults)", overrides)
              : LoadScenario(args->scenario, overrides);
      const std::int64_t n = RecordScenario(scenario, args->out, args->format);
      std::printf("recorded %lld frames (%s backend) to %s\n", static_cast<long long>(n),
                  scenario.backend.c_str(), args->out.c_str());
      return 0;
    };
  });
}

}  // namespace roughscan::app
