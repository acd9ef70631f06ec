#include "app/sweep_runner.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>

#include "app/verbs.hpp"

namespace roughscan::app {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

double Seconds(const timeval& tv) {
  return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec);
}

// The last non-empty line of a run's log (its error message, for exit code 2).
std::string LastLogLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  std::string last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// A run in flight.
struct Child {
  const SweepRun* run = nullptr;
  fs::path tmp_dir;
  Clock::time_point start;
};

// True when this process runs a single thread (/proc/self/task holds one entry): only then
// may a child of fork() go on running this process's code instead of exec'ing.
bool SingleThreaded() {
  std::error_code ec;
  std::size_t threads = 0;
  for (fs::directory_iterator it("/proc/self/task", ec), end; !ec && it != end; it.increment(ec))
    ++threads;
  return !ec && threads == 1;
}

// Starts one run: fork, then in the child: die with the parent, SIGCHLD unblocked (the
// parent waits for it blocked), stdin from /dev/null, stdout and stderr to
// tmp_dir/run.log, then exec the command, or, with `entry` and a single-threaded parent,
// call entry(argv) and exit with its code.
pid_t Spawn(const std::vector<std::string>& argv_text, const fs::path& log,
            const std::function<int(int, char**)>& entry) {
  std::vector<char*> argv;
  for (const auto& a : argv_text) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const bool in_process = entry && SingleThreaded();
  // Buffered output would be written twice, once by each process.
  if (in_process) std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid > 0) return pid;
  // Child: only async-signal-safe calls until exec (or the entry).
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(127);
  sigset_t chld;
  ::sigemptyset(&chld);
  ::sigaddset(&chld, SIGCHLD);
  ::sigprocmask(SIG_UNBLOCK, &chld, nullptr);
  const int in = ::open("/dev/null", O_RDONLY);
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (in < 0 || out < 0) ::_exit(127);
  ::dup2(in, 0);
  ::dup2(out, 1);
  ::dup2(out, 2);
  if (in_process) {
    ::close_range(3, ~0U, 0);
    const int code = entry(static_cast<int>(argv_text.size()), argv.data());
    std::fflush(nullptr);
    ::_exit(code);
  }
  ::execv(argv[0], argv.data());
  const char msg[] = "sweep: exec failed\n";
  [[maybe_unused]] const ssize_t n = ::write(2, msg, sizeof(msg) - 1);
  ::_exit(127);
}

// SIGCHLD blocked in this thread for the object's life, so the sweep can sleep in
// sigtimedwait until a run ends instead of polling (the previous mask is restored).
class BlockedChildSignal {
 public:
  BlockedChildSignal() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGCHLD);
    ::pthread_sigmask(SIG_BLOCK, &set_, &previous_);
  }
  ~BlockedChildSignal() { ::pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  BlockedChildSignal(const BlockedChildSignal&) = delete;
  BlockedChildSignal& operator=(const BlockedChildSignal&) = delete;

  // Returns when a child has ended (or had ended since the last call) or after `timeout`.
  void Wait(std::chrono::milliseconds timeout) const {
    const timespec ts{static_cast<time_t>(timeout.count() / 1000),
                      static_cast<long>(timeout.count() % 1000) * 1000000L};
    ::sigtimedwait(&set_, nullptr, &ts);
  }

 private:
  sigset_t set_{}, previous_{};
};

// Progress on a terminal (one redrawn bar) or as plain lines.
class Progress {
 public:
  Progress(const RunnerOptions& options, std::size_t total)
      : stream_(options.progress_stream), total_(total), start_(Clock::now()) {
    mode_ = options.progress;
    if (mode_ == RunnerOptions::Progress::kAuto) {
      mode_ = stream_ && ::isatty(::fileno(stream_)) ? RunnerOptions::Progress::kBar
                                                     : RunnerOptions::Progress::kLines;
    }
    if (!stream_) mode_ = RunnerOptions::Progress::kNone;
  }

  // Remaining time from the mean rate so far: elapsed * (total - done) / done.
  std::string Eta() const {
    if (done_ == 0) return "?";
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    return FormatDuration(elapsed * static_cast<double>(total_ - done_) /
                          static_cast<double>(done_));
  }

