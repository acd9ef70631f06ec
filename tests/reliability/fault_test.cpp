// The fault catalogue (issue 19, docs/reliability.md "The fault catalogue"): faults of the
// disk, of a second process and of the devices, on the real `roughscan`, with what must
// survive each: a file-size limit (RLIMIT_FSIZE, `ulimit -f`) during a run and a sweep, a
// second sweep on the same --out, SIGINT/SIGTERM during `run` and `record`, a recording
// whose images end early (the replay's "camera" vanishing mid-run) and the hardware
// camera's images ending the same way.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/reliability/process_control.hpp"
#include "tests/reliability/reproducible_folder.hpp"

namespace roughscan::reliability {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const std::string kQuickstart = std::string(ROUGHSCAN_SOURCE_DIR) + "/scenarios/quickstart.yaml";

std::size_t CountLines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

class FaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(std::string(ROUGHSCAN_EXE).empty()) << "no roughscan binary in this build";
    dir_ = fs::temp_directory_path() /
           ("roughscan_fault_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A sweep file: quickstart, seeds 1-2, an axis over the frame count.
  fs::path SweepFile(const std::string& frames, const std::string& seeds = "[1, 2]") {
    const fs::path f = dir_ / "w.yaml";
    std::ofstream(f) << "base: " << kQuickstart << "\nseeds: " << seeds << "\naxes:\n  frames: ["
                     << frames << "]\n";
    return f;
  }

  fs::path dir_;
};

TEST_F(FaultTest, FileSizeLimitDuringRunExitsNonZeroNamingTheFile) {
  // 32 KiB: report.json (~14 KB) fits, the 40-frame series.csv (~60 KB) does not.
  const ProcessResult r = RunRoughscanWith(
      {"run", kQuickstart, "--frames", "40", "--quiet", "--no-figures", "--out", "out"}, dir_,
      {.fsize_limit_bytes = 32768});
  EXPECT_EQ(r.code, 1) << "killed by SIGXFSZ instead of failing the write? code " << r.code;
  EXPECT_EQ(CountLines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("out/series.csv: write failed (File too large)"), std::string::npos)
      << r.err;
  // No half-written file is left under a final name.
  EXPECT_FALSE(fs::exists(dir_ / "out" / "series.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "report.json"));
}

// `render` under a file-size limit: its first image (a 320 x 240 PNG over 64 KiB) cannot be
// written. OpenImageIO's PNG writer does not see the failed write, so each image is decoded
// before it is renamed into place (hw/image_io.cpp): one line naming the file, and no cut
// image under a final name or a temporary one.
TEST_F(FaultTest, FileSizeLimitDuringRenderNamesTheImageAndLeavesNoCutFile) {
  const ProcessResult r = RunRoughscanWith({"render", kQuickstart, "--frames", "2", "--out", "img"},
                                           dir_, {.fsize_limit_bytes = 65536});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(CountLines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("img/frame_000000.png: writing image failed (the file was cut short"),
            std::string::npos)
      << r.err;
  for (const auto& entry : fs::directory_iterator(dir_ / "img"))
    ADD_FAILURE() << "left behind: " << entry.path().filename();
}

TEST_F(FaultTest, FileSizeLimitDuringSweepKeepsFinishedRunsAndResumeCompletes) {
  // The 3-frame run fits under the limit, the 40-frame run's series.csv does not.
  const fs::path sweep = SweepFile("3, 40", "[1]");
  const ProcessResult full = RunRoughscanWith(
      {"sweep", sweep.string(), "--jobs", "2", "--out", "s"}, dir_, {.fsize_limit_bytes = 32768});
  EXPECT_NE(full.code, 0);
  EXPECT_NE((full.out + full.err).find("series.csv: write failed (File too large)"),
            std::string::npos)
      << full.out << full.err;
  // The finished runs are whole (a valid report beside its series) ...
  std::vector<fs::path> finished;
  for (const auto& e : fs::directory_iterator(dir_ / "s" / "runs"))
    if (e.path().filename().string().find(".tmp-") == std::string::npos)
      finished.push_back(e.path());
  ASSERT_EQ(finished.size(), 1u);
  FolderHashes before;
  for (const auto& run : finished) {
    EXPECT_TRUE(Json::parse(ReadText(run / "report.json")).is_object());
    EXPECT_EQ(CountLines(ReadText(run / "series.csv")), 4u);  // header + 3 frames
    for (const auto& [name, hash] : HashFolder(run))
      before[run.filename().string() + "/" + name] = hash;
  }
  // ... and --resume, without the limit, runs only the rest and leaves them untouched.
  const ProcessResult resumed = RunRoughscanWith(
      {"sweep", sweep.string(), "--jobs", "2", "--resume", "--out", "s"}, dir_, {.name = "resume"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  std::size_t runs = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "s" / "runs")) {
    ++runs;
    EXPECT_TRUE(fs::exists(e.path() / "report.json")) << e.path();
  }
  EXPECT_EQ(runs, 2u);
  for (const auto& run : finished)
    for (const auto& [name, hash] : HashFolder(run))
      EXPECT_EQ(before.at(run.filename().string() + "/" + name), hash) << name;
  EXPECT_EQ(CountLines(ReadText(dir_ / "s" / "sweep.csv")), 3u);  // header + 2 runs
}

TEST_F(FaultTest, SecondSweepOnTheSameOutRefusesNamingTheFirstPid) {
  // 200 frames a run: the first sweep must still be running when the second starts (with 30
  // it could end first on an idle machine since the terrain cache sped up its runs).
  const fs::path sweep = SweepFile("200");
  const pid_t first = StartRoughscan({"sweep", sweep.string(), "--jobs", "1", "--out", "s"}, dir_,
                                     {.name = "first"});
  ASSERT_GT(first, 0);
  ASSERT_TRUE(WaitForText(dir_ / "s" / "sweep.lock", std::to_string(first), 60));
  const ProcessResult second = RunRoughscanWith(
      {"sweep", sweep.string(), "--jobs", "1", "--resume", "--out", "s"}, dir_, {.name = "second"});
  EXPECT_EQ(second.code, 2);
  EXPECT_EQ(CountLines(second.err), 1u) << second.err;
  EXPECT_NE(second.err.find("s/sweep.lock: another sweep (pid " + std::to_string(first) + ")"),
            std::string::npos)
      << second.err;
  // The first is unharmed and finishes both runs.
  const ProcessResult r = WaitRoughscan(first, dir_, {.name = "first"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(CountLines(ReadText(dir_ / "s" / "sweep.csv")), 3u);
  // Once it ended, the folder is free again.
  const ProcessResult third = RunRoughscanWith({"sweep", sweep.string(), "--resume", "--out", "s"},
                                               dir_, {.name = "third"});
  EXPECT_EQ(third.code, 0) << third.err;
}

// Starts `run SCENARIO --frames N` (progress on stderr, one line per tenth), waits for its
// first tenth, sends `signal`, and checks the partial report (returned in *report).
void InterruptRun(const fs::path& dir, const std::string& scenario, int budget, int signal,
                  const std::string& name, int expected_code, Json* report) {
  const std::string n = std::to_string(budget);
  const pid_t pid =
      StartRoughscan({"run", scenario, "--frames", n, "--no-figures", "--out", "out"}, dir);
  ASSERT_GT(pid, 0);
  const bool started =
      WaitForText(dir / ".child.stderr", std::to_string(budget / 10) + "/" + n + " frames", 240);
  ::kill(pid, signal);
  const ProcessResult r = WaitRoughscan(pid, dir);
  ASSERT_TRUE(started) << r.err;
  EXPECT_EQ(r.code, expected_code) << r.err;
  EXPECT_NE(r.err.find("roughscan run: stopped early (interrupted by " + name + "); "),
            std::string::npos)
      << r.err;
  *report = Json::parse(ReadText(dir / "out" / "report.json"));
  ASSERT_TRUE(report->contains("partial")) << report->dump(1);
  EXPECT_EQ((*report)["partial"]["reason"], "interrupted by " + name);
  // `partial.frames` counts the frames captured, `frames` those measured (and scored).
  const int captured = (*report)["partial"]["frames"].get<int>();
  const int frames = (*report)["frames"].get<int>();
  EXPECT_GE(captured, budget / 10);
  EXPECT_LT(captured, budget);
  EXPECT_GT(frames, 0);
  EXPECT_LE(frames, captured);
  EXPECT_EQ(CountLines(ReadText(dir / "out" / "series.csv")), static_cast<std::size_t>(frames) + 1);
}

TEST_F(FaultTest, SigintDuringRunWritesTheFramesSoFarMarkedPartial) {
  Json report;
  InterruptRun(dir_, kQuickstart, 60, SIGINT, "SIGINT", 130, &report);
  EXPECT_EQ(report["frames"], report["partial"]["frames"]);  // a run measures every frame
}

TEST_F(FaultTest, SigtermDuringRunWritesTheFramesSoFarMarkedPartial) {
  Json report;
  InterruptRun(dir_, kQuickstart, 60, SIGTERM, "SIGTERM", 143, &report);
  EXPECT_EQ(report["frames"], report["partial"]["frames"]);
}

// A navigation run goes through the same guard: stopped mid-drive, it writes the report of
// the frames so far (marked partial) with its navigation section, and the survey table. Its
// survey frames (the head panning while the robot stands) are captured but not measured.
TEST_F(FaultTest, SigintDuringNavigationWritesTheFramesSoFarMarkedPartial) {
  Json report;
  InterruptRun(dir_, std::string(ROUGHSCAN_SOURCE_DIR) + "/scenarios/follow_dirt_path.yaml", 600,
               SIGINT, "SIGINT", 130, &report);
  EXPECT_TRUE(report.contains("navigation"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "navigation.csv"));
}

TEST_F(FaultTest, SigtermDuringRecordLeavesAReplayableRecordingMarkedPartial) {
  const pid_t pid = StartRoughscan(
      {"record", kQuickstart, "--backend", "sim", "--frames", "200", "--out", "rec"}, dir_);
  ASSERT_GT(pid, 0);
  // Wait for three recorded frames (one line each in frames.jsonl).
  bool started = false;
  for (int i = 0; i < 2400 && !started; ++i) {
    started = CountLines(ReadText(dir_ / "rec" / "frames.jsonl")) >= 3;
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGTERM);
  const ProcessResult r = WaitRoughscan(pid, dir_);
  ASSERT_TRUE(started) << r.err;
  EXPECT_EQ(r.code, 143) << r.err;
  EXPECT_NE(r.err.find("roughscan record: stopped early (interrupted by SIGTERM)"),
            std::string::npos)
      << r.err;
  const Json partial = Json::parse(ReadText(dir_ / "rec" / "partial.json"));
  const int frames = partial["frames"].get<int>();
  EXPECT_EQ(CountLines(ReadText(dir_ / "rec" / "frames.jsonl")), static_cast<std::size_t>(frames));
  // Replayable: a run over it measures every recorded frame and ends normally.
  const ProcessResult replay = RunRoughscanWith(
      {"run", kQuickstart, "--backend", "replay:rec", "--quiet", "--no-figures", "--out", "r"},
      dir_, {.name = "replay"});
  ASSERT_EQ(replay.code, 0) << replay.err;
  EXPECT_EQ(Json::parse(ReadText(dir_ / "r" / "report.json"))["frames"].get<int>(), frames);
}

TEST_F(FaultTest, RecordingWhoseImagesEndEarlyStopsTheReplayWithOneLine) {
  for (const std::string format : {"png", "exr"}) {
    SCOPED_TRACE(format);
    const std::string rec = "rec_" + format;
    ASSERT_EQ(RunRoughscanWith({"record", kQuickstart, "--backend", "sim", "--frames", "6",
                                "--format", format, "--out", rec},
                               dir_, {.name = "record"})
                  .code,
              0);
    // The fifth image is cut short, as a capture that died mid-write would leave it.
    const fs::path cut = dir_ / rec / ("frame_000004." + format);
    ASSERT_TRUE(fs::exists(cut));
    fs::resize_file(cut, 200);
    const ProcessResult r = RunRoughscanWith({"run", kQuickstart, "--backend", "replay:" + rec,
                                              "--quiet", "--no-figures", "--out", "r_" + format},
                                             dir_, {.name = "replay"});
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(CountLines(r.err), 1u) << r.err;  // no decoder chatter before it
    EXPECT_EQ(r.err.rfind("roughscan run: stopped early (replay:", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(rec + " lost after 4 frames: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("4 frames kept, report in r_" + format + "/report.json (marked partial)"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("frame_000004." + format), std::string::npos) << r.err;
    const Json report = Json::parse(ReadText(dir_ / ("r_" + format) / "report.json"));
    EXPECT_EQ(report["frames"].get<int>(), 4);
    EXPECT_EQ(report["partial"]["frames"].get<int>(), 4);
  }
}

// The hardware backend's camera vanishing mid-run, emulated without a V4L2 device: the
// camera reads a directory of images (hardware.camera.device: DIR, as a frame grabber's
// dump would give) and the fifth image is cut short, as a capture that died mid-write leaves
// it. `run` stops there with one line and a partial report; `record` keeps a recording of
// the frames before it that replays.
TEST_F(FaultTest, HardwareCameraVanishingMidRunStopsWithOneLineAndKeepsTheFrames) {
  ASSERT_EQ(RunRoughscanWith({"record", kQuickstart, "--backend", "sim", "--frames", "6",
                              "--format", "png", "--out", "sim_rec"},
                             dir_, {.name = "record"})
                .code,
            0);
  const fs::path cam = dir_ / "cam";
  fs::create_directories(cam);
  for (int i = 0; i < 6; ++i) {
    const std::string name = "frame_00000" + std::to_string(i) + ".png";
    fs::copy_file(dir_ / "sim_rec" / name, cam / name);
  }
  fs::resize_file(cam / "frame_000004.png", 200);
  const std::string device = "hardware.camera.device=" + cam.string();

  const ProcessResult r = RunRoughscanWith({"run", kQuickstart, "--backend", "hw", "--set", device,
                                            "--frames", "6", "--quiet", "--no-figures", "--out", "r"},
                                           dir_, {.name = "run"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(CountLines(r.err), 1u) << r.err;  // no decoder chatter before it
  EXPECT_EQ(r.err.rfind("roughscan run: stopped early (camera lost after 4 frames: ", 0), 0u)
      << r.err;
  EXPECT_NE(r.err.find("frame_000004.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("4 frames kept, report in r/report.json (marked partial)"),
            std::string::npos)
      << r.err;
  const Json report = Json::parse(ReadText(dir_ / "r" / "report.json"));
  EXPECT_EQ(report["frames"].get<int>(), 4);
  EXPECT_EQ(report["partial"]["frames"].get<int>(), 4);

  const ProcessResult rec = RunRoughscanWith({"record", kQuickstart, "--backend", "hw", "--set",
                                              device, "--frames", "6", "--out", "hw_rec"},
                                             dir_, {.name = "record_hw"});
  EXPECT_EQ(rec.code, 1) << rec.err;
  EXPECT_EQ(CountLines(rec.err), 1u) << rec.err;
  EXPECT_EQ(Json::parse(ReadText(dir_ / "hw_rec" / "partial.json"))["frames"].get<int>(), 4);
  EXPECT_EQ(CountLines(ReadText(dir_ / "hw_rec" / "frames.jsonl")), 4u);
  const ProcessResult replay = RunRoughscanWith(
      {"run", kQuickstart, "--backend", "replay:hw_rec", "--quiet", "--no-figures", "--out", "rr"},
      dir_, {.name = "replay"});
  ASSERT_EQ(replay.code, 0) << replay.err;
  EXPECT_EQ(Json::parse(ReadText(dir_ / "rr" / "report.json"))["frames"].get<int>(), 4);
}

// The image and video module (io/media.hpp) missing: a simulated run with figures needs
// none of it and runs; `render`, which writes EXR depth, stops with one line naming the
// places tried and the key that names the module.
TEST_F(FaultTest, MissingMediaModuleStopsOnlyTheVerbsThatNeedItWithOneLine) {
  const ChildOptions no_module{.name = "run", .env = {"ROUGHSCAN_MEDIA_MODULE=/nonexistent/libroughscan_media.so"}};
  const ProcessResult run =
      RunRoughscanWith({"run", kQuickstart, "--frames", "4", "--quiet", "--out", "r"}, dir_, no_module);
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir_ / "r" / "report.html"));
  EXPECT_TRUE(fs::exists(dir_ / "r" / "stripe_frame.png"));
  ChildOptions render_options = no_module;
  render_options.name = "render";
  const ProcessResult render = RunRoughscanWith(
      {"render", kQuickstart, "--frames", "1", "--out", "img"}, dir_, render_options);
  EXPECT_NE(render.code, 0);
  EXPECT_EQ(CountLines(render.err), 1u) << render.err;
  EXPECT_NE(render.err.find("/nonexistent/libroughscan_media.so (missing)"), std::string::npos)
      << render.err;
  EXPECT_NE(render.err.find("ROUGHSCAN_MEDIA_MODULE"), std::string::npos) << render.err;
}

}  // namespace
}  // namespace roughscan::reliability
