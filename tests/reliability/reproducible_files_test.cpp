// Reproducible files (issue 19, docs/reliability.md "Reproducible files"): every file that
// `run`, `render`, `record` and `templates build` write is the same, byte for byte, for
// the same inputs and seed, whether the process may use one CPU or two (one CPU pins TBB's
// renderer to one thread). The only parts allowed to differ are the documented timings:
// the `timing` object of report.json and sweep_run.json, the `timing.*` columns of
// sweep.csv and the `<p class="timing">` line of report.html; they are taken out before
// hashing and nothing else is. (The sweep's whole folder is compared in
// determinism_test.cpp, --jobs 1 against --jobs 2.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tests/reliability/process_control.hpp"
#include "tests/reliability/reproducible_folder.hpp"

namespace roughscan::reliability {
namespace {

namespace fs = std::filesystem;

const std::string kScenarios = std::string(ROUGHSCAN_SOURCE_DIR) + "/scenarios/";

class ReproducibleFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(std::string(ROUGHSCAN_EXE).empty()) << "no roughscan binary in this build";
    dir_ = fs::temp_directory_path() /
           ("roughscan_reproducible_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs the verb twice, into one/ on one CPU and into two/ unpinned (`out` is substituted
  // for the literal "OUT" in args), and returns both folders' hashes.
  std::pair<FolderHashes, FolderHashes> Twice(const std::vector<std::string>& args,
                                              const std::string& out_leaf = "") {
    std::pair<FolderHashes, FolderHashes> h;
    for (const int cpus : {1, 0}) {
      const std::string folder = cpus == 1 ? "one" : "two";
      std::vector<std::string> a = args;
      for (auto& s : a)
        if (s == "OUT") s = out_leaf.empty() ? folder : folder + "/" + out_leaf;
      if (!out_leaf.empty()) fs::create_directories(dir_ / folder);
      const ProcessResult r = RunRoughscanWith(a, dir_, {.name = folder, .cpus = cpus});
      EXPECT_EQ(r.code, 0) << r.err;
      (cpus == 1 ? h.first : h.second) = HashFolder(dir_ / folder);
    }
    return h;
  }

  fs::path dir_;
};

// Which files differ (or exist on one side only), for the failure message.
std::string Differences(const FolderHashes& a, const FolderHashes& b) {
  std::string out;
  for (const auto& [name, hash] : a)
    if (!b.count(name) || b.at(name) != hash) out += " " + name;
  for (const auto& [name, hash] : b)
    if (!a.count(name)) out += " " + name + "(only in two/)";
  return out;
}

TEST_F(ReproducibleFilesTest, RunWithFiguresIsByteIdenticalOnOneAndTwoCpus) {
  const auto [one, two] =
      Twice({"run", kScenarios + "quickstart.yaml", "--frames", "6", "--quiet", "--out", "OUT"});
  EXPECT_EQ(one, two) << "differ:" << Differences(one, two);
  EXPECT_TRUE(one.count("report.json") && one.count("series.csv"));
  // The figures are part of the comparison when matplotlib is installed.
  if (one.count("report.html")) {
    EXPECT_TRUE(one.count("figures/multiscale_std.png"));
  }
}

TEST_F(ReproducibleFilesTest, RenderIsByteIdenticalDepthExrIncluded) {
  const auto [one, two] = Twice({"render", kScenarios + "quickstart.yaml", "--frames", "2", "--set",
                                 "terrain.base.type=grass", "--out", "OUT"});
  EXPECT_EQ(one, two) << "differ:" << Differences(one, two);
  for (const char* f : {"frame_000000.png", "depth_000001.exr", "labels_000001.png",
                        "stripe_000001.csv", "poses.json"})
    EXPECT_TRUE(one.count(f)) << f;
}

TEST_F(ReproducibleFilesTest, RecordPngAndExrAreByteIdentical) {
  for (const std::string format : {"png", "exr"}) {
    SCOPED_TRACE(format);
    fs::remove_all(dir_ / "one");
    fs::remove_all(dir_ / "two");
    const auto [one, two] = Twice({"record", kScenarios + "quickstart.yaml", "--backend", "sim",
                                   "--frames", "3", "--format", format, "--out", "OUT"});
    EXPECT_EQ(one, two) << "differ:" << Differences(one, two);
    EXPECT_TRUE(one.count("frames.jsonl") && one.count("calibration.yaml"));
    EXPECT_GE(one.size(), 5u);  // 3 images + the index + the calibration
  }
}

TEST_F(ReproducibleFilesTest, TemplatesBuildIsByteIdenticalWhereverItIsWritten) {
  // The database goes to one/db.yaml and two/db.yaml: the provenance line must not hold
  // the path (it did: `built_with` repeated --out).
  const auto [one, two] =
      Twice({"templates", "build", kScenarios + "templates.yaml", "--frames", "22", "--seeds",
             "1,2", "--classes", "grass", "--quiet", "--out", "OUT"},
            "db.yaml");
  EXPECT_EQ(one, two) << "differ:" << Differences(one, two);
  ASSERT_TRUE(one.count("db.yaml"));
  const std::string text = ReadText(dir_ / "one" / "db.yaml");
  EXPECT_NE(text.find("built_with: \"roughscan templates build"), std::string::npos);
  EXPECT_EQ(text.find("one/db.yaml"), std::string::npos) << "the --out path leaks into the file";
}

TEST_F(ReproducibleFilesTest, NormalisationRemovesOnlyTheDocumentedTimings) {
  // Two report.json that differ outside `timing` hash differently; inside, alike.
  fs::create_directories(dir_ / "a");
  fs::create_directories(dir_ / "b");
  std::ofstream(dir_ / "a" / "report.json") << R"({"frames": 3, "timing": {"x": 1}})";
  std::ofstream(dir_ / "b" / "report.json") << R"({"frames": 3, "timing": {"x": 2}})";
  EXPECT_EQ(HashFolder(dir_ / "a"), HashFolder(dir_ / "b"));
  std::ofstream(dir_ / "b" / "report.json") << R"({"frames": 4, "timing": {"x": 1}})";
  EXPECT_NE(HashFolder(dir_ / "a"), HashFolder(dir_ / "b"));
  std::ofstream(dir_ / "a" / "sweep.csv") << "seed,est,timing.wall_s\n1,0.5,3.2\n";
  std::ofstream(dir_ / "b" / "sweep.csv") << "seed,est,timing.wall_s\n1,0.5,9.9\n";
  EXPECT_EQ(HashFolder(dir_ / "a").at("sweep.csv"), HashFolder(dir_ / "b").at("sweep.csv"));
  std::ofstream(dir_ / "b" / "sweep.csv") << "seed,est,timing.wall_s\n1,0.6,3.2\n";
  EXPECT_NE(HashFolder(dir_ / "a").at("sweep.csv"), HashFolder(dir_ / "b").at("sweep.csv"));
}

}  // namespace
}  // namespace roughscan::reliability
