// `roughscan run SCENARIO.yaml [--out DIR] [--seed N] [--set KEY=VALUE]... [--frames N]
//  [--backend sim|hw|replay:DIR] [--no-figures] [--quiet] [--strict] [--check]
//  [--terrain-cache DIR] [--threads N]`
//  (docs/design.md §7).
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "app/navigation_run.hpp"
#include "app/runner.hpp"
#include "app/scenario_loader.hpp"
#include "app/verbs.hpp"

namespace roughscan::app {

namespace {
// Refuses an output folder that cannot be created or written before the run starts (bad
// input, exit 2), instead of failing after the last frame: creates it and a probe file.
// Returns the outermost folder it created (empty when the folder existed already), so that
// a run refused later, before writing anything, can take the empty folders back.
std::filesystem::path CheckOutputFolder(const std::filesystem::path& dir, const std::string& what) {
  std::error_code ec;
  std::filesystem::path created;
  for (std::filesystem::path p = dir; !p.empty(); p = p.parent_path()) {
    if (std::filesystem::exists(p, ec)) break;
    created = p;
    if (p == p.parent_path()) break;
  }
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw InputError(what + " " + dir.string() + ": cannot create the output folder (" +
                     ec.message() + ")");
  const std::filesystem::path probe = dir / ".roughscan_write_probe";
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (!f || std::fclose(f) != 0)
    throw InputError(what + " " + dir.string() + ": cannot write into the output folder");
  std::filesystem::remove(probe, ec);
  return created;
}

// Removes the empty folders CheckOutputFolder created, innermost first, up to `created`;
// a folder that holds anything (a result) stays.
void RemoveEmptyCreatedFolders(const std::filesystem::path& dir,
                               const std::filesystem::path& created) {
  if (created.empty()) return;
  std::error_code ec;
  for (std::filesystem::path p = dir;; p = p.parent_path()) {
    if (!std::filesystem::is_empty(p, ec) || ec || !std::filesystem::remove(p, ec)) return;
    if (p == created || p == p.parent_path()) return;
  }
}

struct RunArgs {
  std::string scenario;
  std::string out;
  std::string seed, frames, backend;
  std::vector<std::string> sets;
  std::string terrain_cache;
  bool no_figures = false;
  bool quiet = false;
  bool strict = false;
  bool check = false;
  int threads = 0;  // 0: every core
};
}  // namespace

void AddRunVerb(CLI::App& root, VerbAction& action) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* run = root.add_subcommand(
      "run", "Run a scenario and score it: writes report.json, series.csv and figures/");
  run->add_option("scenario", args->scenario, "scenario file (YAML)")->required();
  run->add_option("--out", args->out, "output folder (default: out/<scenario name>)");
  run->add_option("--seed", args->seed, "seed of every random stream (overrides `seed`)");
  run->add_option("--set", args->sets, "KEY=VALUE: set a scenario key by its dotted path")
      ->expected(1)
      ->take_all();
  run->add_option("--frames", args->frames, "frames to run (overrides `frames`)");
  run->add_option("--backend", args->backend, "sim | hw | replay:DIR (overrides `backend`)");
  run->add_flag("--no-figures", args->no_figures, "do not make the figures");
  run->add_option("--terrain-cache", args->terrain_cache,
                  "folder of built terrains to read the terrain from or add it to (a sweep's "
                  "runs share theirs)");
  run->add_option("--threads", args->threads,
                  "worker threads of the simulator and the pipeline (default: every core; the "
                  "output does not depend on it). A sweep gives each run its share of the cores")
      ->check(CLI::Range(1, 1024));
  run->add_flag("--quiet", args->quiet, "no progress display and no summary");
  run->add_flag("--strict", args->strict, "exit 1 when the run raised a warning");
  run->add_flag("--check", args->check,
                "exit 1 when one of the scenario's checks (its `checks:` list) fails");
  run->callback([args, &action] {
    action = [args] {
      // --threads: TBB's workers (the renderer, the terrain) and OpenCV's, for this run.
      std::optional<tbb::global_control> threads;
      if (args->threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(args->threads));
        cv::setNumThreads(args->threads);
      }
      // Overrides: --set in order, then the dedicated flags.
      const Scenario scenario =
          LoadScenario(args->scenario,
                       CommandLineOverrides(args->sets, args->seed, args->frames, args->backend));
      // A navigation scenario on a recording replays a navigation recording (one that
      // keeps odometry and commands); any other recording is refused by RunNavigation
      // before anything is written.

      // A cache that is a file would be skipped in silence, costing every run its build.
      std::error_code ec;
      if (!args->terrain_cache.empty() && std::filesystem::exists(args->terrain_cache, ec) &&
          !std::filesystem::is_directory(args->terrain_cache, ec))
        throw InputError("--terrain-cache " + args->terrain_cache +
                         ": is a file, not a folder of built terrains");

      RunOptions options;
      options.out_dir = args->out.empty() ? std::filesystem::path("out") / scenario.name
                                          : std::filesystem::path(args->out);
      const std::filesystem::path created =
          CheckOutputFolder(options.out_dir, args->out.empty() ? "output folder" : "--out");
      options.figures = !args->no_figures;
      options.terrain_cache = args->terrain_cache;
      options.progress = !args->quiet;
      options.summary = args->quiet ? nullptr : stdout;
      // The navigation loop (issue 6) when the scenario enables it, else the plain run.
      // Input refused (or any failure) once the run is set up (a corrupt heightmap or calibration,
      // a terrain too large, a missing recording) leaves no empty output folder behind.
      RunOutcome outcome;
      try {
        outcome = scenario.navigation.enabled ? RunNavigation(scenario, options)
                                              : RunScenario(scenario, options);
      } catch (...) {
        RemoveEmptyCreatedFolders(options.out_dir, created);
        throw;
      }
      // Warnings and failed checks leave the exit code 0 (sweeps need the result) unless
      // asked: --strict (any warning) and --check (any failed check) exit 1.
      if (args->strict && !outcome.health.empty()) return 1;
      if (args->check && !AllPassed(outcome.checks)) return 1;
      return 0;
    };
  });
}

}  // namespace roughscan::app
