#include "app/navigation_run.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "app/backend.hpp"
#include "app/fault_guard.hpp"
#include "app/navigation_degradation.hpp"
#include "app/navigation_scoring.hpp"
#include "app/progress.hpp"
#include "app/report.hpp"
#include "app/recorded_truth.hpp"
#include "app/report_html.hpp"
#include "app/sweep.hpp"
#include "app/sweep_store.hpp"
#include "app/verbs.hpp"
#include "core/base/math.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/pipeline.hpp"
#include "core/navigation/navigation_behaviour.hpp"
#include "eval/scoring.hpp"
#include "eval/truth_scorer.hpp"
#include "hw/recording.hpp"
#include "hw/replay.hpp"
#include "sim/path_layout.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;
using core::kNaN;  // core/base/math.hpp

// The navigation and survey sections of report.json.
void AddNavigationReport(const Scenario& scenario, const core::NavigationBehaviour& behaviour,
                         const PathScorer& path, const SurveyScorer& surveys,
                         const GraphBaseline* baseline, std::int64_t frames, Json& report) {
  const core::NavigationConfig& nav = scenario.navigation;
  const core::NavigationTally& tally = behaviour.tally();
  Json& n = report["navigation"];
  n["distance_followed_m"] = JsonNumber(path.followed_m());
  n["on_path_fraction"] = JsonNumber(path.on_path_fraction());
  n["cross_track_error_mean_m"] = JsonNumber(path.cross_track_mean_m());
  n["cross_track_error_max_m"] = JsonNumber(path.cross_track_max_m());
  n["reached_path_end"] = path.reached_end();
  n["left_path"] = path.left_path();
  n["turned_back"] = path.turned_back();
  n["path_end_x_m"] = JsonNumber(path.end_x_m());
  n["driven_m"] = JsonNumber(path.driven_m());
  n["surveys"] = tally.surveys;
  n["drives"] = tally.drives;
  n["rotations"] = tally.rotations;
  n["frames"] = frames;
  n["stop"] =
      path.stop_rule().empty() ? std::string(core::ChoiceName(tally.stop)) : path.stop_rule();
  n["survey_step_ms_median"] = JsonNumber(eval::Median(surveys.step_ms()));
  n["segmenter"] = std::string(core::ChoiceName(nav.segmentation.segmenter));
  n["colour_memory_entries"] = behaviour.labeller().memory().size();
  Json memory = Json::array();
  for (const core::ColourMemoryEntry& e : behaviour.labeller().memory())
    memory.push_back({{"mean_bgr", {e.mean_bgr[0], e.mean_bgr[1], e.mean_bgr[2]}},
                      {"roughness_m", JsonNumber(e.roughness_m)},
                      {"observations", e.observations}});
  n["colour_memory"] = memory;
  Json& sv = report["survey"];
  const PixelScore& csc = surveys.csc_pixels();
  sv["traversable_pixel_accuracy"] = JsonNumber(csc.Accuracy());
  sv["pixels_scored"] = csc.pixels;
  sv["traversable_recall"] = JsonNumber(csc.TraversableRecall());
  sv["untraversable_recall"] = JsonNumber(csc.UntraversableRecall());
  sv["traversable_pixel_share"] = JsonNumber(csc.TraversableShare());
  sv["csc_ms_median"] = JsonNumber(eval::Median(surveys.csc_ms()));
  sv["csc_regions_median"] = JsonNumber(eval::Median(surveys.csc_regions()));
  sv["mosaic_size_px"] = {surveys.mosaic_size().width, surveys.mosaic_size().height};
  if (baseline) {
    sv["baseline"] = "opencv ximgproc graph segmentation";
    sv["baseline_traversable_pixel_accuracy"] = JsonNumber(baseline->pixels().Accuracy());
    sv["baseline_traversable_recall"] = JsonNumber(baseline->pixels().TraversableRecall());
    sv["baseline_untraversable_recall"] = JsonNumber(baseline->pixels().UntraversableRecall());
    sv["baseline_ms_median"] = JsonNumber(eval::Median(baseline->segment_ms()));
    sv["baseline_regions_median"] = JsonNumber(eval::Median(baseline->regions()));
  }
}

