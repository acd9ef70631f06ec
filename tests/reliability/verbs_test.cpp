// Every verb of the real executable once, on the smallest inputs that still exercise it
// (docs/reliability.md, "Sanitizers"): this suite is what runs `roughscan` itself under
// ASan + UBSan in `make test` (the sanitize build preset builds the executable for it; the
// test preset's ASAN_OPTIONS/UBSAN_OPTIONS reach the child processes, and halt_on_error
// turns any report into a failed exit). In the Release build it is a quick end-to-end
// check of the same paths. Each case asserts what the verb wrote, not only its exit code.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/reliability/run_roughscan.hpp"

namespace roughscan::reliability {
namespace {

namespace fs = std::filesystem;

const std::string kScenarios = std::string(ROUGHSCAN_SOURCE_DIR) + "/scenarios/";
const std::string kQuickstart = kScenarios + "quickstart.yaml";
// A small terrain: the robot drives 1 cm a frame, so a few frames need little ground.
const std::vector<std::string> kSmall = {"--set", "terrain.size_m=[0.6,0.5]"};

std::vector<std::string> Join(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

int CountLines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

class VerbsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(std::string(ROUGHSCAN_EXE).empty()) << "no roughscan binary in this build";
    dir_ = fs::temp_directory_path() /
           ("roughscan_verbs_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  ProcessResult Run(const std::vector<std::string>& args) { return RunRoughscan(args, dir_); }
  nlohmann::json Json(const fs::path& file) { return nlohmann::json::parse(ReadText(file)); }

  fs::path dir_;
};

TEST_F(VerbsTest, RunScoresAFewFrames) {
  const ProcessResult r = Run(Join(
      {"run", kQuickstart, "--frames", "4", "--no-figures", "--quiet", "--out", "out"}, kSmall));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = Json(dir_ / "out" / "report.json");
  EXPECT_EQ(report.at("frames").get<int>(), 4);
  EXPECT_EQ(CountLines(ReadText(dir_ / "out" / "series.csv")), 1 + 4);  // header + frames
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report.html"));
}

TEST_F(VerbsTest, RecordThenReplayRunsTheRecordedFrames) {
  ProcessResult r = Run(
      Join({"record", kQuickstart, "--backend", "sim", "--frames", "3", "--out", "rec"}, kSmall));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(CountLines(ReadText(dir_ / "rec" / "frames.jsonl")), 3);
  r = Run({"run", kQuickstart, "--backend", "replay:rec", "--no-figures", "--quiet", "--out",
           "replayed"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Json(dir_ / "replayed" / "report.json").at("frames").get<int>(), 3);
}

TEST_F(VerbsTest, RenderWritesImagesAndTruth) {
  const ProcessResult r =
      Run(Join({"render", kQuickstart, "--frames", "1", "--out", "frames"}, kSmall));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"frame_000000.png", "depth_000000.exr", "labels_000000.png",
                        "stripe_000000.csv", "poses.json"})
    EXPECT_TRUE(fs::exists(dir_ / "frames" / f)) << f;
}

TEST_F(VerbsTest, StripeFindsTheRenderedStripe) {
  ASSERT_EQ(Run(Join({"render", kQuickstart, "--frames", "1", "--out", "frames"}, kSmall)).code, 0);
  const ProcessResult r = Run({"stripe", "frames/frame_000000.png", "--extraction", "gaussian"});
  ASSERT_EQ(r.code, 0) << r.err;
  // One header and a line per row (240 rows), most with a column.
  EXPECT_EQ(CountLines(r.out), 1 + 240);
}

TEST_F(VerbsTest, AnalyzeOfASineGivesItsStd) {
  // z = A sin(2 pi x / L), L = 20 mm, A = 1 mm, every 0.5 mm over 1 m, one window of L.
  // A window at phase p holds A (sin t cos p + cos t sin p): the line fit removes
  // 3 / pi^2 of the sine part's variance (its covariance with x) and none of the cosine's,
  // so over all phases the variance is A^2 ((1/2 - 3/pi^2) / 2 + 1/4).
  std::ofstream csv(dir_ / "p.csv");
  csv << "x_m,z_m\n";
  csv.precision(17);
  for (int i = 0; i < 2000; ++i) {
    const double x = i * 0.0005;
    csv << x << "," << 0.001 * std::sin(2 * M_PI * x / 0.02) << "\n";
  }
  csv.close();
  const ProcessResult r = Run({"analyze", "p.csv", "--scales-m", "0.02"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json out = nlohmann::json::parse(r.out);
  const double expected = 0.001 * std::sqrt((0.5 - 3 / (M_PI * M_PI)) / 2 + 0.25);
  EXPECT_NEAR(out.at("std_m").at(0).get<double>(), expected, 0.01 * expected) << r.out;
}

TEST_F(VerbsTest, SweepRunsEveryRun) {
  std::ofstream(dir_ / "w.yaml") << "base: " << kQuickstart
                                 << "\nseeds: [1]\nset: {frames: 2, terrain.size_m: [0.6, 0.5]}\n"
                                 << "axes:\n  sensor.laser.power_mw: [0.5, 2]\n";
  const ProcessResult r = Run({"sweep", "w.yaml", "--jobs", "1", "--out", "sw"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(CountLines(ReadText(dir_ / "sw" / "sweep.csv")), 1 + 2);
}

TEST_F(VerbsTest, TemplatesBuildWritesADatabase) {
  const ProcessResult r =
      Run({"templates", "build", kScenarios + "templates.yaml", "--frames", "22", "--seeds", "1",
           "--classes", "grass", "--quiet", "--out", "db.yaml"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(ReadText(dir_ / "db.yaml").find("grass"), std::string::npos);
}

TEST_F(VerbsTest, SchemaAndHwListPrint) {
  ProcessResult r = Run({"schema"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("sensor.camera"), std::string::npos);
  r = Run({"hw", "list"});
  EXPECT_EQ(r.code, 0) << r.err;
}

// The error paths of the verbs: one line naming what, exit 2.
TEST_F(VerbsTest, BadInputOfEachVerbIsOneLineAndExitTwo) {
  const std::vector<std::vector<std::string>> cases = {
      {"run", kQuickstart, "--set", "sensor.camera.focal_px=-1", "--out", "x"},
      {"render", "missing.yaml", "--out", "x"},
      {"analyze", "missing.csv"},
      {"stripe", "missing.png"},
      {"sweep", "missing.yaml", "--out", "x"},
      {"hw", "ptu", "--port", "/nonexistent/ptu", "info"},
      {"calibrate", "camera", "missing1.png", "missing2.png", "missing3.png", "--out", "c.yaml"},
      {"templates", "build", "missing.yaml", "--out", "db.yaml"},
  };
  for (const auto& args : cases) {
    SCOPED_TRACE(args[0] + " " + args[1]);
    const ProcessResult r = Run(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(CountLines(r.err), 1) << r.err;
  }
}

}  // namespace
}  // namespace roughscan::reliability
