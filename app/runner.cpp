#include "app/runner.hpp"
#include "app/stripe_visibility.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "app/backend.hpp"
#include "app/experiments.hpp"
#include "app/fault_guard.hpp"
#include "app/progress.hpp"
#include "app/run_timing.hpp"
#include "app/stripe_visibility.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/pipeline.hpp"
#include "eval/truth_scorer.hpp"

extern char** environ;

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;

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
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void PrintSummary(std::FILE* out, const Scenario& scenario, const eval::RunScores& s,
                  const fs::path& report_path, const std::string& figures_note) {
  std::fprintf(out, "roughscan run: %s, seed %llu, backend %s: %lld frames (%lld measured)\n",
               scenario.name.c_str(), static_cast<unsigned long long>(scenario.seed),
               scenario.backend.c_str(), static_cast<long long>(s.frames),
               static_cast<long long>(s.measured_frames));
  std::fprintf(out, "  scale     est std  ground std  paired std  error (vs ground)\n");
  for (std::size_t i = 0; i < s.scales_m.size(); ++i) {
    const auto mm = [](double v) {
      char buf[32];
      if (std::isfinite(v))
        std::snprintf(buf, sizeof buf, "%7.3f mm", v * 1e3);
      else
        std::snprintf(buf, sizeof buf, "%10s", "-");
      return std::string(buf);
    };
    char err[32] = "      -";
    if (std::isfinite(s.relative_error[i]))
      std::snprintf(err, sizeof err, "%+6.1f %%", 100.0 * s.relative_error[i]);
    std::fprintf(out, "  %4.0f mm %s  %s  %s %s\n", s.scales_m[i] * 1e3,
                 mm(s.estimated_std_m[i]).c_str(), mm(s.ground_true_std_m[i]).c_str(),
                 mm(s.paired_true_std_m[i]).c_str(), err);
  }
  if (s.has_truth)
    std::fprintf(out,
                 "  profile: height RMSE %.3f mm, stripe found on %.1f %% of visible rows, "
                 "%.1f %% of the stripe hidden from the camera, %.1f %% without a height\n",
                 s.height_rmse_m * 1e3, 100.0 * s.detected_fraction, 100.0 * s.hidden_fraction,
                 100.0 * s.missing_fraction);
  std::fprintf(out, "  timing (median per frame): core %.3f ms, render %.2f ms\n", s.core_ms_median,
               s.render_ms_median);
  std::fprintf(out, "  report: %s (series.csv beside it)\n", report_path.string().c_str());
  std::fprintf(out, "  figures: %s\n", figures_note.c_str());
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

std::string MakeFigures(const fs::path& out_dir) {
  // Debian's interpreter, which has python3-matplotlib (the first python3 on PATH may not).
  const std::string python = "/usr/bin/python3";
  if (::access(python.c_str(), X_OK) != 0) return "skipped (" + python + " not found)";
  if (RunProgram({python, "-c", "import matplotlib"}, true) != 0)
    return "skipped (python3-matplotlib is not installed; apt-get install python3-matplotlib)";
  const fs::path script = FigureScript();
  if (script.empty()) return "skipped (scripts/figures.py not found)";
  if (RunProgram({python, script.string(), out_dir.string()}, false) != 0)
    return "failed (" + script.string() + " reported an error above)";
  return "written to " + (out_dir / "figures").string();
}

RunOutcome RunScenario(const Scenario& scenario, const RunOptions& options) {
  const core::Calibration scenario_calibration = CalibrationFor(scenario);
  Backend backend = MakeBackend(scenario, scenario_calibration);
  const core::Calibration calibration =
      PipelineCalibration(scenario, backend, scenario_calibration);
  if (backend.platform) backend.platform->SetVelocity(scenario.platform.speed_m_s, 0.0);

  // The one frame loop: capture -> pipeline -> observers (truth scoring, the issue 5
  // experiments of app/experiments.hpp, progress), until the head or the budget ends.
  core::RoughnessPipeline pipeline(calibration, scenario.processing,
                                   {.debug_view = ExperimentRecorder::NeedsDebugView(scenario)});
  eval::TruthScorer scorer(scenario.processing, backend.simulator);
  ExperimentRecorder experiments(scenario, pipeline.stripe_windows(), backend.simulator);
  Progress progress("run " + scenario.name, scenario.frames, "frames", options.progress);
  FrameProgress frame_progress(progress);
  GuardedHead head(backend.head, scenario.backend == "hw",
                   scenario.backend == "hw" ? "camera" : scenario.backend);
  core::FrameLoop loop(head, &pipeline, scenario.frames);
  loop.AddObserver(scorer);
  loop.AddObserver(experiments);
  loop.AddObserver(frame_progress);
  RunTimingObserver run_timing(scenario.frames);
  loop.AddObserver(run_timing);
  StripeVisibilityObserver visibility;  // issue 24: one warning when the stripe is not seen
  loop.AddObserver(visibility);
  loop.Run();
  progress.Finish();

  // Scores, report, series, figures.
  RunOutcome outcome;
  outcome.scores = scorer.Finish();
  outcome.report = BuildReport(scenario, outcome.scores);
  std::vector<eval::FrameScore> frames = scorer.frames();
  experiments.Annotate(frames);
  experiments.AddToReport(frames, options.out_dir, outcome.report);
  run_timing.AddTo(outcome.report["timing"]);
  if (head.ended_early()) MarkPartial(head.early_end(), outcome.report);
  AddStripeVisibility(
      visibility.Input(scenario.sensor.laser.power_mw, scenario.lighting.sun.irradiance_w_m2,
                       scenario.sensor.camera.bandpass_nm),
      outcome.report, options.summary);
  WriteRunFiles(options.out_dir, outcome.report, SeriesCsv(scorer.scorer().scales_m(), frames));
  outcome.report_path = options.out_dir / "report.json";
  if (head.ended_early()) {
    // What was measured is written (no figures: a stopped run should end promptly).
    std::fprintf(
        stderr, "%s\n",
        EarlyEndLine("run", head.early_end(), "report in " + outcome.report_path.string()).c_str());
    throw EarlyEndExit(EarlyEndExitCode(head.early_end()));
  }
  outcome.figures_note = options.figures ? MakeFigures(options.out_dir) : "not requested";
  if (options.summary)
    PrintSummary(options.summary, scenario, outcome.scores, outcome.report_path,
                 outcome.figures_note);
  return outcome;
}

}  // namespace roughscan::app
