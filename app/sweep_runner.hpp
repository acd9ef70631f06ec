// Runs the runs of a sweep as child processes, several at a time, each into its own
// directory that is renamed into place when the run has finished (app/sweep_store.hpp).
//
// A run is `COMMAND... BASE [--set K=V]... --seed S --out DIR/runs/<key>.tmp-<pid>` with
// COMMAND = {"/proc/self/exe", "run"} for real sweeps (tests pass a small shell script).
// Children get PR_SET_PDEATHSIG(SIGKILL), so killing the sweep also ends its runs; their
// .tmp directories are removed by the next `--resume`. With `RunnerOptions::entry` a run's
// process is a fork of this one that calls the entry instead of exec'ing COMMAND[0]: it is
// still one process per run, so a crash loses that run only.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "app/sweep.hpp"
#include "app/sweep_store.hpp"

namespace roughscan::app {

struct RunnerOptions {
  std::vector<std::string> command{"/proc/self/exe", "run"};
  // When set, and while this process has one thread, a run's process (a fork of this one)
  // calls entry(argc, argv) with the command line and exits with what it returns, instead
  // of exec'ing command[0]: the sweep's own `run` verb starts without a new exec, dynamic
  // linking and static initialisation. File descriptors above 2 are closed first, as the
  // exec would have closed this process's (they are all close-on-exec).
  std::function<int(int argc, char** argv)> entry;
  int jobs = 0;         // concurrent runs; 0: every core this process may use
  bool resume = false;  // skip finished runs instead of refusing a directory that has some
  enum class Progress { kAuto, kBar, kLines, kNone };
  Progress progress = Progress::kAuto;  // kAuto: a bar on a terminal, else plain lines
  std::FILE* progress_stream = stderr;
};

// Where a run's wall time went, from its report's `timing` (app/runner.cpp), seconds:
// set-up (calibration, the world, the pipeline: up to the first frame), of it the world
// (the terrain, read from the cache or built, and the simulator), the frames, and the finish
// (scores, report files and figures). What the sweep measures beyond their sum is the
// process's start (fork or exec, the command line, the scenario) and its exit.
struct RunSplit {
  double setup_s = std::numeric_limits<double>::quiet_NaN();
  double world_s = std::numeric_limits<double>::quiet_NaN();
  double frames_s = std::numeric_limits<double>::quiet_NaN();
  double finish_s = std::numeric_limits<double>::quiet_NaN();
  bool Known() const {
    return std::isfinite(setup_s) && std::isfinite(world_s) && std::isfinite(frames_s) &&
           std::isfinite(finish_s);
  }
  double Sum() const { return setup_s + frames_s + finish_s; }  // world_s is in setup_s
};

struct SweepTotals {
  std::size_t runs = 0;      // runs given to this process (its shard)
  std::size_t skipped = 0;   // already finished (--resume)
  std::size_t finished = 0;  // finished by this process
  std::size_t failed = 0;    // exited non-zero or wrote no valid report.json
  bool bad_input = false;    // a run exited 2 (bad input): the sweep stopped early
  std::string first_error;   // the last line of the first failed run's log
  double wall_s = 0;         // wall time of this call
  double cpu_s = 0;          // user + system CPU time of the runs, summed
  // Finished runs whose report gave their whole split, and the sums over them of their
  // wall time (spawn to exit, as the sweep saw it) and of the split (wall clock, s).
  std::size_t timed = 0;
  double timed_wall_s = 0;
  RunSplit split{0, 0, 0, 0};
};

// The number of CPUs this process may run on (sched_getaffinity), at least 1.
int AvailableCores();

// Runs `mine` (a subset of manifest.runs) into `dir`. Writes the manifest first (refusing,
// with InputError, a directory that holds another sweep, or finished runs without
// `resume`), removes stale .tmp directories of its own runs, runs the rest with
// `options.jobs` at a time, then writes DIR/sweep.csv.
SweepTotals RunSweep(const SweepManifest& manifest, const std::filesystem::path& base,
                     const std::vector<SweepRun>& mine, const std::filesystem::path& dir,
                     const RunnerOptions& options);

// "1m05s", "42s", "2h03m" for progress lines.
std::string FormatDuration(double seconds);

}  // namespace roughscan::app
