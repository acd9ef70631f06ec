// End to end: the `roughscan sweep` verb running real `roughscan run` children on a small
// quickstart sweep, and its exit codes and messages for bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/sweep_store.hpp"
#include "tests/app/verb_process.hpp"

namespace roughscan::app {
namespace {
namespace fs = std::filesystem;

using Result = test::VerbResult;

class SweepVerbTest : public test::VerbTest {
 protected:
  SweepVerbTest() : VerbTest("sweep_verb_test_") {}

  void SetUp() override {
    if (std::string(ROUGHSCAN_EXE).empty()) GTEST_SKIP() << "no roughscan binary in this build";
    VerbTest::SetUp();
  }

  // A sweep file next to nothing: its base is the shipped quickstart scenario.
  fs::path WriteSweep(const std::string& name, const std::string& body) {
    const fs::path file = dir_ / name;
    std::ofstream(file) << "base: " << ROUGHSCAN_SOURCE_DIR << "/scenarios/quickstart.yaml\n"
                        << body;
    return file;
  }

  static SweepTable Table(const fs::path& csv) {
    std::ifstream in(csv);
    std::ostringstream s;
    s << in.rdbuf();
    return ParseCsv(s.str());
  }

  static std::size_t Col(const SweepTable& t, const std::string& name) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      if (t.columns[c] == name) return c;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

TEST_F(SweepVerbTest, UnknownAxisKeyExitsTwoWithOneLineNamingFileLineAndKey) {
  const fs::path sweep =
      WriteSweep("bad.yaml", "seeds: [1]\naxes:\n  sensor.laser.powr_mw: [1, 2]\n");
  const Result r = Run("sweep " + sweep.string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(sweep.string() + ":4:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sensor.laser.powr_mw"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o" / "runs"));  // nothing started
}

TEST_F(SweepVerbTest, OutOfRangeValueExitsTwoBeforeAnyRun) {
  const fs::path sweep =
      WriteSweep("bad.yaml", "seeds: [1]\naxes:\n  sensor.laser.power_mw: [1, -2]\n");
  const Result r = Run("sweep " + sweep.string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(sweep.string() + ":4:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("value '-2'"), std::string::npos) << r.err;
}

TEST_F(SweepVerbTest, RealRunsShardsMergeAndResumeAgree) {
  const fs::path sweep = WriteSweep("s.yaml",
                                    "seeds: [1]\nset: {frames: 3, terrain.size_m: [0.8, 0.6]}\n"
                                    "axes:\n  lighting.sun.irradiance_w_m2: [0, 1000]\n");
  const Result all = Run("sweep " + sweep.string() + " --jobs 2 --out " + (dir_ / "all").string());
  ASSERT_EQ(all.code, 0) << all.out << all.err;
  const SweepTable t = Table(dir_ / "all" / "sweep.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  const std::size_t detected = Col(t, "profile.detected_fraction");
  EXPECT_EQ(t.columns[0], "lighting.sun.irradiance_w_m2");
  EXPECT_EQ(t.rows[0][0], "0");
  EXPECT_EQ(t.rows[1][0], "1000");
  EXPECT_EQ(t.rows[1][Col(t, "seed")], "1");
  for (const auto& row : t.rows) {
    const double d = std::stod(row[detected]);
    EXPECT_GE(d, 0.0);
    EXPECT_LE(d, 1.0);
  }
  Col(t, "roughness.estimated_std_m.100mm");
  Col(t, "timing.run_wall_s");

  // Resume of a complete sweep runs nothing.
  const Result again =
      Run("sweep " + sweep.string() + " --resume --out " + (dir_ / "all").string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("0 finished, 2 skipped"), std::string::npos) << again.out;

  // Two shards and a merge give the same table apart from timings.
  for (int k = 0; k < 2; ++k) {
    // Appended piece by piece: GCC 12 reports a false -Wstringop-overflow on
    // `"literal" + std::to_string(k)` chains.
    const std::string shard = std::to_string(k);
    std::string command = "sweep " + sweep.string() + " --jobs 1 --shard ";
    command += shard;
    command += "/2 --out ";
    command += (dir_ / ("s" + shard)).string();
    const Result s = Run(command);
    ASSERT_EQ(s.code, 0) << s.err;
  }
  const Result m = Run("sweep merge " + (dir_ / "s0").string() + " " + (dir_ / "s1").string() +
                       " --out " + (dir_ / "m").string());
  ASSERT_EQ(m.code, 0) << m.err;
  const SweepTable merged = Table(dir_ / "m" / "sweep.csv");
  ASSERT_EQ(merged.columns, t.columns);
  ASSERT_EQ(merged.rows.size(), t.rows.size());
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      if (IsTimingColumn(t.columns[c])) continue;
      EXPECT_EQ(merged.rows[r][c], t.rows[r][c]) << t.columns[c] << " row " << r;
    }
  }
}

}  // namespace
}  // namespace roughscan::app
