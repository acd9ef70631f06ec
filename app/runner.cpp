#include "app/runner.hpp"
#include "app/stripe_visibility.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "app/backend.hpp"
#include "app/experiments.hpp"
#include "app/fault_guard.hpp"
#include "app/profile_report.hpp"
#include "app/progress.hpp"
#include "app/report_html.hpp"
#include "app/run_summary.hpp"
#include "app/run_timing.hpp"
#include "app/stripe_frame.hpp"
#include "app/sweep_store.hpp"
#include "app/stripe_visibility.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/pipeline.hpp"
#include "eval/truth_scorer.hpp"

extern char** environ;

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;

// The exit status of a child (-1 when it died of a signal or cannot be waited for).
int WaitFor(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs argv[0] with the arguments, stdout/stderr inherited; returns the exit status
// (-1 when it could not start or died of a signal).
int RunProgram(const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet) {
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  return WaitFor(pid);
}

}  // namespace

fs::path FigureScript() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed =
        exe.parent_path().parent_path() / "share" / "roughscan" / "scripts" / "figures.py";
    if (fs::exists(installed, ec)) return installed;
  }
  const fs::path source = fs::path(ROUGHSCAN_SOURCE_DIR) / "scripts" / "figures.py";
  if (fs::exists(source, ec)) return source;
  return {};
}

namespace {

// Debian's interpreter, which has python3-matplotlib (the first python3 on PATH may not).
constexpr const char* kPython = "/usr/bin/python3";
// One interpreter start: the script exits 3 when it cannot import matplotlib (a separate
// `import matplotlib` check cost a second start, 0.17 s CPU).
constexpr int kMissingMatplotlib = 3;

// Why the figures cannot be made at all ("" when they can), with the script in `script`.
std::string FiguresUnavailable(fs::path& script) {
  if (::access(kPython, X_OK) != 0) return std::string("skipped (") + kPython + " not found)";
  script = FigureScript();
  if (script.empty()) return "skipped (scripts/figures.py not found)";
  return "";
}

std::string FigureNote(int status, const fs::path& out_dir) {
  if (status == kMissingMatplotlib)
    return "skipped (python3-matplotlib is not installed; apt-get install python3-matplotlib)";
  if (status != 0) return "failed (scripts/figures.py reported an error above)";
  return "written to " + (out_dir / "figures").string();
}

}  // namespace

std::string MakeFigures(const fs::path& out_dir) {
  fs::path script;
  if (std::string why = FiguresUnavailable(script); !why.empty()) return why;
  return FigureNote(RunProgram({kPython, script.string(), out_dir.string()}, false), out_dir);
}