// navigation.layout: the drawn centre line of the first random path (its measured smallest
// bend radius and width range) and the start pose the run used.
Json LayoutSection(const Scenario& scenario) {
  Json l;
  const sim::PlatformConfig& p = scenario.platform;
  l["start_pose"] = {JsonNumber(p.start_x_m), JsonNumber(p.start_y_m),
                     JsonNumber(p.start_heading_deg)};
  l["start_on_path"] = p.start_on_path;
  for (const sim::RegionConfig& r : scenario.terrain.regions) {
    if (r.type != sim::RegionShape::kPath || !r.layout) continue;
    l["centre_line"] = "random";
    l["min_bend_radius_m"] = JsonNumber(r.layout->MinBendRadiusM());
    l["width_range_m"] = {JsonNumber(r.width_range_m[0]), JsonNumber(r.width_range_m[1])};
    l["layout_seed"] = r.layout_seed ? r.layout_seed : scenario.seed;
    break;
  }
  l["regions"] = scenario.terrain.regions.size();
  return l;
}

// Writes `text` to `path`; throws std::runtime_error naming the file on failure.
void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream os(path);
  os << text;
  if (!os) throw std::runtime_error(path.string() + ": write failed");
}

void PrintNavigationSummary(std::FILE* out, const Scenario& scenario, const PathScorer& path,
                            const core::NavigationBehaviour& behaviour, const SurveyScorer& surveys,
                            const GraphBaseline* baseline, const fs::path& report_path,
                            const std::string& figures_note) {
  const PixelScore none;
  const PixelScore& csc = surveys.csc_pixels();
  const PixelScore& graph = baseline ? baseline->pixels() : none;
  const double on_path = path.on_path_fraction();
  std::fprintf(out,
               "roughscan run (navigation): %s, seed %llu: followed %.2f m (driven %.2f m), "
               "on path %.1f %%, cross-track %.3f m mean, %d surveys\n",
               scenario.name.c_str(), static_cast<unsigned long long>(scenario.seed),
               path.followed_m(), path.driven_m(), 100.0 * (std::isfinite(on_path) ? on_path : 0),
               path.cross_track_mean_m(), behaviour.tally().surveys);
  // With no survey there is nothing to score the segmentation on: say so, not "nan".
  if (behaviour.tally().surveys == 0 || !std::isfinite(csc.Accuracy()))
    std::fprintf(out,
                 "  traversable pixel accuracy: no survey was scored (the robot made none "
                 "before it stopped; see the warnings)\n");
  else
    std::fprintf(out,
                 "  traversable pixel accuracy: CSC %.3f (recall: traversable %.3f, "
                 "untraversable %.3f), graph baseline %.3f (%.3f, %.3f)\n"
                 "  survey step %.1f ms median (CSC %.1f ms, baseline %.1f ms)\n",
                 csc.Accuracy(), csc.TraversableRecall(), csc.UntraversableRecall(),
                 graph.Accuracy(), graph.TraversableRecall(), graph.UntraversableRecall(),
                 eval::Median(surveys.step_ms()), eval::Median(surveys.csc_ms()),
                 baseline ? eval::Median(baseline->segment_ms()) : kNaN);
  std::fprintf(out, "  report: %s (report.html beside it)\n  figures: %s\n",
               report_path.string().c_str(), figures_note.c_str());
}

// The platform as the behaviour commands it, keeping the velocity it holds (what a
// navigation recording writes with each frame).
class CommandLog : public core::Platform {
 public:
  explicit CommandLog(core::Platform& platform) : platform_(platform) {}
  core::Status SetVelocity(double forward_m_s, double turn_rad_s) override {
    const core::Status s = platform_.SetVelocity(forward_m_s, turn_rad_s);
    if (s.ok) {
      forward_m_s_ = forward_m_s;
      turn_rad_s_ = turn_rad_s;
    }
    return s;
  }
  std::optional<core::Pose2> Odometry() const override { return platform_.Odometry(); }
  double forward_m_s() const { return forward_m_s_; }
  double turn_rad_s() const { return turn_rad_s_; }

 private:
  core::Platform& platform_;
  double forward_m_s_ = 0.0, turn_rad_s_ = 0.0;
};

