// `roughscan sweep SWEEP.yaml --out DIR [--jobs N] [--shard K/N] [--resume]` and
// `roughscan sweep merge DIR... --out DIR` (docs/design.md §7; docs/cluster.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/scenario_loader.hpp"
#include "app/sweep.hpp"
#include "app/sweep_runner.hpp"
#include "app/sweep_store.hpp"
#include "app/verbs.hpp"
#include "app/verbs.hpp"

namespace roughscan::app {
namespace {

struct SweepArgs {
  std::string sweep_file;
  std::string out;
  int jobs = 0;
  std::string shard = "0/1";
  bool resume = false;
  bool figures = false;
  bool list = false;
  std::vector<std::string> merge_inputs;
  std::string merge_out;
};

// Validates overrides exactly as `roughscan run BASE --set K=V...` would, so a bad axis
// value stops the sweep before any run starts.
void CheckAgainstScenario(const std::filesystem::path& base,
                          const std::vector<SetOverride>& overrides) {
  std::vector<ScenarioOverride> list;
  for (const auto& [key, value] : overrides) {
    list.push_back({key, value, "--set " + key + "=" + value});
  }
  LoadScenario(base, list);
}

int RunSweepVerb(const SweepArgs& args) {
  if (args.sweep_file.empty()) throw InputError("sweep: missing SWEEP.yaml (or use: sweep merge)");
  if (args.out.empty() && !args.list) throw InputError("sweep: --out DIR is required");
  if (args.jobs < 0)
    throw InputError("sweep: --jobs must be >= 0, got " + std::to_string(args.jobs));
  const SweepSpec spec = LoadSweep(args.sweep_file, CheckAgainstScenario);
  const std::vector<SweepRun> runs = ExpandRuns(spec);
  const Shard shard = ParseShard(args.shard);
  const std::vector<SweepRun> mine = SelectShard(runs, shard);

  if (args.list) {
    // The run list of this shard, one line per run: index, key, overrides, seed.
    for (const SweepRun& run : mine) {
      std::printf("%zu %s", run.index, run.key.c_str());
      for (const auto& [k, v] : run.params) std::printf(" %s=%s", k.c_str(), v.c_str());
      std::printf(" seed=%llu\n", static_cast<unsigned long long>(run.seed));
    }
    return 0;
  }

  RunnerOptions options;
  options.jobs = args.jobs;
  options.resume = args.resume;
  // Each run is this binary's `run` verb, quiet, without per-run figures unless asked.
  // Its process is a fork of this one calling Main (no exec: the binary is loaded and linked
  // already), one process per run as before.
  options.command = {"/proc/self/exe", "run", "--quiet"};
  options.entry = Main;
  if (!args.figures) options.command.push_back("--no-figures");
  // Runs that share terrain parameters and seed share one terrain build: the first writes
  // it to DIR/terrain_cache, the others read it (each run stays its own process).
  options.command.push_back("--terrain-cache");
  options.command.push_back((std::filesystem::path(args.out) / "terrain_cache").string());
  // Each run gets its share of the cores: runs in parallel that each start a worker per
  // core overcommit them, and the waiting workers spin (the output does not depend on it).
  const int jobs = options.jobs > 0 ? options.jobs : AvailableCores();
  options.command.push_back("--threads");
  options.command.push_back(std::to_string(std::max(1, AvailableCores() / jobs)));
  const SweepManifest manifest = MakeManifest(spec, runs);
  std::printf("sweep '%s': %zu runs (%zu axes x %zu seeds), shard %d/%d has %zu, %d jobs\n",
              spec.name.c_str(), runs.size(), spec.axes.size(), spec.seeds.size(), shard.index,
              shard.count, mine.size(), jobs);
  std::fflush(stdout);
  const SweepTotals t = RunSweep(manifest, spec.base, mine, args.out, options);
  std::printf(
      "sweep '%s': %zu finished, %zu skipped (already done), %zu failed; wall %.1f s, run CPU "
      "%.1f s (%.2f cores busy); %s/sweep.csv\n",
      spec.name.c_str(), t.finished, t.skipped, t.failed, t.wall_s, t.cpu_s,
      t.wall_s > 0 ? t.cpu_s / t.wall_s : 0.0, args.out.c_str());
  if (t.timed > 0) {
    // Where a run's time goes, mean over the runs that reported it.
    const double n = static_cast<double>(t.timed);
    const RunSplit& s = t.split;
    std::printf(
        "sweep '%s': per run %.3f s wall = process start and exit %.3f s + set-up %.3f s (of "
        "it the world, terrain and simulator, %.3f s) + frames %.3f s + report and figures "
        "%.3f s\n",
        spec.name.c_str(), t.timed_wall_s / n, (t.timed_wall_s - s.Sum()) / n, s.setup_s / n,
        s.world_s / n, s.frames_s / n, s.finish_s / n);
  }
  if (t.bad_input) throw InputError("sweep: a run rejected its input: " + t.first_error);
  if (t.failed > 0) {
    std::fprintf(stderr, "roughscan: sweep: %zu run(s) failed (see %s/failed/); first: %s\n",
                 t.failed, args.out.c_str(), t.first_error.c_str());
    return 1;
  }
  return 0;
}

int RunMergeVerb(const SweepArgs& args) {
  std::vector<std::filesystem::path> inputs(args.merge_inputs.begin(), args.merge_inputs.end());
  const MergeResult r = MergeSweeps(inputs, args.merge_out);
  std::printf("sweep merge: %zu of %zu runs in %s/sweep.csv\n", r.runs_found, r.runs_total,
              args.merge_out.c_str());
  if (r.runs_found < r.runs_total) {
    std::fprintf(stderr, "roughscan: sweep merge: %zu run(s) missing\n",
                 r.runs_total - r.runs_found);
    return 1;
  }
  return 0;
}

}  // namespace

void AddSweepVerb(CLI::App& root, VerbAction& action) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* sweep = root.add_subcommand(
      "sweep", "run a parameter sweep (a base scenario, axes over --set keys, seeds)");
  sweep->add_option("sweep", args->sweep_file, "sweep file (YAML: base, axes, seeds)");
  sweep->add_option("--out", args->out, "output directory (runs/, sweep.json, sweep.csv)");
  sweep->add_option("--jobs,-j", args->jobs, "concurrent runs (default: all cores)");
  sweep->add_option("--shard", args->shard,
                    "run only part K of N (0 <= K < N, e.g. $SLURM_ARRAY_TASK_ID/3)");
  sweep->add_flag("--resume", args->resume, "skip runs that already finished in --out");
  sweep->add_flag("--figures", args->figures, "also make each run's figures (slower)");
  sweep->add_flag("--list", args->list, "print the runs (of the shard) and exit");
  sweep->require_subcommand(0, 1);

  CLI::App* merge = sweep->add_subcommand("merge", "join the runs of shard directories");
  merge->add_option("dirs", args->merge_inputs, "sweep directories of one sweep")->required();
  merge->add_option("--out", args->merge_out, "merged sweep directory")->required();

  sweep->callback([args, merge, &action] {
    if (merge->parsed()) {
      action = [args] { return RunMergeVerb(*args); };
    } else {
      action = [args] { return RunSweepVerb(*args); };
    }
  });
}

}  // namespace roughscan::app