FigureProcess::FigureProcess(const fs::path& out_dir, bool requested, bool early)
    : requested_(requested), out_dir_(out_dir) {
  if (!requested || !early) return;
  fs::path script;
  skipped_ = FiguresUnavailable(script);
  if (!skipped_.empty()) return;
  // A socket rather than a pipe: writing to a script that already exited (matplotlib
  // missing) is then an error value (MSG_NOSIGNAL), not a SIGPIPE. Both ends close on exec
  // (so no other child holds the script's input open); the child's copy is its stdin.
  int ends[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0) return;
  const std::string script_path = script.string(), dir = out_dir.string();
  std::vector<char*> argv = {const_cast<char*>(kPython), const_cast<char*>(script_path.c_str()),
                             const_cast<char*>("--wait"), const_cast<char*>(dir.c_str()),
                             nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, ends[1], 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, kPython, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(ends[1]);
  if (rc != 0) {
    ::close(ends[0]);
    return;  // Draw() falls back to a plain start
  }
  socket_ = ends[0];
  pid_ = pid;
}

FigureProcess::~FigureProcess() { Stop(); }

void FigureProcess::Stop() {
  // Never told to draw: the run failed or ended early, and should end promptly (the
  // script may still be importing matplotlib): stopped, not waited out.
  if (pid_ > 0 && !told_) ::kill(pid_, SIGTERM);
  if (socket_ >= 0) ::close(socket_);
  socket_ = -1;
  if (pid_ > 0) WaitFor(pid_);
  pid_ = -1;
}

void FigureProcess::Tell() {
  if (socket_ < 0) return;
  static constexpr char kGo[] = "draw\n";
  told_ = ::send(socket_, kGo, sizeof kGo - 1, MSG_NOSIGNAL) ==
          static_cast<ssize_t>(sizeof kGo - 1);
  ::close(socket_);
  socket_ = -1;
}

std::string FigureProcess::Draw() {
  if (!requested_) return "not requested";
  if (!skipped_.empty()) return skipped_;
  if (pid_ <= 0) return MakeFigures(out_dir_);
  Tell();
  const bool told = told_;
  const int status = WaitFor(pid_);
  pid_ = -1;
  // Not told (it had exited: no matplotlib, or an early error it printed): its status.
  if (!told && status == 0) return "failed (scripts/figures.py exited before drawing)";
  return FigureNote(status, out_dir_);
}

EdgeStop EdgeStopOf(const sim::Simulator* simulator) {
  EdgeStop edge;
  if (simulator && simulator->stopped_at_terrain_edge()) {
    edge.stopped = true;
    edge.x_m = simulator->truth().pose.x_m;
    edge.y_m = simulator->truth().pose.y_m;
  }
  if (simulator && simulator->started_off_terrain()) {
    edge.started_off = true;
    edge.reach_ahead_m = simulator->footprint_reach_m().x();
    edge.reach_side_m = simulator->footprint_reach_m().y();
  }
  return edge;
}

void FinishReport(const Scenario& scenario, RunOutcome& outcome) {
  outcome.report["warnings"] = outcome.health.ToJson();
  outcome.checks = EvaluateChecks(scenario.checks, outcome.report);
  outcome.report["checks"] = ChecksToJson(outcome.checks);
}

void PrintVerdicts(const RunOptions& options, const RunOutcome& outcome) {
  PrintChecks(options.summary, outcome.checks);
  if (options.summary) std::fflush(options.summary);
  outcome.health.Print(options.warnings);
}

RunOutcome RunScenario(const Scenario& scenario, const RunOptions& options) {
  // The run's set-up (the world: terrain and simulator, or the camera or recording) and
  // its frames are timed for the report's `timing` (setup_s, frames_s): a sweep of short
  // runs prints them per run (app/sweep_runner.cpp).
  using Clock = std::chrono::steady_clock;
  const auto setup_start = Clock::now();
  // The figure script imports while the frames run (not on the robot's camera, where the
  // frames keep the CPU).
  FigureProcess figures(options.out_dir, options.figures, scenario.backend != "hw");
  const core::Calibration scenario_calibration = CalibrationFor(scenario);
  const auto world_start = Clock::now();
  Backend backend = MakeBackend(scenario, scenario_calibration, options.terrain_cache);
  const auto world_end = Clock::now();
  const core::Calibration calibration =
      PipelineCalibration(scenario, backend, scenario_calibration);
  if (backend.platform) backend.platform->SetVelocity(scenario.platform.speed_m_s, 0.0);

  // The one frame loop: capture -> pipeline -> observers (truth scoring, the issue 5
  // experiments of app/experiments.hpp, progress), until the head or the budget ends.
  std::optional<core::RoughnessPipeline> pipeline_slot;
  core::RoughnessPipeline& pipeline =
      BuildPipeline(pipeline_slot, scenario, calibration,
                    {.debug_view = ExperimentRecorder::NeedsDebugView(scenario)});
  eval::TruthScorer scorer(scenario.processing, backend.truth());
  ExperimentRecorder experiments(scenario, pipeline.stripe_windows(), backend.truth());
  Progress progress("run " + scenario.name, scenario.frames, "frames", options.progress);
  FrameProgress frame_progress(progress);
  GuardedHead head(backend.head, EndlessStream(scenario.backend, scenario.hardware.camera.device),
                   scenario.backend == "hw" ? "camera" : scenario.backend);
  core::FrameLoop loop(head, &pipeline, scenario.frames);
  if (backend.recorded_truth) loop.AddObserver(*backend.recorded_truth);  // before the scorer
  loop.AddObserver(scorer);
  ProfileParameterObserver profile_parameters(backend.truth());  // Ra, Rq, ..., Hurst
  loop.AddObserver(profile_parameters);
  StripeFrameObserver stripe_frame(backend.truth(), scenario.frames);  // report.html's frame
  loop.AddObserver(stripe_frame);
  loop.AddObserver(experiments);
  loop.AddObserver(frame_progress);
  RunTimingObserver run_timing(scenario.frames);
  loop.AddObserver(run_timing);
  StripeVisibilityObserver visibility;  // issue 24: one warning when the stripe is not seen
  loop.AddObserver(visibility);
  HealthMonitor health;
  loop.AddObserver(health);
  const auto frames_start = Clock::now();
  loop.Run();
  const auto frames_end = Clock::now();
  progress.Finish();

  // Scores, report, series, figures.
  RunOutcome outcome;
  outcome.scores = scorer.Finish();
  outcome.report = BuildReport(scenario, outcome.scores);
  std::vector<eval::FrameScore> frames = scorer.frames();
  experiments.Annotate(frames);
  experiments.AddToReport(frames, options.out_dir, outcome.report);
  run_timing.AddTo(outcome.report["timing"]);
  outcome.report["timing"]["setup_s"] =
      std::chrono::duration<double>(frames_start - setup_start).count();
  outcome.report["timing"]["world_s"] =
      std::chrono::duration<double>(world_end - world_start).count();
  outcome.report["timing"]["frames_s"] =
      std::chrono::duration<double>(frames_end - frames_start).count();
  profile_parameters.AddToReport(scenario, outcome.scores, frames, outcome.report);
  stripe_frame.AddToReport(outcome.report);
  if (head.ended_early()) MarkPartial(head.early_end(), outcome.report);
  // The exposure loop's stripe-visibility diagnosis (report `exposure`); its line joins the
  // run's warnings unless the health check already said the stripe was not found.
  const StripeVisibilityInput seen =
      visibility.Input(scenario.sensor.laser.power_mw, scenario.lighting.sun.irradiance_w_m2,
                       scenario.sensor.camera.bandpass_nm);
  AddStripeVisibility(seen, outcome.report, nullptr);
  FrameHealth frame_health = health.stats();
  frame_health.stripe_contrast = seen.stripe_contrast;
  AssessRecording(backend.recording_notes, outcome.health);
  AssessRun(scenario, outcome.scores, frame_health, EdgeStopOf(backend.simulator),
            outcome.health);
  const Json& exposure_warning = outcome.report["exposure"]["warning"];
  if (exposure_warning.is_string() && !outcome.health.Has("stripe_not_found"))
    outcome.health.Add("stripe_not_visible", exposure_warning.get<std::string>());
  FinishReport(scenario, outcome);
  // timing.finish_s: from the last frame to the report's writing, and with figures to their
  // end (report.json is written again then: the figure script reads the first one).
  const auto finish_s = [&] {
    return std::chrono::duration<double>(Clock::now() - frames_end).count();
  };
  outcome.report["timing"]["finish_s"] = finish_s();
  WriteRunFiles(options.out_dir, outcome.report, SeriesCsv(scorer.scorer().scales_m(), frames));
  outcome.report_path = options.out_dir / "report.json";
  if (head.ended_early()) {
    // What was measured is written (no figures: a stopped run should end promptly).
    std::fprintf(
        stderr, "%s\n",
        EarlyEndLine("run", head.early_end(), "report in " + outcome.report_path.string()).c_str());
    throw EarlyEndExit{EarlyEndExitCode(head.early_end())};
  }
  figures.Tell();  // it draws while the stripe frame is written
  stripe_frame.WriteFigure(options.out_dir, options.figures);
  outcome.figures_note = figures.Draw();
  WriteReportHtml(options.out_dir, outcome.report, scenario);
  if (options.figures) {
    outcome.report["timing"]["finish_s"] = finish_s();
    WriteFileAtomic(outcome.report_path, outcome.report.dump(2) + "\n");
  }
  if (options.summary)
    PrintRunSummary(options.summary, outcome.report, outcome.report_path, outcome.figures_note);
  PrintVerdicts(options, outcome);
  return outcome;
}

}  // namespace roughscan::app
