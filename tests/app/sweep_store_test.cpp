#include "app/sweep_store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/verbs.hpp"

namespace roughscan::app {
namespace {
namespace fs = std::filesystem;

class SweepStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sweep_store_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.yaml") << "name: base\n";
    std::ofstream(dir_ / "s.yaml") << "base: base.yaml\nseeds: [1, 2]\naxes:\n  p: [1, 2]\n";
    spec_ = LoadSweep(dir_ / "s.yaml");
    runs_ = ExpandRuns(spec_);
    manifest_ = MakeManifest(spec_, runs_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A finished run as the runner leaves it: report.json and sweep_run.json under runs/<key>.
  void WriteRun(const fs::path& sweep_dir, const SweepRun& run, const std::string& report) {
    const fs::path d = FinishedRunDir(sweep_dir, run.key);
    fs::create_directories(d);
    std::ofstream(d / "report.json") << report;
    std::ofstream(d / "sweep_run.json") << R"({"timing": {"wall_s": 1.5, "cpu_s": 1.25}})";
  }

  static std::string Read(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
  SweepSpec spec_;
  std::vector<SweepRun> runs_;
  SweepManifest manifest_;
};

TEST_F(SweepStoreTest, CsvRoundTripsQuotedCells) {
  SweepTable t;
  t.columns = {"a", "b,c", "d"};
  t.rows = {{"1", "[0.01, 0.1]", "say \"hi\""}, {"", "x", "line\nbreak"}};
  const std::string csv = ToCsv(t);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "a,\"b,c\",d");
  const SweepTable back = ParseCsv(csv);
  EXPECT_EQ(back.columns, t.columns);
  EXPECT_EQ(back.rows, t.rows);
}

TEST_F(SweepStoreTest, ManifestRoundTrips) {
  fs::create_directories(dir_ / "out");
  WriteManifest(dir_ / "out", manifest_);
  const SweepManifest back = ReadManifest(dir_ / "out");
  EXPECT_EQ(back.fingerprint, manifest_.fingerprint);
  EXPECT_EQ(back.axes, manifest_.axes);
  ASSERT_EQ(back.runs.size(), runs_.size());
  for (std::size_t i = 0; i < runs_.size(); ++i) {
    EXPECT_EQ(back.runs[i].key, runs_[i].key);
    EXPECT_EQ(back.runs[i].params, runs_[i].params);
    EXPECT_EQ(back.runs[i].seed, runs_[i].seed);
  }
  EXPECT_THROW(ReadManifest(dir_), InputError);
}

TEST_F(SweepStoreTest, TableFlattensReportScalarsPerScaleAndKeepsCanonicalOrder) {
  const fs::path out = dir_ / "out";
  // Runs 3 and 0 finished (written out of order), 1 and 2 not.
  WriteRun(out, runs_[3],
           R"({"seed": 2, "scenario": "q", "frames": 10, "scales_m": [0.01, 0.1],
               "roughness": {"estimated_std_m": [0.001, 0.25], "true_std_m": [0.002, null]},
               "profile": {"detected_fraction": 0.5, "ok": true},
               "boundary": {"edge_error_m": [0.1, 0.2, 0.3]},
               "timing": {"core_ms_per_frame_median": 0.2},
               "config": {"frames": 10, "sensor": {"laser": {"power_mw": 1.0}}}})");
  WriteRun(out, runs_[0], R"({"seed": 1, "scales_m": [0.01, 0.1], "frames": 10,
               "profile": {"detected_fraction": 1}})");
  const SweepTable t = BuildTable(out, manifest_);
  const std::vector<std::string> columns = {"p",
                                            "seed",
                                            "run",
                                            "frames",
                                            "profile.detected_fraction",
                                            "boundary.edge_error_m.0",
                                            "boundary.edge_error_m.1",
                                            "boundary.edge_error_m.2",
                                            "profile.ok",
                                            "roughness.estimated_std_m.10mm",
                                            "roughness.estimated_std_m.100mm",
                                            "roughness.true_std_m.10mm",
                                            "roughness.true_std_m.100mm",
                                            "timing.core_ms_per_frame_median",
                                            "timing.run_wall_s",
                                            "timing.run_cpu_s"};
  EXPECT_EQ(t.columns, columns);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0], (std::vector<std::string>{"1", "1", runs_[0].key, "10", "1", "", "", "", "",
                                                 "", "", "", "", "", "1.5", "1.25"}));
  EXPECT_EQ(t.rows[1],
            (std::vector<std::string>{"2", "2", runs_[3].key, "10", "0.5", "0.1", "0.2", "0.3", "1",
                                      "0.001", "0.25", "0.002", "", "0.2", "1.5", "1.25"}));
  EXPECT_TRUE(IsTimingColumn("timing.run_wall_s"));
  EXPECT_FALSE(IsTimingColumn("profile.detected_fraction"));
}

TEST_F(SweepStoreTest, MergeJoinsShardsOnceAndRefusesAnotherSweep) {
  const fs::path a = dir_ / "a";
  const fs::path b = dir_ / "b";
  for (const fs::path& d : {a, b}) {
    fs::create_directories(RunsDir(d));
    WriteManifest(d, manifest_);
  }
  for (const SweepRun& run : runs_) {
    const std::string report = "{\"score\": " + std::to_string(run.index) + "}";
    WriteRun(run.index % 2 ? a : b, run, report);
  }
  WriteRun(a, runs_[0], "{\"score\": 0}");  // the same run in both shards
  const MergeResult r = MergeSweeps({a, b}, dir_ / "m");
  EXPECT_EQ(r.runs_total, 4u);
  EXPECT_EQ(r.runs_found, 4u);
  const SweepTable t = ParseCsv(Read(dir_ / "m" / "sweep.csv"));
  ASSERT_EQ(t.rows.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(t.rows[i][2], runs_[i].key);
    EXPECT_EQ(t.rows[i][3], std::to_string(i));
  }
  EXPECT_EQ(ReadManifest(dir_ / "m").fingerprint, manifest_.fingerprint);

  // A directory of another sweep is refused, naming it.
  std::ofstream(dir_ / "t.yaml") << "base: base.yaml\nseeds: [1]\naxes:\n  p: [9]\n";
  const SweepSpec other = LoadSweep(dir_ / "t.yaml");
  const fs::path c = dir_ / "c";
  fs::create_directories(RunsDir(c));
  WriteManifest(c, MakeManifest(other, ExpandRuns(other)));
  try {
    MergeSweeps({a, c}, dir_ / "m2");
    FAIL() << "merge of two sweeps did not throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(c.string() + ": holds sweep 't'", 0), 0u) << e.what();
  }
}

TEST_F(SweepStoreTest, AtomicWriteReplacesWholeFileAndLeavesNoTemporary) {
  WriteFileAtomic(dir_ / "f.txt", "first version, long\n");
  WriteFileAtomic(dir_ / "f.txt", "second\n");
  EXPECT_EQ(Read(dir_ / "f.txt"), "second\n");
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos);
  }
}

}  // namespace
}  // namespace roughscan::app
