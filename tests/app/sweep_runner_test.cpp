#include "app/sweep_runner.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "app/verbs.hpp"

namespace roughscan::app {
namespace {
namespace fs = std::filesystem;

// A stand-in for `roughscan run`: takes BASE --set p=.. --set q=.. --seed S --out DIR,
// sleeps DELAY seconds, writes a report whose scores are functions of p, q and the seed
// (score = p * q + seed, and the exit code 2 when p is "bad"), as a real run would.
std::vector<std::string> FakeRun(double delay_s) {
  const std::string script = R"(
out=""; seed=""; p=""; q=""
while [ $# -gt 0 ]; do
  case "$1" in
    --set) case "$2" in p=*) p="${2#p=}";; q=*) q="${2#q=}";; esac; shift 2;;
    --seed) seed="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    *) shift;;
  esac
done
if [ "$p" = bad ]; then echo "error: key 'p' must be a number, got 'bad'" >&2; exit 2; fi
sleep )" + std::to_string(delay_s) +
                             R"(
score=$(awk "BEGIN { print $p * $q + $seed }")
printf '{"seed": %s, "scales_m": [0.1], "score": %s, "roughness": {"estimated_std_m": [%s]}, "timing": {"core_ms_per_frame_median": %s}}\n' "$seed" "$score" "$q" "$$" > "$out/report.json"
)";
  return {"/bin/sh", "-c", script, "sh"};
}

class SweepRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sweep_runner_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.yaml") << "name: base\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  SweepManifest Manifest(const std::string& axes, const std::string& seeds = "[1, 2]") {
    std::ofstream(dir_ / "s.yaml") << "base: base.yaml\nseeds: " << seeds << "\naxes:\n" << axes;
    spec_ = LoadSweep(dir_ / "s.yaml");
    runs_ = ExpandRuns(spec_);
    return MakeManifest(spec_, runs_);
  }

  RunnerOptions Options(int jobs, double delay_s = 0.0) {
    RunnerOptions o;
    o.command = FakeRun(delay_s);
    o.jobs = jobs;
    o.progress = RunnerOptions::Progress::kNone;
    return o;
  }

  static std::string Read(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  // sweep.csv without its timing columns.
  static SweepTable WithoutTimings(const fs::path& csv) {
    const SweepTable t = ParseCsv(Read(csv));
    SweepTable out;
    std::vector<std::size_t> keep;
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      if (!IsTimingColumn(t.columns[c])) {
        keep.push_back(c);
        out.columns.push_back(t.columns[c]);
      }
    }
    for (const auto& row : t.rows) {
      std::vector<std::string> r;
      for (std::size_t c : keep) r.push_back(row.at(c));
      out.rows.push_back(r);
    }
    return out;
  }

  // Index of a named column.
  static std::size_t Col(const SweepTable& t, const std::string& name) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      if (t.columns[c] == name) return c;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }

  static std::size_t CountTmp(const fs::path& sweep_dir) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(RunsDir(sweep_dir))) {
      n += e.path().filename().string().find(".tmp-") != std::string::npos ? 1 : 0;
    }
    return n;
  }

  fs::path dir_;
  SweepSpec spec_;
  std::vector<SweepRun> runs_;
};

TEST_F(SweepRunnerTest, RunsEveryRunWithItsParametersIntoItsKeyedDirectory) {
  const SweepManifest m = Manifest("  p: [1, 2, 3]\n  q: [10, 20]\n");
  const SweepTotals t = RunSweep(m, spec_.base, runs_, dir_ / "out", Options(2));
  EXPECT_EQ(t.runs, 12u);
  EXPECT_EQ(t.finished, 12u);
  EXPECT_EQ(t.failed, 0u);
  const SweepTable table = ParseCsv(Read(dir_ / "out" / "sweep.csv"));
  ASSERT_EQ(table.rows.size(), 12u);
  const std::size_t score = Col(table, "score");
  for (std::size_t i = 0; i < 12; ++i) {
    const auto& row = table.rows[i];
    EXPECT_EQ(row[score],
              std::to_string(std::stoi(row[0]) * std::stoi(row[1]) + std::stoi(row[2])));
    EXPECT_TRUE(fs::exists(FinishedRunDir(dir_ / "out", runs_[i].key) / "run.log"));
  }
  EXPECT_EQ(CountTmp(dir_ / "out"), 0u);
}

