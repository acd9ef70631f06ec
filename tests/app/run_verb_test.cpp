// `roughscan run` end to end through the real executable: bad input exits 2 with one line
// naming file:line:column and key; a tiny run writes report.json with every fixed key and
// series.csv with one row per frame; the same scenario and seed give a byte-identical
// report apart from timings; --seed and --set change what they should.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/app/verb_process.hpp"

namespace {

namespace fs = std::filesystem;
using roughscan::app::test::ReadAll;
using Result = roughscan::app::test::VerbResult;

class RunVerbTest : public roughscan::app::test::VerbTest {
 protected:
  RunVerbTest() : VerbTest("roughscan_run_") {}

  // A run small enough for a unit test: the quickstart head on a small terrain.
  std::string Tiny(const std::string& out, const std::string& extra = "",
                   const std::string& flags = "--no-figures --quiet") const {
    return "run '" + (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "quickstart.yaml").string() +
           "' --out '" + (dir_ / out).string() + "' --frames 6 " + flags +
           " --set 'terrain.size_m=[1.0, 0.6]' " + extra;
  }
};

// Laser planes that cannot be used exit 2 with one line naming the calibration file or
// the default head's keys: fewer planes in the file than sensor.laser.stripes, two planes
// that coincide in the image, a plane that never meets the ground in view.
TEST_F(RunVerbTest, UnusableLaserPlanesExitTwoNamingTheFileOrKey) {
  // The default head's camera (docs/geometry.md) and planes x = ahead in the robot frame:
  // normal_camera = camera_from_robot (1, 0, 0) = (s, 0, s), offset_m = ahead.
  const auto calibration = [](const std::vector<double>& ahead_m) {
    std::string y =
        "%YAML:1.0\n---\nimage_width: 320\nimage_height: 240\n"
        "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [450, 0, 159.5, 0, 450, 119.5, 0, 0, 1]\n"
        "robot_from_camera:\n  rows: 4\n  cols: 4\n  data: [0.7071067811865476, 0, "
        "0.7071067811865476, 0, 0, -1, 0, 0, 0.7071067811865476, 0, -0.7071067811865476, 0.27, 0, "
        "0, 0, 1]\nlasers:\n";
    for (double a : ahead_m)
      y += "  - { normal_camera: [0.7071067811865476, 0, 0.7071067811865476], offset_m: " +
           std::to_string(a) + " }\n";
    return y;
  };
  struct Case {
    std::string calibration;  // file contents; empty: the default head
    std::string set;          // --set overrides
    std::string expected;     // after "roughscan: error: "; FILE = the scenario's path
  };
  const std::vector<Case> cases = {
      {calibration({0.27}), "--set sensor.laser.stripes=2",
       "FILE:3:16: key 'sensor.calibration' has 1 laser planes but sensor.laser.stripes is 2"},
      {calibration({0.27, 0.27}), "--set sensor.laser.stripes=2",
       "FILE:3:16: key 'sensor.calibration' (CAL) cannot be used: laser planes 0 and 1 coincide "
       "inside the image (row 0"},
      {calibration({3.0}), "",
       "FILE:3:16: key 'sensor.calibration' (CAL) cannot be used: stripe window: laser plane 0 "
       "does not meet the ground inside the image"},
      // The section the overrides made is named by the last of them.
      {"", "--set sensor.laser.stripes=8 --set sensor.laser.stripe_spacing_m=0.2",
       "--set sensor.laser.stripe_spacing_m=0.2: keys 'sensor.laser.stripes' / "
       "'sensor.laser.stripe_spacing_m' / "
       "'sensor.laser.ahead_m' place the default head's planes where they cannot be used (with "
       "'sensor.camera.height_m' / 'sensor.camera.look_down_deg'): stripe window: laser plane 2 "
       "does not meet the ground inside the image"},
      {"", "--set sensor.camera.look_down_deg=10",
       "--set sensor.camera.look_down_deg=10: keys 'sensor.laser.stripes' / "
       "'sensor.laser.stripe_spacing_m' / "
       "'sensor.laser.ahead_m' place the default head's planes where they cannot be used (with "
       "'sensor.camera.height_m' / 'sensor.camera.look_down_deg'): stripe window: laser plane 0 "
       "does not meet the ground inside the image"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    std::string yaml = "name: planes\n";
    fs::path cal;
    if (!c.calibration.empty()) {
      cal = Write("cal" + std::to_string(i) + ".yaml", c.calibration);
      yaml += "sensor:\n  calibration: " + cal.filename().string() + "\n";
    }
    const fs::path file = Write("planes" + std::to_string(i) + ".yaml", yaml);
    SCOPED_TRACE(c.expected);
    const Result r = Run("run '" + file.string() + "' --out '" + (dir_ / "out").string() +
                         "' --frames 1 --no-figures --quiet " + c.set);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.out, "");
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    std::string expected = c.expected;
    if (expected.rfind("FILE", 0) == 0) expected = file.string() + expected.substr(4);
    if (const auto at = expected.find("CAL"); at != std::string::npos)
      expected.replace(at, 3, cal.string());
    EXPECT_EQ(r.err.rfind("roughscan: error: " + expected, 0), 0u) << r.err;
  }
}

TEST_F(RunVerbTest, BadInputExitsTwoWithOneLineNamingFileLineAndKey) {
  struct Case {
    std::string yaml;
    std::string args;      // after the scenario path
    std::string expected;  // the stderr line after "roughscan: error: "; FILE = the path
  };
  const std::vector<Case> cases = {
      {"sensor:\n  camera:\n    focal_len: 450\n", "",
       "FILE:3:5: unknown key 'sensor.camera.focal_len' (allowed here: width_px, "},
      {"frames: ten\n", "", "FILE:1:9: key 'frames' must be an integer, got 'ten'"},
      {"sensor:\n  camera:\n    focal_px: -450\n", "",
       "FILE:3:15: key 'sensor.camera.focal_px' must be > 0 and <= 100000, got -450"},
      {"sensor:\n  calibration: missing.yaml\n", "",
       "FILE:2:16: key 'sensor.calibration' names a file that does not exist: "},
      {"terrain:\n  base: {type: heightmap, file: gone.exr}\n", "",
       "FILE:2:33: key 'terrain.base.file' names a file that does not exist: "},
      {"name: x\nsensor: [1, 2\n", "", "FILE:3:1: malformed YAML: "},
      {"name: x\n", "--set sensor.laser.powr_mw=2",
       "--set sensor.laser.powr_mw=2: unknown key 'sensor.laser.powr_mw' (allowed here: "},
      {"name: x\n", "--set sensor.laser.power_mw=-2",
       "--set sensor.laser.power_mw=-2: key 'sensor.laser.power_mw' must be >= 0"},
      {"name: x\n", "--seed minus1",
       "--seed minus1: key 'seed' must be a non-negative integer below 2^64, got 'minus1'"},
      {"name: x\n", "--frames 0", "--frames 0: key 'frames' must be >= 1"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const fs::path file = Write("bad" + std::to_string(i) + ".yaml", c.yaml);
    SCOPED_TRACE(c.yaml + " " + c.args);
    const Result r =
        Run("run '" + file.string() + "' --out '" + (dir_ / "out").string() + "' " + c.args);
    EXPECT_EQ(r.code, 2);
    // Exactly one line on stderr, nothing on stdout.
    EXPECT_EQ(r.out, "");
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    std::string expected = c.expected;
    if (expected.rfind("FILE", 0) == 0) expected = file.string() + expected.substr(4);
    EXPECT_EQ(r.err.rfind("roughscan: error: " + expected, 0), 0u) << r.err;
  }
  // A scenario file that does not exist.
  const Result missing = Run("run '" + (dir_ / "nope.yaml").string() + "'");
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err, "roughscan: error: " + (dir_ / "nope.yaml").string() +
                             ": cannot open the scenario file\n");
}

TEST_F(RunVerbTest, WritesReportWithFixedKeysAndSeries) {
  const Result r = Run(Tiny("a"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(ReadAll(dir_ / "a" / "report.json"));
  for (const char* pointer :
       {"/scenario", "/seed", "/frames", "/scales_m", "/roughness/estimated_std_m",
        "/roughness/true_std_m", "/profile/height_rmse_m", "/profile/detected_fraction",
        "/timing/core_ms_per_frame_median", "/timing/render_ms_per_frame_median"})
    EXPECT_TRUE(report.contains(nlohmann::json::json_pointer(pointer))) << pointer;
  EXPECT_EQ(report["scenario"], "quickstart");
  EXPECT_EQ(report["frames"], 6);
  EXPECT_EQ(report["roughness"]["estimated_std_m"].size(), report["scales_m"].size());
  EXPECT_EQ(report["roughness"]["true_std_m"].size(), report["scales_m"].size());
  // Both truths; on the quickstart fBm nothing is hidden, so they agree within 3 % at 50 mm.
  EXPECT_EQ(report["roughness"]["true_std_m"], report["roughness"]["paired_true_std_m"]);
  const double ground = report["roughness"]["ground_true_std_m"][3].get<double>();
  const double paired = report["roughness"]["paired_true_std_m"][3].get<double>();
  EXPECT_NEAR(ground / paired, 1.0, 0.03) << ground << " " << paired;
  EXPECT_LT(report["profile"]["hidden_fraction"].get<double>(), 0.01);
  // Frame 0 has no previous frame to difference with.
  EXPECT_GE(report["measurement"]["no_measurement_frames"].get<int>(), 1);
  EXPECT_GT(report["profile"]["detected_fraction"].get<double>(), 0.5);
  // series.csv: the fixed columns and one row per frame.
  const std::string csv = ReadAll(dir_ / "a" / "series.csv");
  EXPECT_EQ(csv.rfind("frame,time_s,distance_m,true_class,est_class,est_std_10mm,avg_std_10mm,"
                      "true_std_10mm,",
                      0),
            0u)
      << csv.substr(0, 200);
  EXPECT_NE(csv.find(",est_std_100mm,avg_std_100mm,true_std_100mm,"), std::string::npos);
  EXPECT_NE(csv.find(",ground_true_std_100mm,ground_true_avg_std_100mm"), std::string::npos);
  int lines = 0;
  for (char ch : csv) lines += ch == '\n';
  EXPECT_EQ(lines, 1 + 6);
  EXPECT_NE(csv.find("\n5,0.5,"), std::string::npos);
}

TEST_F(RunVerbTest, SameSeedGivesTheSameReportApartFromTimings) {
  ASSERT_EQ(Run(Tiny("a")).code, 0);
  ASSERT_EQ(Run(Tiny("b")).code, 0);
  ASSERT_EQ(Run(Tiny("c", "--seed 2")).code, 0);
  const auto strip = [](const fs::path& p) {
    auto j = nlohmann::ordered_json::parse(ReadAll(p));
    EXPECT_TRUE(j.contains("timing"));
    j.erase("timing");
    return j.dump(2);
  };
  const std::string a = strip(dir_ / "a" / "report.json");
  EXPECT_EQ(a, strip(dir_ / "b" / "report.json"));
  EXPECT_EQ(ReadAll(dir_ / "a" / "series.csv"), ReadAll(dir_ / "b" / "series.csv"));
  // Byte-identical outside the timing section too: the files differ only inside it.
  const std::string raw_a = ReadAll(dir_ / "a" / "report.json");
  const std::string raw_b = ReadAll(dir_ / "b" / "report.json");
  EXPECT_EQ(raw_a.substr(0, raw_a.find("\"timing\"")), raw_b.substr(0, raw_b.find("\"timing\"")));
  // Another seed is another terrain.
  const auto c = nlohmann::json::parse(ReadAll(dir_ / "c" / "report.json"));
  EXPECT_EQ(c["seed"], 2u);
  EXPECT_NE(a, strip(dir_ / "c" / "report.json"));
}

// --terrain-cache (what a sweep passes its runs): the first run writes its terrain into
// the folder, a second run with the same terrain and seed reads it and reports the same
// as a run without the cache; another seed adds a second entry.
TEST_F(RunVerbTest, TerrainCacheIsSharedAndChangesNothing) {
  const std::string cache = "--terrain-cache '" + (dir_ / "cache").string() + "'";
  ASSERT_EQ(Run(Tiny("plain")).code, 0);
  ASSERT_EQ(Run(Tiny("first", cache)).code, 0);
  const auto entries = [&] {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir_ / "cache"))
      n += e.path().extension() == ".terrain";
    return n;
  };
  EXPECT_EQ(entries(), 1u);
  ASSERT_EQ(Run(Tiny("second", cache)).code, 0);
  EXPECT_EQ(entries(), 1u);
  const auto strip = [](const fs::path& p) {
    auto j = nlohmann::ordered_json::parse(ReadAll(p));
    j.erase("timing");
    return j.dump(2);
  };
  const std::string plain = strip(dir_ / "plain" / "report.json");
  EXPECT_EQ(strip(dir_ / "first" / "report.json"), plain);
  EXPECT_EQ(strip(dir_ / "second" / "report.json"), plain);
  EXPECT_EQ(ReadAll(dir_ / "second" / "series.csv"), ReadAll(dir_ / "plain" / "series.csv"));
  ASSERT_EQ(Run(Tiny("seed2", cache + " --seed 2")).code, 0);
  EXPECT_EQ(entries(), 2u);
}

TEST_F(RunVerbTest, SetChangesTheScenarioAsRun) {
  const Result r = Run(Tiny("s", "--set processing.scales_m=[0.02,0.05] --set name=tiny"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(ReadAll(dir_ / "s" / "report.json"));
  EXPECT_EQ(report["scenario"], "tiny");
  EXPECT_EQ(report["scales_m"], nlohmann::json::parse("[0.02, 0.05]"));
  EXPECT_EQ(report["config"]["processing"]["scales_m"], nlohmann::json::parse("[0.02, 0.05]"));
  EXPECT_EQ(report["config"]["terrain"]["size_m"], nlohmann::json::parse("[1.0, 0.6]"));
}

// --threads changes how many workers render and measure, never the output: one worker
// gives the report and series of every core (a sweep gives each run its share); 0 is refused.
TEST_F(RunVerbTest, ThreadsDoNotChangeTheOutput) {
  const std::string sun = "--set lighting.sun.irradiance_w_m2=300 --set sensor.laser.power_mw=20";
  ASSERT_EQ(Run(Tiny("all", sun)).code, 0);
  const Result one = Run(Tiny("one", sun + " --threads 1"));
  ASSERT_EQ(one.code, 0) << one.err;
  auto all = nlohmann::json::parse(ReadAll(dir_ / "all" / "report.json"));
  auto single = nlohmann::json::parse(ReadAll(dir_ / "one" / "report.json"));
  all.erase("timing");
  single.erase("timing");
  EXPECT_EQ(all, single);
  EXPECT_EQ(ReadAll(dir_ / "all" / "series.csv"), ReadAll(dir_ / "one" / "series.csv"));
  const Result zero = Run(Tiny("zero", "--threads 0"));
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("--threads"), std::string::npos) << zero.err;
}

TEST_F(RunVerbTest, FiguresWhenMatplotlibIsThere) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3-matplotlib is not installed";
  const Result r = Run(Tiny("f", "", "--quiet"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "f" / "figures" / "multiscale_std.png"));
  EXPECT_TRUE(fs::exists(dir_ / "f" / "figures" / "std_100mm_vs_distance.png"));
}

TEST_F(RunVerbTest, SummaryNamesTheReport) {
  const Result r = Run(Tiny("q", "", "--no-figures"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("roughscan run: quickstart, seed 1, backend sim: 6 frames"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("report: " + (dir_ / "q" / "report.json").string()), std::string::npos)
      << r.out;
}

// The navigation loop (core::NavigationBehaviour wired by app/navigation_run.cpp) on a
// small follow_dirt_path: 60 frames are half a drive (38), one survey (8) and a turn, so the
// frame budget ends the run and the report says so; choice keys are parsed and reported
// through their name tables.
TEST_F(RunVerbTest, NavigationStopsAtTheFrameBudgetAndSaysSo) {
  const std::string scenario =
      (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "follow_dirt_path.yaml").string();
  const std::string small =
      " --set 'terrain.size_m=[5.0, 4.0]' --set 'terrain.regions=[{type: path, surface: dirt, "
      "width_m: 1.0, amplitude_m: 1.0, wavelength_m: 10.0}]'";
  const Result r = Run("run '" + scenario + "' --out '" + (dir_ / "n").string() +
                       "' --frames 60 --no-figures --quiet" + small);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(ReadAll(dir_ / "n" / "report.json"));
  const auto& nav = report["navigation"];
  EXPECT_EQ(nav["stop"], "frame_budget");
  EXPECT_EQ(nav["frames"], 60);
  EXPECT_EQ(nav["surveys"], 1);
  EXPECT_EQ(report["frames"], 38);                         // the measured (drive) frames only
  EXPECT_NEAR(nav["driven_m"].get<double>(), 0.74, 1e-9);  // 37 steps of 0.02 m
  EXPECT_EQ(report["config"]["navigation"]["segmentation"]["segmenter"], "csc");
  EXPECT_EQ(report["config"]["navigation"]["segmentation"]["snn_variant"], "pairwise");
  EXPECT_TRUE(fs::exists(dir_ / "n" / "navigation.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "n" / "map.pgm"));
  // A misspelt choice: exit 2, one line naming the key and the allowed spellings.
  const Result bad = Run("run '" + scenario + "' --out '" + (dir_ / "m").string() +
                         "' --frames 1 --quiet --set navigation.segmentation.segmenter=grph");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("key 'navigation.segmentation.segmenter' must be one of {csc,graph}, "
                         "got 'grph'"),
            std::string::npos)
      << bad.err;
}

// Warnings that explain (app/run_health.hpp): a 1 mW stripe in 800 W/m^2 of sun is found
// on no row; the run says so on stderr with the fix, lists it in report.json, exits 0, and
// exits 1 with --strict. A fast robot stops at the terrain's edge, with the frames that
// fit.
TEST_F(RunVerbTest, WarningsExplainAndStrictExitsOne) {
  const std::string sun = "--set lighting.sun.irradiance_w_m2=800";
  const Result r = Run(Tiny("w", sun));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("roughscan: warning [stripe_not_found]: the stripe was found on 0.0 % of "
                       "the visible rows"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("Fix: sensor.laser.power_mw=20 with sensor.camera.bandpass_nm=10"),
            std::string::npos);
  const auto report = nlohmann::json::parse(ReadAll(dir_ / "w" / "report.json"));
  ASSERT_TRUE(report["warnings"].is_array());
  ASSERT_FALSE(report["warnings"].empty());
  EXPECT_EQ(report["warnings"][0]["code"], "stripe_not_found");
  EXPECT_EQ(Run(Tiny("w2", sun + " --strict")).code, 1);
  // A healthy tiny run has an empty list and --strict exits 0.
  const Result ok = Run(Tiny("ok", "--strict"));
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ReadAll(dir_ / "ok" / "report.json"))["warnings"].dump(), "[]");
  // 2 m/s (0.2 m per frame) on a 1 m terrain from x = 0.2 m: the stripe, 0.27 m ahead of
  // the robot, would pass x = 1 m on the fourth frame, so the run stops after three.
  const Result edge = Run(Tiny("e", "--set platform.speed_m_s=2 --set processing.max_speed_m_s=2"));
  ASSERT_EQ(edge.code, 0) << edge.err;
  const auto e = nlohmann::json::parse(ReadAll(dir_ / "e" / "report.json"));
  EXPECT_EQ(e["frames"].get<int>(), 3);
  EXPECT_EQ(e["warnings"][0]["code"], "terrain_edge") << e["warnings"].dump();
  EXPECT_NE(edge.err.find("roughscan: warning [terrain_edge]: the robot reached the terrain's "
                          "edge at x = "),
            std::string::npos)
      << edge.err;
}

// Ways a run goes wrong that the session-12 audit found silent: a terrain smaller than the
// head's reach (the robot starts with the stripe beyond it and measures the extruded
// border, whose truth is extruded too, so the scores look right), and a fixed exposure that
// saturates the sunlit ground (the stripe is not found, and that is not the laser's power).
TEST_F(RunVerbTest, ATinyTerrainAndAnOverexposedGroundAreNamed) {
  // quickstart's stripe meets the ground 0.27 m ahead of the robot at x = 0.2 m: a 0.3 m
  // terrain ends before it.
  const Result tiny = Run(Tiny("t", "--set 'terrain.size_m=[0.3, 0.2]' --strict"));
  EXPECT_EQ(tiny.code, 1) << tiny.err;
  const auto t = nlohmann::json::parse(ReadAll(dir_ / "t" / "report.json"));
  ASSERT_FALSE(t["warnings"].empty());
  EXPECT_EQ(t["warnings"][0]["code"], "off_terrain") << t["warnings"].dump();
  EXPECT_NE(tiny.err.find("roughscan: warning [off_terrain]: the robot started with its front "
                          "wheels or the laser stripe beyond the 0.3 x 0.2 m terrain (start x = "
                          "0.20 m, y = 0.00 m; the head reaches 0.27 m ahead"),
            std::string::npos)
      << tiny.err;
  // The terrain the line asks for starts on the terrain: no off_terrain.
  const Result fits = Run(Tiny("f", "--set 'terrain.size_m=[0.6, 0.4]'"));
  ASSERT_EQ(fits.code, 0) << fits.err;
  EXPECT_EQ(fits.err.find("off_terrain"), std::string::npos) << fits.err;
  // outdoor's head with its exposure loop off and 50 ms in 600 W/m^2 of sun.
  const std::string outdoor =
      (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "outdoor.yaml").string();
  const Result over = Run("run '" + outdoor + "' --out '" + (dir_ / "o").string() +
                          "' --frames 4 --no-figures --quiet --set "
                          "sensor.camera.exposure_control.enabled=false --set "
                          "sensor.camera.exposure_s=0.05 --set 'terrain.size_m=[1.0, 0.6]'");
  ASSERT_EQ(over.code, 0) << over.err;
  EXPECT_NE(over.err.find("roughscan: warning [overexposed]: 100 % of the frames' pixels are at "
                          "full scale in red"),
            std::string::npos)
      << over.err;
  EXPECT_NE(over.err.find("likely cause: the frames are overexposed (overexposed)"),
            std::string::npos)
      << over.err;
}

// A stripe window set by hand: one beside the line is the named cause of the stripe not
// found; one across the image leaves no room for the motion patch, which is bad input
// (exit 2 naming the --set), not a failure (it was "roughscan: failed: pipeline: ...", exit 1).
TEST_F(RunVerbTest, AStripeWindowThatMissesTheLineOrLeavesNoRoomIsNamed) {
  const Result miss = Run(Tiny("m", "--set processing.stripe_window=0,0,60,40"));
  ASSERT_EQ(miss.code, 0) << miss.err;
  EXPECT_NE(miss.err.find("likely cause: the stripe lies outside processing.stripe_window "
                          "(0,0,60,40) or is too faint inside it. Fix: "
                          "processing.stripe_window=auto"),
            std::string::npos)
      << miss.err;
  const Result full = Run(Tiny("n", "--set processing.stripe_window=0,200,320,40"));
  EXPECT_EQ(full.code, 2);
  EXPECT_EQ(full.err,
            "roughscan: error: --set processing.stripe_window=0,200,320,40: key "
            "'processing.stripe_window' (0,200,320,40) leaves no room for the motion search "
            "(pipeline: no room outside the stripe windows for the motion patch). Fix: a "
            "narrower window, or 'auto'\n");
  EXPECT_FALSE(fs::exists(dir_ / "n"));
}

// A recording cut by an interrupted recorder (its last line of frames.jsonl half written)
// replays what it holds and says so (recording_damaged, besides stream_ended); an empty one
// is refused (it was exit 0 with "Fix: frames=0").
TEST_F(RunVerbTest, ATruncatedRecordingIsNamedAndAnEmptyOneRefused) {
  const std::string quickstart =
      (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "quickstart.yaml").string();
  const fs::path rec = dir_ / "rec";
  ASSERT_EQ(Run("record '" + quickstart + "' --backend sim --frames 4 --out '" + rec.string() +
                "' --set 'terrain.size_m=[1.0, 0.6]'")
                .code,
            0);
  const std::string index = ReadAll(rec / "frames.jsonl");
  const std::size_t third = index.find('\n', index.find('\n', index.find('\n') + 1) + 1);
  ASSERT_NE(third, std::string::npos);
  std::ofstream(rec / "frames.jsonl", std::ios::trunc) << index.substr(0, third + 12);
  const Result cut = Run("run '" + quickstart + "' --backend replay:'" + rec.string() +
                         "' --out '" + (dir_ / "cut").string() + "' --no-figures --quiet");
  ASSERT_EQ(cut.code, 0) << cut.err;
  EXPECT_NE(cut.err.find("roughscan: warning [recording_damaged]: " + (rec / "frames.jsonl").string() +
                         ":4: skipped truncated last line"),
            std::string::npos)
      << cut.err;
  EXPECT_NE(cut.err.find("roughscan: warning [stream_ended]: the recording ended after 3 of "),
            std::string::npos)
      << cut.err;
  std::ofstream(rec / "frames.jsonl", std::ios::trunc) << "";
  const Result empty = Run("run '" + quickstart + "' --backend replay:'" + rec.string() +
                           "' --out '" + (dir_ / "empty").string() + "' --no-figures --quiet");
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find(": holds no frame (an empty recording"), std::string::npos)
      << empty.err;
  EXPECT_FALSE(fs::exists(dir_ / "empty"));
}

// Acceptance checks (app/run_checks.hpp): PASS/FAIL lines, `checks` in report.json, and
// --check exits 1 when one fails.
TEST_F(RunVerbTest, ChecksPrintVerdictsAndCheckExitsOne) {
  const fs::path file = Write("checks.yaml",
                              "name: checked\nframes: 4\nterrain: {size_m: [1.0, 0.6]}\n"
                              "checks:\n"
                              "  - {metric: profile.detected_fraction, op: ge, threshold: 0.5, "
                              "why: stripe found}\n"
                              "  - {metric: frames, op: gt, threshold: 100}\n");
  const std::string run = "run '" + file.string() + "' --no-figures --out '";
  const Result r = Run(run + (dir_ / "c").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("    PASS  profile.detected_fraction = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("    FAIL  frames = 4, must be > 100\n"), std::string::npos) << r.out;
  const auto report = nlohmann::json::parse(ReadAll(dir_ / "c" / "report.json"));
  ASSERT_EQ(report["checks"].size(), 2u);
  EXPECT_EQ(report["checks"][0]["passed"], true);
  EXPECT_EQ(report["checks"][1]["passed"], false);
  EXPECT_EQ(Run(run + (dir_ / "c2").string() + "' --check --quiet").code, 1);
  // A misspelt comparison: exit 2 with the allowed spellings and a suggestion.
  const fs::path bad = Write("bad.yaml", "checks:\n  - {metric: frames, op: lte}\n");
  const Result b = Run("run '" + bad.string() + "' --out '" + (dir_ / "b").string() + "'");
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(
      b.err.find(":2:26: key 'checks.0.op' must be one of {lt,le,gt,ge,abs_le}, got 'lte'; did you "
                 "mean 'lt'?\n"),
      std::string::npos)
      << b.err;
}

// Graceful degradation end to end: the paper's 1 mW stripe in full sun is never seen, so
// the robot says so on one stderr line and in report.json, and stops after
// lost_after_frames drive frames (31 frames with the chain's first) without a survey.
TEST_F(RunVerbTest, NavigationWithoutAStripeSaysSoOnceAndStops) {
  const std::string scenario =
      (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "follow_dirt_path_sun.yaml").string();
  const Result r = Run("run '" + scenario + "' --out '" + (dir_ / "s").string() +
                       "' --no-figures --set 'terrain.size_m=[5.0, 4.0]' --set "
                       "sensor.laser.power_mw=1 --set sensor.camera.bandpass_nm=0");
  ASSERT_EQ(r.code, 0) << r.err;
  // With no survey the summary says so instead of printing "CSC nan (recall: ... nan)".
  EXPECT_NE(r.out.find("  traversable pixel accuracy: no survey was scored (the robot made "
                       "none before it stopped; see the warnings)\n"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  const std::string warning =
      "roughscan: warning [stripe_lost]: navigation: the laser stripe is not seen";
  const auto first = r.err.find(warning);
  ASSERT_NE(first, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(warning, first + 1), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing measured to fall back on, stopping"), std::string::npos) << r.err;
  const auto report = nlohmann::json::parse(ReadAll(dir_ / "s" / "report.json"));
  const auto& nav = report["navigation"];
  EXPECT_EQ(nav["stop"], "stripe_lost");
  EXPECT_EQ(nav["stop_reason"],
            "no stripe in 30 drive frames and no measured colour to fall back on");
  EXPECT_EQ(nav["surveys"], 0);
  EXPECT_EQ(nav["frames"], 31);
  const auto& d = nav["degradation"];
  EXPECT_EQ(d["stripe_lost"], true);
  EXPECT_EQ(d["fallback"], "none");
  EXPECT_EQ(d["frames_without_stripe"], 30);
  EXPECT_EQ(d["lost_at_frame"], 31);
  EXPECT_EQ(d["warning"].get<std::string>().rfind(
                "roughscan: warning: navigation: the laser stripe is not seen", 0),
            0u);
  bool listed = false;
  for (const auto& w : report["warnings"]) listed |= w["code"] == "stripe_lost";
  EXPECT_TRUE(listed) << report["warnings"].dump();
}

// The centre-line follower (navigation.follow, core/navigation/path_follower.hpp) end to end
// on a tight-bend layout (development seed 102 on a 6 m x 8 m lawn: the drawn line's
// smallest bend is 1.55 m; 220 frames, about 3 m): the robot steers along the path without
// turning in place, stays on it (simulator truth), and the survey looks toward the bend.
TEST_F(RunVerbTest, FollowerKeepsATightBend) {
  const std::string scenario =
      (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "navigation_layout.yaml").string();
  const Result r = Run("run '" + scenario + "' --out '" + (dir_ / "f").string() +
                       "' --seed 102 --frames 220 --no-figures --quiet --set "
                       "'terrain.size_m=[6.0, 8.0]' --set terrain.regions.0.min_bend_radius_m=1");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(ReadAll(dir_ / "f" / "report.json"));
  const auto& nav = report["navigation"];
  EXPECT_LT(nav["layout"]["min_bend_radius_m"].get<double>(), 2.0);
  // Within the 220 frames the robot either is still following (frame_budget) or has reached
  // the path's end (at 1ab0e27, with the laser-colour stripe meter, it reaches x = 4.35 m at
  // frame 219); never another stop (off the path, turned back, off the terrain).
  EXPECT_TRUE(nav["stop"] == "frame_budget" || nav["stop"] == "path_end") << nav["stop"];
  EXPECT_GE(nav["follow_drives"].get<int>(), 1);
  // The survey adapts to the traced line: a wide view where the line left the view, or a view
  // toward the bend (555e23b: 1 wide + 1 toward the bend; 1ab0e27: 1 wide, the bend then
  // traced within the plain view).
  EXPECT_GE(nav["wide_surveys"].get<int>() + nav["side_surveys"].get<int>(), 1);
  EXPECT_EQ(nav["rotations"], 0);
  EXPECT_EQ(nav["left_path"], false);
  EXPECT_DOUBLE_EQ(nav["on_path_fraction"].get<double>(), 1.0);
  EXPECT_GT(nav["distance_followed_m"].get<double>(), 2.5);
  // The centre within 0.3 m of the true centre line (this run: 0.255 m at most, 0.135 m mean;
  // the path is 0.8-1.2 m wide and on_path_fraction above is the truth's verdict).
  EXPECT_LT(nav["cross_track_error_max_m"].get<double>(), 0.3);
}

}  // namespace