// Every frame the loop takes, with the platform's odometry and held command.
class NavigationRecorder : public core::FrameObserver {
 public:
  NavigationRecorder(hw::RecordingWriter& writer, const CommandLog& platform)
      : writer_(writer), platform_(platform) {}
  void OnFrame(const core::Frame& frame, const core::FrameResult*,
               const core::FrameTiming&) override {
    hw::FrameMotion motion;
    motion.odometry = platform_.Odometry().value_or(core::Pose2{});
    motion.forward_m_s = platform_.forward_m_s();
    motion.turn_rad_s = platform_.turn_rad_s();
    writer_.Write(frame, &motion);
  }

 private:
  hw::RecordingWriter& writer_;
  const CommandLog& platform_;
};

// A fingerprint of the world: its size and the height and class on a 129 x 65 grid over
// it (FNV-1a of the doubles' bits), enough to tell one terrain or layout from another.
std::string WorldFingerprint(const sim::World& world) {
  const sim::TerrainConfig& c = world.config();
  std::string bytes;
  const auto add = [&bytes](double v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  };
  add(c.size_m[0]);
  add(c.size_m[1]);
  constexpr int kNx = 129, kNy = 65;
  for (int i = 0; i < kNx; ++i) {
    for (int j = 0; j < kNy; ++j) {
      const double x = c.size_m[0] * (i + 0.5) / kNx;
      const double y = c.size_m[1] * ((j + 0.5) / kNy - 0.5);
      add(world.HeightAt(x, y));
      add(static_cast<double>(world.ClassAt(x, y)));
    }
  }
  return Hex16(Fnv1a64(bytes));
}

// The world a replayed navigation run is scored in: the scenario's, when the recording
// was made in the simulator (it has truth) and names the same world; null otherwise.
std::shared_ptr<const sim::World> ReplayWorld(const Scenario& scenario, const std::string& dir) {
  const fs::path file = fs::path(dir) / kRecordedWorldFileName;
  if (!fs::exists(file)) return nullptr;
  std::ifstream in(file);
  const Json recorded = Json::parse(in, nullptr, false);
  if (recorded.is_discarded() || !recorded.contains("fingerprint") ||
      !recorded["fingerprint"].is_string())
    throw InputError(file.string() + ": not a world fingerprint (expected {\"fingerprint\": ...})");
  std::shared_ptr<const sim::World> world;
  try {
    world = sim::World::Build(scenario.terrain, scenario.seed);
  } catch (const core::ConfigError& e) {
    throw InputError(scenario.source.Where(e.key()) + ": " + e.what());
  }
  const std::string fingerprint = WorldFingerprint(*world);
  if (fingerprint != recorded["fingerprint"].get<std::string>())
    throw InputError(scenario.source.Where("terrain") + ": the scenario's terrain (seed " +
                     std::to_string(scenario.seed) + ", fingerprint " + fingerprint +
                     ") is not the one recording " + dir + " was driven in (" +
                     recorded["fingerprint"].get<std::string>() +
                     "); replay it with the scenario, --set and --seed it was recorded with");
  return world;
}

// report.json `replay` of a replayed navigation run: where the replayed decisions first
// differed from the recorded ones (none: the whole recording was replayed, or the run
// stopped where the recorded one did), and a warning when they did.
void AddReplaySection(const hw::Replay& replay, bool has_world, RunOutcome& outcome) {
  Json& r = outcome.report["replay"];
  r["frames_recorded"] = replay.recording().frames.size();
  r["frames_replayed"] = replay.taken();
  r["diverged"] = !replay.divergence().empty();
  r["diverged_at_frame"] =
      replay.diverged_at_frame() >= 0 ? Json(replay.diverged_at_frame()) : Json(nullptr);
  r["divergence"] = replay.divergence();
  r["world"] = has_world ? "rebuilt from the scenario (fingerprint checked)" : "none (not scored)";
  if (!replay.divergence().empty())
    outcome.health.Add("replay_diverged",
                       "the replayed navigation decided otherwise than the recorded run: " +
                           replay.divergence() + " (replay stopped there; report.json replay)");
}

}  // namespace