// An in-process `run` for RunnerOptions::entry: the same arguments as FakeRun's, the same
// report (score = p * q + seed), plus the pid of the process that ran it; p = "crash"
// aborts the process.
int FakeRunEntry(int argc, char** argv) {
  std::string out, seed, p, q;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--set" && v.rfind("p=", 0) == 0) p = v.substr(2);
    if (a == "--set" && v.rfind("q=", 0) == 0) q = v.substr(2);
    if (a == "--seed") seed = v;
    if (a == "--out") out = v;
  }
  if (p == "crash") std::abort();
  std::ofstream(fs::path(out) / "report.json")
      << "{\"seed\": " << seed << ", \"score\": " << std::stoi(p) * std::stoi(q) + std::stoi(seed)
      << ", \"pid\": " << ::getpid() << ", \"parent\": " << ::getppid() << "}\n";
  return 0;
}

TEST_F(SweepRunnerTest, AnEntryRunsEachRunInItsOwnForkedProcessAndACrashLosesThatRunOnly) {
  const SweepManifest m = Manifest("  p: [1, crash, 3]\n  q: [10]\n");
  RunnerOptions o = Options(2);
  o.entry = FakeRunEntry;
  const SweepTotals t = RunSweep(m, spec_.base, runs_, dir_ / "out", o);
  EXPECT_EQ(t.finished, 4u);
  EXPECT_EQ(t.failed, 2u);  // the two seeds of p = crash
  EXPECT_FALSE(t.bad_input);
  const SweepTable table = ParseCsv(Read(dir_ / "out" / "sweep.csv"));
  ASSERT_EQ(table.rows.size(), 4u);  // the finished runs
  const std::size_t score = Col(table, "score"), pid = Col(table, "pid"),
                    parent = Col(table, "parent");
  std::set<std::string> pids;
  for (const auto& row : table.rows) {
    EXPECT_NE(row[0], "crash");
    EXPECT_EQ(row[score], std::to_string(std::stoi(row[0]) * std::stoi(row[1]) + std::stoi(row[2])));
    EXPECT_NE(row[pid], std::to_string(::getpid()));  // not in this process
    EXPECT_EQ(row[parent], std::to_string(::getpid()));  // but a child of it
    pids.insert(row[pid]);
  }
  EXPECT_EQ(pids.size(), 4u);  // one process per run
  EXPECT_EQ(CountTmp(dir_ / "out"), 0u);
  std::size_t kept = 0;  // the crashed runs' folders, kept for a look
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "out" / "failed")) ++kept;
  EXPECT_EQ(kept, 2u);
}

TEST_F(SweepRunnerTest, OneJobAndTwoJobsGiveTheSameTableApartFromTimings) {
  const SweepManifest m = Manifest("  p: [1, 2, 3]\n  q: [5, 7]\n");
  RunSweep(m, spec_.base, runs_, dir_ / "j1", Options(1));
  RunSweep(m, spec_.base, runs_, dir_ / "j2", Options(2));
  const SweepTable a = WithoutTimings(dir_ / "j1" / "sweep.csv");
  const SweepTable b = WithoutTimings(dir_ / "j2" / "sweep.csv");
  EXPECT_EQ(a.columns, b.columns);
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.rows.size(), 12u);
  // The fake report's timing differs between runs (it is the child's pid), so the full
  // files differ: the comparison above really ignored only timing columns.
  EXPECT_NE(Read(dir_ / "j1" / "sweep.csv"), Read(dir_ / "j2" / "sweep.csv"));
}

TEST_F(SweepRunnerTest, ThreeShardsPlusMergeEqualOneUnshardedSweep) {
  const SweepManifest m = Manifest("  p: [1, 2, 3, 4]\n  q: {from: 1, to: 2, steps: 3}\n");
  ASSERT_EQ(runs_.size(), 24u);
  RunSweep(m, spec_.base, runs_, dir_ / "all", Options(2));
  std::vector<fs::path> shards;
  for (int k = 0; k < 3; ++k) {
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
    const auto mine = SelectShard(runs_, {k, 3});
    const SweepTotals t = RunSweep(m, spec_.base, mine, shards.back(), Options(2));
    EXPECT_EQ(t.finished, 8u);
  }
  const MergeResult r = MergeSweeps(shards, dir_ / "merged");
  EXPECT_EQ(r.runs_found, 24u);
  const SweepTable a = WithoutTimings(dir_ / "all" / "sweep.csv");
  const SweepTable b = WithoutTimings(dir_ / "merged" / "sweep.csv");
  EXPECT_EQ(a.columns, b.columns);
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.rows.size(), 24u);
}