  // `split`: the run's own timing (NaN: not known); the rest of wall_s is the process's
  // start and exit.
  void RunEnded(const SweepRun& run, bool ok, double wall_s, const RunSplit& split,
                std::size_t running) {
    ++done_;
    failed_ += ok ? 0 : 1;
    if (mode_ == RunnerOptions::Progress::kLines) {
      char text[160] = "";
      if (ok && split.Known())
        std::snprintf(text, sizeof text,
                      ": set-up %.2f s (world %.2f s), frames %.2f s, report %.2f s, start and "
                      "exit %.2f s",
                      split.setup_s, split.world_s, split.frames_s, split.finish_s,
                      wall_s - split.Sum());
      std::fprintf(stream_, "sweep: [%zu/%zu] %s %s (%.1f s%s), ETA %s\n", done_, total_,
                   ok ? "done" : "FAILED", run.key.c_str(), wall_s, text, Eta().c_str());
      std::fflush(stream_);
    } else if (mode_ == RunnerOptions::Progress::kBar) {
      Draw(running);
    }
  }

  void Tick(std::size_t running) {
    if (mode_ != RunnerOptions::Progress::kBar) return;
    const auto now = Clock::now();
    if (now - last_draw_ < std::chrono::milliseconds(250)) return;
    Draw(running);
  }

  void Finish() {
    if (mode_ == RunnerOptions::Progress::kBar && total_ > 0) {
      Draw(0);
      std::fputc('\n', stream_);
      std::fflush(stream_);
    }
  }

 private:
  void Draw(std::size_t running) {
    last_draw_ = Clock::now();
    constexpr int kWidth = 30;
    const int filled = total_ ? static_cast<int>(kWidth * done_ / total_) : kWidth;
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::fprintf(stream_, "\r[%s] %zu/%zu %3d%%  %zu running  %zu failed  ETA %-8s", bar.c_str(),
                 done_, total_, total_ ? static_cast<int>(100 * done_ / total_) : 100, running,
                 failed_, Eta().c_str());
    std::fflush(stream_);
  }

  std::FILE* stream_;
  RunnerOptions::Progress mode_;
  std::size_t total_;
  std::size_t done_ = 0;
  std::size_t failed_ = 0;
  Clock::time_point start_;
  Clock::time_point last_draw_{};
};

// Moves a failed attempt to DIR/failed/<key>, replacing an older one.
void KeepFailed(const fs::path& dir, const SweepRun& run, const fs::path& tmp_dir) {
  const fs::path failed = dir / "failed" / run.key;
  std::error_code ec;
  fs::create_directories(dir / "failed", ec);
  fs::remove_all(failed, ec);
  if (::rename(tmp_dir.c_str(), failed.c_str()) != 0) fs::remove_all(tmp_dir, ec);
}

// A finished run is valid when it wrote a report.json holding a JSON object; its split
// (report timing.setup_s, world_s, frames_s, finish_s; NaN when absent) goes to `split`.
bool HasValidReport(const fs::path& run_dir, RunSplit& split) {
  split = RunSplit{};
  std::ifstream in(run_dir / "report.json", std::ios::binary);
  if (!in) return false;
  try {
    const json report = json::parse(in);
    if (!report.is_object()) return false;
    const auto timing = report.find("timing");
    if (timing != report.end() && timing->is_object()) {
      split.setup_s = timing->value("setup_s", split.setup_s);
      split.world_s = timing->value("world_s", split.world_s);
      split.frames_s = timing->value("frames_s", split.frames_s);
      split.finish_s = timing->value("finish_s", split.finish_s);
    }
    return true;
  } catch (const json::exception&) {
    return false;
  }
}

// Removes the stale .tmp directories of these runs (a killed sweep's leftovers).
void RemoveStaleRuns(const fs::path& dir, const std::vector<SweepRun>& mine) {
  std::set<std::string> my_keys;
  for (const SweepRun& run : mine) my_keys.insert(run.key);
  for (const auto& entry : fs::directory_iterator(RunsDir(dir))) {
    const std::string name = entry.path().filename().string();
    const std::size_t tmp = name.rfind(".tmp-");
    if (tmp != std::string::npos && my_keys.count(name.substr(0, tmp))) {
      fs::remove_all(entry.path());
    }
  }
}

