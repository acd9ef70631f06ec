// The bad-input catalogue (issue 9): every entry is a distinct bad input given to the real
// `roughscan` executable, which must exit with 2 (docs/design.md §7) and print exactly one line
// on stderr that names what is wrong and where (file and line, key, flag or value). Each
// entry lists the pieces that line must contain. Entries run in their own folder, which
// holds the files the entry writes; the command runs there, so relative paths are local.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "tests/reliability/run_roughscan.hpp"

namespace roughscan::reliability {
namespace {

namespace fs = std::filesystem;

// A small valid scenario that loads in milliseconds; entries add or replace sections.
const std::string kTerrain =
    "terrain:\n  base: {type: fbm}\n  size_m: [0.6, 0.6]\n  resolution_m: 0.002\n";
std::string Scenario(const std::string& sections, const std::string& terrain = kTerrain) {
  return "name: catalogue\nseed: 3\nframes: 2\n" + terrain + sections;
}


const std::string kCalibrationHeader =
    "%YAML:1.0\n---\n"  // the start of a calibration file, broken below
    "camera:\n";

struct BadInput {
  std::string name;                          // the test's name
  std::map<std::string, std::string> files;  // files written into the entry's folder
  std::vector<std::string> args;             // roughscan arguments
  std::vector<std::string> expect;           // pieces the one stderr line must contain
  std::function<void(const fs::path&)> prepare = nullptr;  // extra set-up in the folder
};

std::vector<BadInput> Catalogue() {
  std::vector<BadInput> c;
  // --- the scenario file itself --------------------------------------------------------
  c.push_back({"MissingScenarioFile", {}, {"run", "absent.yaml"}, {"absent.yaml", "cannot open"}});
  c.push_back({"ScenarioIsAFolder", {}, {"run", "sub"}, {"sub", "folder"}, [](const fs::path& dir) {
                 fs::create_directories(dir / "sub");
               }});
  c.push_back({"MalformedYaml",
               {{"s.yaml", "name: [a, b\nseed: {\n"}},
               {"run", "s.yaml"},
               {"s.yaml:", "malformed YAML"}});
  c.push_back({"BadIndentation",
               {{"s.yaml", "name: x\n  seed: 1\n"}},
               {"run", "s.yaml"},
               {"s.yaml:2:", "malformed YAML"}});
  c.push_back(
      {"EmptyScenarioFile", {{"s.yaml", ""}}, {"run", "s.yaml"}, {"s.yaml", "is empty"}});
  // Empty even when a flag would fill it from the defaults (it ran them, exit 0).
  c.push_back({"EmptyScenarioFileWithAFlag",
               {{"s.yaml", "# nothing\n"}},
               {"run", "s.yaml", "--frames", "2"},
               {"s.yaml", "the scenario file is empty"}});
  c.push_back({"TwoYamlDocuments",
               {{"s.yaml", "name: a\n---\nname: b\n"}},
               {"run", "s.yaml"},
               {"s.yaml:3", "one YAML document"}});
  c.push_back({"NameWithAPath",
               {{"s.yaml", "name: ../escaped\n"}},
               {"run", "s.yaml"},
               {"s.yaml:1:7", "'name' must be a plain name"}});
  c.push_back({"ScenarioIsAList",
               {{"s.yaml", "- name: x\n- seed: 2\n"}},
               {"run", "s.yaml"},
               {"s.yaml:1:1", "must be a map"}});
  // --- keys ------------------------------------------------------------------------------
  c.push_back({"UnknownTopLevelKey",
               {{"s.yaml", Scenario("colour: red\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:1", "unknown key 'colour'"}});
  c.push_back({"MisspelledKey",
               {{"s.yaml", Scenario("sensor:\n  camera: {focal: 450}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:9:", "unknown key 'sensor.camera.focal'", "did you mean 'focal_px'"}});
  c.push_back({"DuplicateKey",
               {{"s.yaml", Scenario("frames: 4\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:1", "'frames'", "twice"}});
  // --- types -----------------------------------------------------------------------------
  c.push_back({"TextForANumber",
               {{"s.yaml", Scenario("platform: {speed_m_s: fast}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "platform.speed_m_s", "'fast'"}});
  c.push_back({"QuotedNumber",
               {{"s.yaml", Scenario("sensor: {laser: {power_mw: \"1\"}}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.laser.power_mw", "a number"}});
  c.push_back({"FractionForAnInteger",
               {{"s.yaml", Scenario("sensor: {camera: {width_px: 320.5}}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.camera.width_px", "integer"}});
  c.push_back({"ScalarForASection",
               {{"s.yaml", Scenario("lighting: 3\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "'lighting'", "must be a map"}});
  c.push_back({"ListForAScalar",
               {{"s.yaml", Scenario("processing: {detrend: [ls]}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "processing.detrend", "a string"}});
  c.push_back({"WordForABoolean",
               {{"s.yaml", Scenario("sensor: {camera: {bayer: sometimes}}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.camera.bayer", "true or false"}});
  // --- values ----------------------------------------------------------------------------
  c.push_back({"NaNValue",
               {{"s.yaml", Scenario("sensor: {laser: {power_mw: .nan}}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.laser.power_mw", "finite"}});
  c.push_back({"InfValue",
               {{"s.yaml", Scenario("lighting: {sun: {irradiance_w_m2: .inf}}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "lighting.sun.irradiance_w_m2", "finite"}});
  c.push_back({"NegativeValue",
               {{"s.yaml", Scenario("sensor: {camera: {focal_px: -450}}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.camera.focal_px", "> 0", "-450"}});
  c.push_back({"ZeroFrameRate",
               {{"s.yaml", Scenario("sensor: {camera: {fps: 0}}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.camera.fps", "> 0"}});
  c.push_back({"ZeroFrames",
               {{"s.yaml", "frames: 0\n"}},
               {"run", "s.yaml"},
               {"s.yaml:1:", "'frames'", ">= 1"}});
  c.push_back({"NegativeSeed",
               {{"s.yaml", "seed: -5\n"}},
               {"run", "s.yaml"},
               {"s.yaml:1:", "'seed'", "non-negative"}});
  c.push_back({"UnknownChoice",
               {{"s.yaml", Scenario("processing: {detrend: lsq}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "processing.detrend", "'lsq'", "theil-sen"}});
  c.push_back({"EmptyScalesList",
               {{"s.yaml", Scenario("processing: {scales_m: []}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "processing.scales_m", "items"}});
  c.push_back({"ZeroScale",
               {{"s.yaml", Scenario("processing: {scales_m: [0.01, 0]}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "processing.scales_m", "item 1"}});
  c.push_back({"WrongTerrainSizeLength",
               {{"s.yaml", "terrain: {size_m: [1, 2, 3]}\n"}},
               {"run", "s.yaml"},
               {"s.yaml:1:", "terrain.size_m", "2 numbers"}});
  c.push_back(
      {"EmptyStripRegion",
       {{"s.yaml",
         Scenario("", "terrain:\n  regions:\n    - {type: strip, x_from_m: 0.5, x_to_m: 0.5}\n")}},
       {"run", "s.yaml"},
       {"s.yaml:6:", "terrain.regions.0.x_to_m", "greater"}});
  c.push_back({"NewlineInAValue",
               {{"s.yaml", Scenario("processing: {extraction: \"max\\nparabola\"}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "processing.extraction"}});
  // --- terrain too large: refused up front with the estimate -----------------------------
  c.push_back(
      {"TerrainTooLargeForMemory",
       {{"s.yaml", Scenario("", "terrain:\n  size_m: [1000, 1000]\n  resolution_m: 0.0001\n")}},
       {"run", "s.yaml"},
       {"terrain", "needs about", "GB"}});
  // --- files the scenario names ----------------------------------------------------------
  c.push_back({"MissingHeightmap",
               {{"s.yaml", Scenario("", "terrain:\n  base: {type: heightmap, file: hm.png}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:5:", "terrain.base.file", "does not exist", "hm.png"}});
  c.push_back({"HeightmapWithoutFile",
               {{"s.yaml", Scenario("", "terrain:\n  base: {type: heightmap}\n")}},
               {"run", "s.yaml"},
               {"terrain.base.file", "must name an image"}});
  c.push_back({"CorruptHeightmap",
               {{"s.yaml", Scenario("",
                                    "terrain:\n  base: {type: heightmap, file: hm.png}\n"
                                    "  size_m: [0.5, 0.5]\n")},
                {"hm.png", "this is not a PNG image at all\n"}},
               {"run", "s.yaml"},
               {"hm.png", "heightmap"}});
  c.push_back({"MissingCalibration",
               {{"s.yaml", Scenario("sensor: {calibration: calib.yaml}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.calibration", "does not exist"}});
  c.push_back({"CalibrationIsAFolder",
               {{"s.yaml", Scenario("sensor: {calibration: calib}\n")}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.calibration", "folder"},
               [](const fs::path& dir) { fs::create_directories(dir / "calib"); }});
  c.push_back({"CorruptCalibration",
               {{"s.yaml", Scenario("sensor: {calibration: calib.yaml}\n")},
                {"calib.yaml", kCalibrationHeader + "  fx: [not, a, number\n"}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.calibration", "calib.yaml"}});
  c.push_back({"EmptyCalibration",
               {{"s.yaml", Scenario("sensor: {calibration: calib.yaml}\n")}, {"calib.yaml", ""}},
               {"run", "s.yaml"},
               {"s.yaml:8:", "sensor.calibration", "calib.yaml"}});
  // --- command line ----------------------------------------------------------------------
  c.push_back({"SetWithoutEquals",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--set", "frames"},
               {"--set frames", "KEY=VALUE"}});
  c.push_back({"SetUnknownKey",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--set", "sensor.camera.focal=3"},
               {"--set sensor.camera.focal=3", "unknown key", "focal_px"}});
  c.push_back({"SetBadValue",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--set", "sensor.laser.power_mw=-1"},
               {"--set sensor.laser.power_mw=-1", "sensor.laser.power_mw", ">= 0"}});
  c.push_back({"SetMalformedValue",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--set", "processing.scales_m=[0.1,"},
               {"--set processing.scales_m=[0.1,", "malformed"}});
  c.push_back({"SetIndexPastList",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--set", "terrain.regions.3.surface=dirt"},
               {"--set terrain.regions.3.surface=dirt", "not an index"}});
  c.push_back({"BadSeedFlag",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--seed", "abc"},
               {"--seed abc", "'seed'"}});
  c.push_back({"BadFramesFlag",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--frames", "0"},
               {"--frames 0", "'frames'"}});
  c.push_back({"UnknownBackend",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--backend", "gpu"},
               {"--backend gpu", "'backend'"}});
  c.push_back({"MissingRecording",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--backend", "replay:no_such_recording"},
               {"no_such_recording"}});
  c.push_back({"UnknownFlag",
               {{"s.yaml", Scenario("")}},
               {"run", "s.yaml", "--colour", "red"},
               {"--colour"}});
  // --- output folder ---------------------------------------------------------------------
  c.push_back({"OutputUnderAFile",
               {{"s.yaml", Scenario("")}, {"blocker", "a file\n"}},
               {"run", "s.yaml", "--out", "blocker/out", "--quiet", "--no-figures"},
               {"blocker/out", "output folder"}});
  // --- analyze: the profile CSV ----------------------------------------------------------
  c.push_back({"MissingProfile", {}, {"analyze", "p.csv"}, {"p.csv", "cannot open"}});
  c.push_back({"EmptyProfile", {{"p.csv", ""}}, {"analyze", "p.csv"}, {"p.csv", "empty"}});
  c.push_back({"HeaderOnlyProfile",
               {{"p.csv", "x_m,z_m\n"}},
               {"analyze", "p.csv"},
               {"p.csv", "0 samples"}});
  c.push_back({"ProfileWithoutHeader",
               {{"p.csv", "0,1\n1,2\n2,3\n"}},
               {"analyze", "p.csv"},
               {"p.csv:1", "header", "x_m"}});
  c.push_back({"ProfileBadNumber",
               {{"p.csv", "x_m,z_m\n0,0\n0.001,abc\n0.002,0\n"}},
               {"analyze", "p.csv"},
               {"p.csv:3", "z_m", "'abc'"}});
  c.push_back({"ProfileRaggedRow",
               {{"p.csv", "x_m,z_m\n0,0\n0.001\n0.002,0\n"}},
               {"analyze", "p.csv"},
               {"p.csv:3", "fields"}});
  c.push_back({"ProfileInfiniteValue",
               {{"p.csv", "x_m,z_m\n0,0\n0.001,inf\n0.002,0\n"}},
               {"analyze", "p.csv"},
               {"p.csv:3", "z_m", "'inf'"}});
  c.push_back({"AnalyzeNegativeScale",
               {{"p.csv", "x_m,z_m\n0,0\n0.001,0\n0.002,0\n"}},
               {"analyze", "p.csv", "--scales-m", "0.01,-0.02"},
               {"--scales-m", "-0.02"}});
  c.push_back({"AnalyzeUnknownDetrend",
               {{"p.csv", "x_m,z_m\n0,0\n0.001,0\n0.002,0\n"}},
               {"analyze", "p.csv", "--detrend", "median"},
               {"--detrend", "median"}});
  // --- sweep files -----------------------------------------------------------------------
  c.push_back({"SweepMalformed",
               {{"w.yaml", "base: s.yaml\naxes: {a: [1, 2\n"}},
               {"sweep", "w.yaml", "--out", "sw"},
               {"w.yaml:", "YAML"}});
  c.push_back({"SweepMissingBase",
               {{"w.yaml", "base: nothere.yaml\nseeds: [1]\n"}},
               {"sweep", "w.yaml", "--out", "sw"},
               {"w.yaml", "nothere.yaml"}});
  c.push_back({"SweepUnknownAxis",
               {{"s.yaml", Scenario("")},
                {"w.yaml", "base: s.yaml\nseeds: [1]\naxes:\n  sensor.laser.pwr_mw: [1, 2]\n"}},
               {"sweep", "w.yaml", "--out", "sw"},
               {"w.yaml:4:", "sensor.laser.pwr_mw"}});
  c.push_back({"SweepAxisValueOutOfRange",
               {{"s.yaml", Scenario("")},
                {"w.yaml", "base: s.yaml\nseeds: [1]\naxes:\n  sensor.laser.power_mw: [1, -2]\n"}},
               {"sweep", "w.yaml", "--out", "sw"},
               {"w.yaml", "sensor.laser.power_mw", "-2"}});
  c.push_back({"SweepBadShard",
               {{"s.yaml", Scenario("")},
                {"w.yaml", "base: s.yaml\nseeds: [1]\naxes:\n  sensor.laser.power_mw: [1, 2]\n"}},
               {"sweep", "w.yaml", "--out", "sw", "--shard", "3/2"},
               {"--shard", "3/2"}});
  return c;
}

class BadInputCatalogueTest : public ::testing::TestWithParam<BadInput> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("roughscan_catalogue_" + std::to_string(::getpid()) + "_" + GetParam().name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(BadInputCatalogueTest, ExitsTwoWithOneLineNamingWhatAndWhere) {
  ASSERT_FALSE(std::string(ROUGHSCAN_EXE).empty()) << "no roughscan binary in this build";
  const BadInput& entry = GetParam();
  for (const auto& [name, bytes] : entry.files) {
    std::ofstream out(dir_ / name, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  if (entry.prepare) entry.prepare(dir_);
  const ProcessResult r = RunRoughscan(entry.args, dir_);
  EXPECT_EQ(r.code, 2) << "stderr: " << r.err;
  // Exactly one line: one newline, at the end.
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.back(), '\n');
  for (const auto& piece : entry.expect)
    EXPECT_NE(r.err.find(piece), std::string::npos) << "missing '" << piece << "' in: " << r.err;
  // Bad input is refused before a run starts: nothing but the captures in the folder.
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "an output folder was created";
}

TEST(BadInputCatalogueSizeTest, HoldsAtLeastTwentyFiveDistinctInputs) {
  const auto entries = Catalogue();
  std::vector<std::string> names;
  for (const auto& e : entries) names.push_back(e.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end()) << "duplicate name";
  EXPECT_GE(entries.size(), 25u);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInputCatalogueTest, ::testing::ValuesIn(Catalogue()),
                         [](const ::testing::TestParamInfo<BadInput>& param_info) {
                           return param_info.param.name;
                         });

}  // namespace
}  // namespace roughscan::reliability
