#include "app/runner.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "app/backend.hpp"
#include "app/experiments.hpp"
#include "app/progress.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/pipeline.hpp"
#include "core/base/surface_class.hpp"

extern char** environ;

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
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
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Mean of the finite values (NaN when none): the stripes of one frame.
double MeanFinite(const std::vector<double>& values) {
  double sum = 0.0;
  int n = 0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++n;
    }
  return n > 0 ? sum / n : kNaN;
}

void PrintSummary(std::FILE* out, const Scenario& scenario, const RunScores& s,
                  const fs::path& report_path, const std::string& figures_note) {
  std::fprintf(out, "roughscan run: %s, seed %llu, backend %s: %lld frames (%lld measured)\n",
               scenario.name.c_str(), static_cast<unsigned long long>(scenario.seed),
               scenario.backend.c_str(), static_cast<long long>(s.frames),
               static_cast<long long>(s.measured_frames));
  std::fprintf(out, "  scale     est std    true std   error\n");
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
    std::fprintf(out, "  %4.0f mm %s %s %s\n", s.scales_m[i] * 1e3,
                 mm(s.estimated_std_m[i]).c_str(), mm(s.true_std_m[i]).c_str(), err);
  }
  if (s.has_truth)
    std::fprintf(out, "  profile: height RMSE %.3f mm, stripe found on %.1f %% of visible rows\n",
                 s.height_rmse_m * 1e3, 100.0 * s.detected_fraction);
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

  core::RoughnessPipeline pipeline(calibration, scenario.processing);
  // Issue 5: classification, survey, edges, stages (app/experiments.hpp).
  ExperimentRecorder experiments(scenario, calibration, pipeline.stripe_windows());
  core::MultiscaleVariance truth_variance(scenario.processing.scales_m,
                                          scenario.processing.detrend);
  core::MultiscaleResult truth_result;
  Scorer scorer(scenario.processing.scales_m, scenario.processing.running_average_frames);
  const std::size_t scales = scenario.processing.scales_m.size();
  std::vector<double> true_height, truth_per_frame(scales), per_stripe;

  Progress progress("run " + scenario.name, scenario.frames, "frames", options.progress);
  core::Frame frame;
  for (std::int64_t f = 0; f < scenario.frames; ++f) {
    // Render (or capture) the next frame.
    const auto render_start = std::chrono::steady_clock::now();
    if (!backend.head->Capture(frame)) break;
    const double render_ms = MsSince(render_start);

    // The measuring core.
    const auto core_start = std::chrono::steady_clock::now();
    const core::FrameResult& result = pipeline.Step(frame);
    const double core_ms = MsSince(core_start);
    experiments.OnFrame(frame, result, backend.simulator);

    // Ground truth: the true profile at the estimated lateral positions, through the same
    // multiscale computation, per stripe; stripes are averaged like the estimate.
    RowScore rows;
    double distance_m = kNaN, true_shift_px = kNaN;
    std::string true_class = "unknown";
    std::vector<double> truth_span;
    if (backend.simulator) {
      const sim::GroundTruth& truth = backend.simulator->truth();
      distance_m = truth.distance_m;
      true_shift_px = truth.true_shift_px;
      true_class = std::string(core::SurfaceClassName(truth.class_under_stripe));
      std::fill(truth_per_frame.begin(), truth_per_frame.end(), kNaN);
      std::vector<std::vector<double>> stripe_variance(scales);
      for (std::size_t s = 0; s < result.profiles.size(); ++s) {
        const core::Profile& profile = result.profiles[s];
        // A frame that opened a differencing chain had no stripe to find: not a miss.
        if (s < truth.stripes.size() && !result.first_of_chain) {
          const RowScore r = ScoreRows(profile, truth.stripes[s]);
          rows.visible += r.visible;
          rows.detected += r.detected;
          rows.compared += r.compared;
          rows.sum_sq_height_error_m2 += r.sum_sq_height_error_m2;
        }
        if (!result.has_measurement) continue;
        backend.simulator->TrueProfile(static_cast<int>(s), profile.lateral_m, true_height);
        truth_variance.Compute(profile.lateral_m, true_height, truth_result);
        for (std::size_t k = 0; k < scales; ++k)
          stripe_variance[k].push_back(truth_result.variance_m2[k]);
      }
      for (std::size_t k = 0; k < scales; ++k) truth_per_frame[k] = MeanFinite(stripe_variance[k]);
      truth_span = truth_per_frame;
    }
    scorer.Add(result, frame.index, frame.time_s, distance_m, truth_span, rows,
               backend.simulator != nullptr, true_shift_px, true_class, core_ms, render_ms);
    progress.Update(f + 1);
  }
  progress.Finish();

  // Scores, report, series, figures.
  RunOutcome outcome;
  outcome.scores = scorer.Finish();
  outcome.report = BuildReport(scenario, outcome.scores);
  std::vector<FrameScore> frames = scorer.frames();
  experiments.Annotate(frames);
  experiments.AddToReport(frames, options.out_dir, outcome.report);
  WriteRunFiles(options.out_dir, outcome.report, SeriesCsv(scorer.scales_m(), frames));
  outcome.report_path = options.out_dir / "report.json";
  outcome.figures_note = options.figures ? MakeFigures(options.out_dir) : "not requested";
  if (options.summary)
    PrintSummary(options.summary, scenario, outcome.scores, outcome.report_path,
                 outcome.figures_note);
  return outcome;
}

}  // namespace roughscan::app