// The folder's lock: DIR/sweep.lock, held (flock) for the whole sweep and holding the
// holder's pid, so a second `sweep` on the same --out refuses instead of racing the first
// over the same runs. The kernel drops the lock when the holder exits, even when killed.
class SweepLock {
 public:
  explicit SweepLock(const fs::path& dir) : path_(dir / "sweep.lock") {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw std::runtime_error(path_.string() +
                               ": cannot create the lock file: " + std::strerror(errno));
    // A holder that was just killed can keep the lock for a moment: its run processes
    // caught between fork and exec hold the descriptor until their parent-death signal
    // lands. So the lock is tried for up to 2 s before the folder counts as taken.
    bool locked = false;
    for (int attempt = 0; attempt < 20 && !locked; ++attempt) {
      locked = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
      if (!locked) ::usleep(100000);
    }
    if (!locked) {
      char holder[32] = {};
      const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
      std::string pid = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "?";
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      ::close(fd_);
      throw InputError(path_.string() + ": another sweep (pid " + pid + ") is writing into " +
                       dir.string() + "; wait for it or choose another --out");
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    // Without the pid text the lock still holds; only a refusal's message is poorer.
    const bool wrote = ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) > 0;
    static_cast<void>(wrote);
  }
  ~SweepLock() {
    // Empty the pid before unlocking (the file stays: removing it could race a new holder).
    const bool emptied = ::ftruncate(fd_, 0) == 0;
    static_cast<void>(emptied);
    ::close(fd_);
  }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  fs::path path_;
  int fd_ = -1;
};

}  // namespace

int AvailableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

std::string FormatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof(buf), "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%lds", s);
  }
  return buf;
}

namespace {

// Checks that `dir` (locked by the caller) holds this sweep or none, and returns the runs of
// `mine` still to do; the finished ones are counted in totals.skipped and need --resume.
std::deque<const SweepRun*> PrepareSweepDir(const SweepManifest& manifest,
                                            const std::vector<SweepRun>& mine,
                                            const fs::path& dir, const RunnerOptions& options,
                                            SweepTotals& totals) {
  if (fs::exists(dir / "sweep.json")) {
    const SweepManifest existing = ReadManifest(dir);
    if (existing.fingerprint != manifest.fingerprint) {
      throw InputError(dir.string() + ": holds another sweep ('" + existing.name +
                       "', fingerprint " + existing.fingerprint + "); choose another --out");
    }
  }
  std::deque<const SweepRun*> pending;
  for (const SweepRun& run : mine) {
    if (IsFinished(dir, run.key)) {
      ++totals.skipped;
    } else {
      pending.push_back(&run);
    }
  }
  if (totals.skipped > 0 && !options.resume) {
    throw InputError(dir.string() + ": already holds " + std::to_string(totals.skipped) +
                     " finished run(s) of this sweep; pass --resume to keep them, or choose "
                     "another --out");
  }
  return pending;
}

}  // namespace