TEST_F(SweepRunnerTest, SigkillMidwayThenResumeCompletesEveryRunExactlyOnce) {
  const SweepManifest m = Manifest("  p: [1, 2, 3, 4, 5]\n  q: [1, 2]\n");
  ASSERT_EQ(runs_.size(), 20u);
  const fs::path out = dir_ / "out";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The sweep process, killed below while runs are in flight.
    try {
      RunSweep(m, spec_.base, runs_, out, Options(2, 0.15));
    } catch (...) {
    }
    ::_exit(0);
  }
  // Kill it once a few runs have finished and others are running.
  std::size_t finished = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    finished = 0;
    for (const auto& r : runs_) finished += IsFinished(out, r.key) ? 1 : 0;
    if (finished >= 5) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GE(finished, 5u);
  std::size_t after_kill = 0;
  for (const auto& r : runs_) after_kill += IsFinished(out, r.key) ? 1 : 0;
  ASSERT_LT(after_kill, runs_.size()) << "the sweep finished before it was killed";
  // Every finished directory is complete.
  for (const auto& r : runs_) {
    if (!IsFinished(out, r.key)) continue;
    EXPECT_NE(Read(FinishedRunDir(out, r.key) / "report.json").find("\"score\""),
              std::string::npos);
    EXPECT_NE(Read(FinishedRunDir(out, r.key) / "sweep_run.json").find("\"wall_s\""),
              std::string::npos);
  }

  // Without --resume the directory is refused; with it the rest runs.
  EXPECT_THROW(RunSweep(m, spec_.base, runs_, out, Options(2)), InputError);
  RunnerOptions resume = Options(2);
  resume.resume = true;
  const SweepTotals t = RunSweep(m, spec_.base, runs_, out, resume);
  EXPECT_EQ(t.skipped, after_kill);
  EXPECT_EQ(t.finished, runs_.size() - after_kill);
  EXPECT_EQ(CountTmp(out), 0u);
  const SweepTable table = ParseCsv(Read(out / "sweep.csv"));
  ASSERT_EQ(table.rows.size(), runs_.size());
  std::set<std::string> keys;
  const std::size_t score = Col(table, "score");
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    EXPECT_EQ(table.rows[i][3], runs_[i].key);
    keys.insert(table.rows[i][3]);
    const auto& row = table.rows[i];
    EXPECT_EQ(row[score],
              std::to_string(std::stoi(row[0]) * std::stoi(row[1]) + std::stoi(row[2])));
  }
  EXPECT_EQ(keys.size(), runs_.size());
  std::size_t dirs = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(RunsDir(out))) ++dirs;
  EXPECT_EQ(dirs, runs_.size());
}

TEST_F(SweepRunnerTest, RefusesADirectoryOfAnotherSweep) {
  const SweepManifest a = Manifest("  p: [1]\n  q: [1]\n");
  RunSweep(a, spec_.base, runs_, dir_ / "out", Options(1));
  const SweepManifest b = Manifest("  p: [2]\n  q: [1]\n");
  try {
    RunSweep(b, spec_.base, runs_, dir_ / "out", Options(1));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds another sweep"), std::string::npos);
  }
}

TEST_F(SweepRunnerTest, BadInputStopsTheSweepAndKeepsTheFailedAttempt) {
  const SweepManifest m = Manifest("  p: [bad]\n  q: [1, 2, 3, 4]\n", "[1]");
  const SweepTotals t = RunSweep(m, spec_.base, runs_, dir_ / "out", Options(1));
  EXPECT_TRUE(t.bad_input);
  EXPECT_EQ(t.failed, 1u);  // one job: the first failure stops the rest
  EXPECT_EQ(t.finished, 0u);
  EXPECT_NE(t.first_error.find("exit 2: error: key 'p' must be a number"), std::string::npos)
      << t.first_error;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "failed" / runs_[0].key / "run.log"));
  EXPECT_FALSE(IsFinished(dir_ / "out", runs_[0].key));
}

TEST_F(SweepRunnerTest, FormatsDurations) {
  EXPECT_EQ(FormatDuration(42.4), "42s");
  EXPECT_EQ(FormatDuration(65), "1m05s");
  EXPECT_EQ(FormatDuration(7380), "2h03m");
}

}  // namespace
}  // namespace roughscan::app