RunOutcome RunNavigation(const Scenario& scenario, const RunOptions& options,
                         const NavigationRecordingOptions* recording) {
  // The backend, the measuring core and the one frame loop.
  const core::NavigationConfig& nav = scenario.navigation;
  const core::Calibration scenario_calibration = CalibrationFor(scenario);
  Backend backend = MakeBackend(scenario, scenario_calibration, options.terrain_cache);
  const core::Calibration calibration =
      PipelineCalibration(scenario, backend, scenario_calibration);
  // A replay drives when it is a navigation recording; its world is rebuilt for scoring.
  auto* replay = dynamic_cast<hw::Replay*>(backend.head.get());
  if (replay && replay->drives()) {
    backend.platform = replay;
    backend.world = ReplayWorld(scenario, scenario.backend.substr(7));
  }
  if (!backend.platform) {
    if (replay)
      throw InputError("navigation.enabled is true but backend '" + scenario.backend +
                       "' cannot drive the robot (the recording has no odometry and commands: "
                       "it was not recorded from a navigation run); record it with "
                       "navigation.enabled, or run it with --backend sim or hw");
    throw std::runtime_error("navigation needs a backend that can drive");
  }
  CommandLog platform(*backend.platform);
  const sim::World* world = backend.world.get();
  std::optional<core::RoughnessPipeline> pipeline_slot;
  core::RoughnessPipeline& pipeline = BuildPipeline(pipeline_slot, scenario, calibration);
  // The same guard as `run` (app/fault_guard.hpp): SIGINT/SIGTERM or a camera that stops
  // end the stream, and the behaviour stops as at the end of a stream; what was measured is
  // written, marked partial.
  GuardedHead head(backend.head, EndlessStream(scenario.backend, scenario.hardware.camera.device),
                   scenario.backend == "hw" ? "camera" : scenario.backend);
  core::FrameLoop loop(head, &pipeline, scenario.frames);

  // Observers of the loop: the standard truth scoring (eval/), progress, then the path
  // scores and the truth-based stop rules (last: they may stop the loop).
  // Recording from the simulator: the scorer's truth queries are logged and kept with
  // each frame's truth (app/recorded_truth.hpp), as `record` does for other scenarios.
  std::unique_ptr<QueryLog> query_log;
  std::unique_ptr<TruthRecorder> truth_recorder;
  std::unique_ptr<NavigationRecorder> frame_recorder;
  const sim::TruthSource* truth_source = backend.truth();
  std::unique_ptr<hw::RecordingWriter> writer;
  if (recording)
    writer = std::make_unique<hw::RecordingWriter>(recording->dir.string(),
                                                   backend.head->calibration(), recording->format);
  if (recording && backend.simulator) {
    query_log = std::make_unique<QueryLog>(*backend.simulator);
    truth_source = query_log.get();
    truth_recorder = std::make_unique<TruthRecorder>(recording->dir, *backend.simulator,
                                                     query_log.get());
    Json fingerprint;
    fingerprint["fingerprint"] = WorldFingerprint(*world);
    fingerprint["terrain_seed"] = scenario.seed;
    WriteFileAtomic(recording->dir / kRecordedWorldFileName, fingerprint.dump(1) + "\n");
  }
  if (writer) frame_recorder = std::make_unique<NavigationRecorder>(*writer, platform);
  eval::TruthScorer truth(scenario.processing, truth_source);
  Progress progress("navigation " + scenario.name, scenario.frames, "frames", options.progress);
  FrameProgress frame_progress(progress);
  PathScorer path(scenario, loop, platform, backend.simulator, world);
  if (backend.recorded_truth) loop.AddObserver(*backend.recorded_truth);  // before the scorer
  loop.AddObserver(truth);
  if (truth_recorder) loop.AddObserver(*truth_recorder);  // after the scorer: its queries
  if (frame_recorder) loop.AddObserver(*frame_recorder);  // after the truth: frame line last
  loop.AddObserver(frame_progress);
  loop.AddObserver(path);
  HealthMonitor health;
  loop.AddObserver(health);

  // The behaviour (core), with the OpenCV baseline beside it or driving it.
  const bool graph_drives = nav.segmentation.segmenter == core::Segmenter::kGraph;
  std::unique_ptr<GraphBaseline> baseline;
  if (nav.run_baseline || graph_drives)
    baseline = std::make_unique<GraphBaseline>(nav, graph_drives, world);
  const double size_x = scenario.terrain.size_m[0], size_y = scenario.terrain.size_m[1];
  core::NavigationBehaviour behaviour(
      nav, scenario.processing, calibration, scenario.sensor.camera.fps,
      {.x_min_m = 0.0, .y_min_m = -0.5 * size_y, .x_max_m = size_x, .y_max_m = 0.5 * size_y}, loop,
      platform, graph_drives ? baseline.get() : nullptr);
  SurveyScorer surveys(nav, behaviour, path, baseline.get(), world, options.figures,
                       options.out_dir / "figures");
  StripeLossReporter stripe_loss(nullptr, nav.degradation.speed_fraction);  // run health prints it
  if (baseline) behaviour.AddObserver(*baseline);
  behaviour.AddObserver(surveys);
  behaviour.AddObserver(stripe_loss);
  behaviour.Run();
  progress.Finish();

  // Reports: the plain run report plus the navigation and survey sections.
  RunOutcome outcome;
  outcome.scores = truth.Finish();
  outcome.report = BuildReport(scenario, outcome.scores);
  AddNavigationReport(scenario, behaviour, path, surveys, baseline.get(), loop.frames(),
                      outcome.report);
  Json& nav_report = outcome.report["navigation"];
  nav_report["degradation"] = stripe_loss.Section(behaviour.tally());
  if (!behaviour.tally().stop_reason.empty())
    nav_report["stop_reason"] = behaviour.tally().stop_reason;
  nav_report["layout"] = LayoutSection(scenario);
  nav_report["wide_surveys"] = behaviour.tally().wide_surveys;
  nav_report["follow_drives"] = behaviour.tally().follow_drives;
  nav_report["side_surveys"] = behaviour.tally().side_surveys;
  nav_report["no_path_stops"] = behaviour.tally().no_path_stops;
  if (replay && replay->drives()) AddReplaySection(*replay, world != nullptr, outcome);
  // The stripe-loss line joins the run's warnings (printed once, at the end, with the rest).
  const Json& degradation = nav_report["degradation"];
  const std::string lost = degradation.contains("warning") && degradation["warning"].is_string()
                               ? degradation["warning"].get<std::string>()
                               : std::string();
  if (!lost.empty()) {
    const std::string prefix = "roughscan: warning: ";
    outcome.health.Add("stripe_lost",
                       lost.rfind(prefix, 0) == 0 ? lost.substr(prefix.size()) : lost);
  }
  if (head.ended_early()) MarkPartial(head.early_end(), outcome.report);
  AssessRecording(backend.recording_notes, outcome.health);
  AssessRun(scenario, outcome.scores, health.stats(), EdgeStopOf(backend.simulator),
            outcome.health);
  FinishReport(scenario, outcome);
  WriteRunFiles(options.out_dir, outcome.report,
                SeriesCsv(truth.scorer().scales_m(), truth.frames()));
  outcome.report_path = options.out_dir / "report.json";
  if (head.ended_early()) {
    // The map and the survey table so far are kept; no figures (a stopped run ends promptly).
    behaviour.map().SaveRosMap((options.out_dir / "map").string());
    WriteText(options.out_dir / "navigation.csv", surveys.NavigationCsv());
    std::fprintf(
        stderr, "%s\n",
        EarlyEndLine("run", head.early_end(), "report in " + outcome.report_path.string()).c_str());
    throw EarlyEndExit{EarlyEndExitCode(head.early_end())};
  }
  behaviour.map().SaveRosMap((options.out_dir / "map").string());
  WriteText(options.out_dir / "navigation.csv", surveys.NavigationCsv());
  if (nav.survey_details) WriteText(options.out_dir / "regions.csv", surveys.regions_csv());
  if (options.figures) {
    WriteNavigationFigures(options.out_dir / "figures", surveys.figure(), path.trajectory(),
                           behaviour.map(), world);
    outcome.figures_note = "written to " + (options.out_dir / "figures").string();
  } else {
    outcome.figures_note = "not requested";
  }
  WriteReportHtml(options.out_dir, outcome.report, scenario);
  if (options.summary)
    PrintNavigationSummary(options.summary, scenario, path, behaviour, surveys, baseline.get(),
                           outcome.report_path, outcome.figures_note);
  PrintVerdicts(options, outcome);
  return outcome;
}

}  // namespace roughscan::app