SweepTotals RunSweep(const SweepManifest& manifest, const fs::path& base,
                     const std::vector<SweepRun>& mine, const fs::path& dir,
                     const RunnerOptions& options) {
  const auto t0 = Clock::now();
  SweepTotals totals;
  totals.runs = mine.size();

  // The directory: same sweep or new; finished runs only with --resume.
  fs::create_directories(RunsDir(dir));
  const SweepLock lock(dir);
  std::deque<const SweepRun*> pending = PrepareSweepDir(manifest, mine, dir, options, totals);
  WriteManifest(dir, manifest);

  RemoveStaleRuns(dir, mine);

  const int jobs = options.jobs > 0 ? options.jobs : AvailableCores();
  Progress progress(options, pending.size());
  std::map<pid_t, Child> running;
  const BlockedChildSignal child_signal;
  const std::string pid_text = std::to_string(::getpid());

  // Launches runs until `jobs` are in flight, reaps finished children, repeats.
  while (!pending.empty() || !running.empty()) {
    while (!pending.empty() && static_cast<int>(running.size()) < jobs && !totals.bad_input) {
      const SweepRun* run = pending.front();
      pending.pop_front();
      Child child;
      child.run = run;
      child.tmp_dir = RunsDir(dir) / (run->key + ".tmp-" + pid_text);
      fs::remove_all(child.tmp_dir);
      fs::create_directories(child.tmp_dir);
      std::vector<std::string> argv = options.command;
      argv.push_back(base.string());
      for (const auto& [k, v] : manifest.fixed) {
        argv.push_back("--set");
        argv.push_back(k + "=" + v);
      }
      for (const auto& [k, v] : run->params) {
        argv.push_back("--set");
        argv.push_back(k + "=" + v);
      }
      argv.push_back("--seed");
      argv.push_back(std::to_string(run->seed));
      argv.push_back("--out");
      argv.push_back(child.tmp_dir.string());
      child.start = Clock::now();
      const pid_t pid = Spawn(argv, child.tmp_dir / "run.log", options.entry);
      running.emplace(pid, std::move(child));
    }
    if (totals.bad_input) pending.clear();
    if (running.empty()) break;

    int status = 0;
    rusage usage{};
    const pid_t pid = ::wait4(-1, &status, WNOHANG, &usage);
    if (pid == 0) {
      progress.Tick(running.size());
      // Asleep until a run ends; the progress bar is redrawn at least every 250 ms.
      child_signal.Wait(std::chrono::milliseconds(250));
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("wait4 failed: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Child child = std::move(it->second);
    running.erase(it);
    const double wall_s = std::chrono::duration<double>(Clock::now() - child.start).count();
    const double cpu_s = Seconds(usage.ru_utime) + Seconds(usage.ru_stime);
    totals.cpu_s += cpu_s;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    RunSplit split;
    bool ok = code == 0 && HasValidReport(child.tmp_dir, split);

    if (ok) {
      // Record parameters and timings, sync, then publish by renaming the directory.
      json meta;
      meta["key"] = child.run->key;
      meta["index"] = child.run->index;
      meta["seed"] = child.run->seed;
      meta["params"] = json::array();
      for (const auto& [k, v] : child.run->params) meta["params"].push_back({k, v});
      meta["exit_code"] = code;
      meta["timing"] = {{"wall_s", wall_s},
                        {"cpu_s", cpu_s},
                        {"cpu_user_s", Seconds(usage.ru_utime)},
                        {"cpu_sys_s", Seconds(usage.ru_stime)}};
      WriteFileAtomic(child.tmp_dir / "sweep_run.json", meta.dump(1) + "\n");
      for (const auto& entry : fs::directory_iterator(child.tmp_dir)) {
        const int fd = ::open(entry.path().c_str(), O_RDONLY | O_CLOEXEC);
        if (fd >= 0) {
          ::fsync(fd);
          ::close(fd);
        }
      }
      const fs::path final_dir = FinishedRunDir(dir, child.run->key);
      if (::rename(child.tmp_dir.c_str(), final_dir.c_str()) != 0) {
        // Another process finished the same run first: keep its result.
        fs::remove_all(child.tmp_dir);
      }
      ++totals.finished;
      if (split.Known()) {
        ++totals.timed;
        totals.timed_wall_s += wall_s;
        totals.split.setup_s += split.setup_s;
        totals.split.world_s += split.world_s;
        totals.split.frames_s += split.frames_s;
        totals.split.finish_s += split.finish_s;
      }
    } else {
      ++totals.failed;
      const std::string line = LastLogLine(child.tmp_dir / "run.log");
      if (totals.first_error.empty()) {
        totals.first_error =
            child.run->key + ": exit " + std::to_string(code) + (line.empty() ? "" : ": " + line);
      }
      if (code == 2) totals.bad_input = true;
      KeepFailed(dir, *child.run, child.tmp_dir);
    }
    progress.RunEnded(*child.run, ok, wall_s, split, running.size());
  }
  progress.Finish();
  const int dir_fd = ::open(RunsDir(dir).c_str(), O_RDONLY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }

  WriteSweepCsv(dir, manifest);
  totals.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return totals;
}

}  // namespace roughscan::app
