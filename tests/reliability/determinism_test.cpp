// Determinism (docs/design.md §6, issue 9): the same scenario and seed give the same outputs
// byte for byte, timings aside; a sweep gives the same runs with --jobs 1 and --jobs 2.
// Runs the real `roughscan` on the shipped quickstart scenario with few frames. The
// comparisons are meaningful only if the outputs depend on the seed and hold measured
// numbers, which the tests check too.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/reliability/run_roughscan.hpp"

namespace roughscan::reliability {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

const std::string kQuickstart = std::string(ROUGHSCAN_SOURCE_DIR) + "/scenarios/quickstart.yaml";

// report.json without the wall-clock parts (`timing`), re-serialised.
std::string ReportWithoutTimings(const fs::path& file) {
  Json report = Json::parse(ReadText(file));  // throws on NaN/inf tokens: none may appear
  report.erase("timing");
  return report.dump(1);
}

// Every file of a folder (relative names), recursively.
std::set<std::string> FilesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) names.insert(fs::relative(e.path(), dir).string());
  return names;
}

class DeterminismTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(std::string(ROUGHSCAN_EXE).empty()) << "no roughscan binary in this build";
    dir_ = fs::temp_directory_path() /
           ("roughscan_determinism_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `roughscan run quickstart --frames 8 --out OUT [extra...]`; asserts success.
  fs::path Run(const std::string& out, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{"run",     kQuickstart,    "--frames", "8",
                                  "--quiet", "--no-figures", "--out",    out};
    args.insert(args.end(), extra.begin(), extra.end());
    const ProcessResult r = RunRoughscan(args, dir_);
    EXPECT_EQ(r.code, 0) << r.err;
    return dir_ / out;
  }

  fs::path dir_;
};

TEST_F(DeterminismTest, SameSeedTwiceGivesIdenticalOutputsApartFromTimings) {
  const fs::path a = Run("a"), b = Run("b");
  ASSERT_TRUE(fs::exists(a / "report.json"));
  ASSERT_TRUE(fs::exists(b / "report.json"));
  EXPECT_EQ(FilesIn(a), FilesIn(b));
  EXPECT_EQ(ReadText(a / "series.csv"), ReadText(b / "series.csv"));
  EXPECT_EQ(ReportWithoutTimings(a / "report.json"), ReportWithoutTimings(b / "report.json"));
  // Something was measured, so the comparison covers real numbers.
  const Json report = Json::parse(ReadText(a / "report.json"));
  EXPECT_GT(report["measurement"]["measured_frames"].get<int>(), 0);
  const auto& est = report["roughness"]["estimated_std_m"];
  EXPECT_TRUE(std::any_of(est.begin(), est.end(), [](const Json& v) { return v.is_number(); }));
}

TEST_F(DeterminismTest, AnotherSeedChangesTheOutputs) {
  const fs::path a = Run("a"), c = Run("c", {"--seed", "2"});
  EXPECT_NE(ReadText(a / "series.csv"), ReadText(c / "series.csv"));
}

TEST_F(DeterminismTest, SweepWithOneAndTwoJobsGivesIdenticalRuns) {
  // tests/app/sweep_verb_test.cpp compares the sweep.csv of --jobs 2 with shards; here
  // every run's report.json and series.csv are compared byte for byte (timings aside).
  const fs::path sweep = dir_ / "w.yaml";
  std::ofstream(sweep) << "base: " << kQuickstart << "\nseeds: [1, 2]\nset: {frames: 4}\n"
                       << "axes:\n  sensor.laser.power_mw: [0.5, 2]\n";
  for (const std::string jobs : {"1", "2"}) {
    const ProcessResult r =
        RunRoughscan({"sweep", sweep.string(), "--jobs", jobs, "--out", "j" + jobs}, dir_);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const fs::path runs1 = dir_ / "j1" / "runs", runs2 = dir_ / "j2" / "runs";
  std::set<std::string> keys1, keys2;
  for (const auto& e : fs::directory_iterator(runs1)) keys1.insert(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(runs2)) keys2.insert(e.path().filename().string());
  ASSERT_EQ(keys1.size(), 4u);
  ASSERT_EQ(keys1, keys2);
  for (const auto& key : keys1) {
    SCOPED_TRACE(key);
    EXPECT_EQ(ReadText(runs1 / key / "series.csv"), ReadText(runs2 / key / "series.csv"));
    EXPECT_EQ(ReportWithoutTimings(runs1 / key / "report.json"),
              ReportWithoutTimings(runs2 / key / "report.json"));
  }
  // The runs differ from each other (the axis and the seed reach them).
  std::set<std::string> distinct;
  for (const auto& key : keys1) distinct.insert(ReadText(runs1 / key / "series.csv"));
  EXPECT_EQ(distinct.size(), keys1.size());
}

}  // namespace
}  // namespace roughscan::reliability
