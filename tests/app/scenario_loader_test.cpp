// The scenario loader: every bad input is refused with one line naming file:line:column
// and the dotted key; overrides pass the same checks; paths resolve against the file.
#include "app/scenario_loader.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/verbs.hpp"
#include "sim/path_layout.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed at the end.
class ScenarioLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("roughscan_loader_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  // The message of the InputError that loading `text` (as t.yaml) throws; "" if none.
  std::string ErrorOf(const std::string& text,
                      const std::vector<ScenarioOverride>& overrides = {}) const {
    try {
      LoadScenarioFromText(text, "t.yaml", overrides);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(ScenarioLoaderTest, ReadsValuesAndKeepsDefaultsElsewhere) {
  const Scenario s = LoadScenarioFromText(
      "name: demo\nseed: 42\nframes: 7\n"
      "sensor:\n  camera:\n    focal_px: 500\n  laser:\n    power_mw: 2.5\n"
      "processing:\n  scales_m: [0.02, 0.05]\n  detrend: huber\n"
      "terrain:\n  size_m: [1.5, 0.5]\n  regions:\n    - {type: strip, surface: grass}\n",
      "t.yaml");
  EXPECT_EQ(s.name, "demo");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.frames, 7);
  EXPECT_DOUBLE_EQ(s.sensor.camera.focal_px, 500.0);
  EXPECT_EQ(s.sensor.camera.width_px, 320);  // default kept
  EXPECT_DOUBLE_EQ(s.sensor.laser.power_mw, 2.5);
  EXPECT_EQ(s.processing.scales_m, (std::vector<double>{0.02, 0.05}));
  EXPECT_EQ(s.processing.detrend, core::Detrend::kHuber);
  EXPECT_DOUBLE_EQ(s.terrain.size_m[0], 1.5);
  ASSERT_EQ(s.terrain.regions.size(), 1u);
  EXPECT_EQ(s.terrain.regions[0].type, sim::RegionShape::kStrip);
  EXPECT_EQ(s.terrain.regions[0].surface, sim::RegionSurface::kGrass);
  EXPECT_EQ(s.source.Where("sensor.camera.focal_px"), "t.yaml:6:15");
  EXPECT_EQ(s.source.Where("sensor.camera.fps"), "t.yaml:5:3");  // nearest written key
}

TEST_F(ScenarioLoaderTest, UnknownKeyListsAllowedKeysAndSuggests) {
  // The allowed list grows as sections gain keys: check its start and the suggestion.
  const std::string e = ErrorOf("sensor:\n  camera:\n    focal: 450\n");
  EXPECT_EQ(e.rfind("t.yaml:3:5: unknown key 'sensor.camera.focal' (allowed here: width_px, "
                    "height_px, focal_px, fps",
                    0),
            0u)
      << e;
  EXPECT_TRUE(e.ends_with("); did you mean 'focal_px'?")) << e;
  // Nothing close: no suggestion.
  const std::string far = ErrorOf("lighting:\n  moon: 1\n");
  EXPECT_EQ(far.rfind("t.yaml:2:3: unknown key 'lighting.moon' (allowed here: sun", 0), 0u) << far;
  EXPECT_EQ(far.find("did you mean"), std::string::npos) << far;
}

// The exposure keys of the simulated and the real camera became one set (issue 14): an old
// key is refused with one line naming its new home, in a file and in --set.
TEST_F(ScenarioLoaderTest, MovedExposureKeysNameTheirNewKey) {
  EXPECT_EQ(ErrorOf("sensor:\n  camera:\n    ae_target: 0.2\n"),
            "t.yaml:3:5: key 'sensor.camera.ae_target' has moved to "
            "'sensor.camera.exposure_control.target'");
  EXPECT_EQ(ErrorOf("hardware:\n  camera:\n    auto_exposure: {enabled: false}\n"),
            "t.yaml:3:5: key 'hardware.camera.auto_exposure' has moved to "
            "'sensor.camera.exposure_control' (target_level is now target, and deadband is "
            "relative to the target)");
  EXPECT_EQ(ErrorOf("", {ParseSetArgument("sensor.camera.auto_exposure=false")}),
            "--set sensor.camera.auto_exposure=false: key 'sensor.camera.auto_exposure' has "
            "moved to 'sensor.camera.exposure_control.enabled'");
  EXPECT_EQ(ErrorOf("hardware:\n  camera:\n    exposure_s: 0.01\n"),
            "t.yaml:3:5: key 'hardware.camera.exposure_s' has moved to 'sensor.camera.exposure_s'");
  // The new keys load into the one controller's config.
  const Scenario s = LoadScenarioFromText(
      "sensor:\n  camera:\n    exposure_control: {target: 0.2, max_gain: 4}\n", "t.yaml");
  EXPECT_DOUBLE_EQ(s.sensor.camera.exposure_control.target, 0.2);
  EXPECT_DOUBLE_EQ(s.sensor.camera.exposure_control.max_gain, 4.0);
  EXPECT_EQ(ErrorOf("sensor:\n  camera:\n    exposure_control: {min_gain: 8, max_gain: 4}\n"),
            "t.yaml:3:34: key 'sensor.camera.exposure_control.min_gain' must be <= max_gain (4), "
            "got 8");
}

TEST_F(ScenarioLoaderTest, MisspelledTopLevelKey) {
  const std::string e = ErrorOf("name: x\nframs: 10\n");
  EXPECT_EQ(e.rfind("t.yaml:2:1: unknown key 'frams' (allowed here: name, seed, frames, ", 0), 0u)
      << e;
  EXPECT_NE(e.find("did you mean 'frames'?"), std::string::npos) << e;
}

TEST_F(ScenarioLoaderTest, WrongTypes) {
  EXPECT_EQ(ErrorOf("frames: many\n"), "t.yaml:1:9: key 'frames' must be an integer, got 'many'");
  EXPECT_EQ(ErrorOf("frames: 2.5\n"), "t.yaml:1:9: key 'frames' must be an integer, got '2.5'");
  EXPECT_EQ(ErrorOf("sensor: 5\n"), "t.yaml:1:9: key 'sensor' must be a map of keys, got '5'");
  EXPECT_EQ(ErrorOf("sensor:\n  laser:\n    power_mw: \"3\"\n"),
            "t.yaml:3:15: key 'sensor.laser.power_mw' must be a number, got '3'");
  EXPECT_EQ(ErrorOf("processing:\n  scales_m: 0.1\n"),
            "t.yaml:2:13: key 'processing.scales_m' must be a list of numbers, got '0.1'");
  EXPECT_EQ(ErrorOf("processing:\n  reject_weak_rows: maybe\n"),
            "t.yaml:2:21: key 'processing.reject_weak_rows' must be true or false, got 'maybe'");
  EXPECT_EQ(ErrorOf("terrain:\n  size_m: [1, 2, 3]\n"),
            "t.yaml:2:11: key 'terrain.size_m' must be a list of 2 numbers, got 3 items");
  EXPECT_EQ(ErrorOf("seed: -3\n"),
            "t.yaml:1:7: key 'seed' must be a non-negative integer below 2^64, got '-3'");
}

TEST_F(ScenarioLoaderTest, OutOfRangeValues) {
  EXPECT_EQ(ErrorOf("sensor:\n  camera:\n    focal_px: -450\n"),
            "t.yaml:3:15: key 'sensor.camera.focal_px' must be > 0 and <= 100000, got -450");
  EXPECT_EQ(ErrorOf("sensor:\n  camera:\n    focal_px: .nan\n"),
            "t.yaml:3:15: key 'sensor.camera.focal_px' must be a finite number, got nan");
  EXPECT_EQ(ErrorOf("processing:\n  scales_m: [0.02, -0.05]\n"),
            "t.yaml:2:13: key 'processing.scales_m' item 1 must be > 0 and <= 10, got -0.05");
  EXPECT_EQ(ErrorOf("processing:\n  detrend: median\n"),
            "t.yaml:2:12: key 'processing.detrend' must be one of {ls,huber,tukey,theil-sen}, "
            "got 'median'");
  EXPECT_EQ(ErrorOf("backend: cloud\n"),
            "t.yaml:1:10: key 'backend' must be one of {sim,hw,replay:*}, got 'cloud'");
}

// A choice is parsed through its enum's name table: a bad value lists the table, with a
// suggestion when it is a near miss, in files and in --set alike.
TEST_F(ScenarioLoaderTest, BadChoiceListsTheTableAndSuggests) {
  EXPECT_EQ(ErrorOf("processing:\n  detrend: hubr\n"),
            "t.yaml:2:12: key 'processing.detrend' must be one of {ls,huber,tukey,theil-sen}, "
            "got 'hubr'; did you mean 'huber'?");
  EXPECT_EQ(ErrorOf("processing:\n  motion_channel: [red]\n"),
            "t.yaml:2:19: key 'processing.motion_channel' must be a string, got a list");
  EXPECT_EQ(ErrorOf("terrain:\n  regions:\n    - {type: strip, surface: heightmap}\n"),
            "t.yaml:3:30: key 'terrain.regions.0.surface' must be one of "
            "{smooth,dirt,grass,mulch,gravel,coarse_gravel,rough_paper,fbm}, got 'heightmap'");
  EXPECT_EQ(ErrorOf("name: x\n", {ParseSetArgument("classification.distance=gauss")}),
            "--set classification.distance=gauss: key 'classification.distance' must be one of "
            "{gaussian,z,euclidean}, got 'gauss'; did you mean 'gaussian'?");
  EXPECT_EQ(ErrorOf("hardware:\n  laser:\n    mode: RTS\n"),
            "t.yaml:3:11: key 'hardware.laser.mode' must be one of {none,rts,dtr,command}, got "
            "'RTS'; did you mean 'rts'?");
}

TEST_F(ScenarioLoaderTest, CrossFieldRulesNameTheKey) {
  // ProcessingConfig::Validate.
  EXPECT_EQ(ErrorOf("processing:\n  scales_m: [0.05, 0.02]\n"),
            "t.yaml:2:13: key 'processing.scales_m' must be strictly increasing");
  // Scenario::Validate, key absent from the file: the nearest enclosing key is named.
  EXPECT_EQ(ErrorOf("terrain:\n  base:\n    type: heightmap\n"),
            "t.yaml:2:3: key 'terrain.base.file' must name an image when terrain.base.type is "
            "'heightmap'");
  EXPECT_EQ(ErrorOf("terrain:\n  regions:\n    - {x_from_m: 0.8, x_to_m: 0.5}\n"),
            "t.yaml:3:31: key 'terrain.regions.0.x_to_m' must be greater than x_from_m "
            "(0.800000), got 0.500000");
}

TEST_F(ScenarioLoaderTest, RealCameraBackendDefaultsToTheApexCentre) {
  // The hw backend's default stripe centre is `apex`; a chosen one is kept, and the
  // simulator keeps the processing default.
  EXPECT_EQ(LoadScenarioFromText("backend: hw\n", "t.yaml").processing.extraction,
            core::Extraction::kApex);
  EXPECT_EQ(LoadScenarioFromText("backend: hw\nprocessing: {extraction: gaussian}\n", "t.yaml")
                .processing.extraction,
            core::Extraction::kGaussian);
  EXPECT_EQ(LoadScenarioFromText("backend: hw\n", "t.yaml",
                                 {ParseSetArgument("processing.extraction=max")})
                .processing.extraction,
            core::Extraction::kMax);
  EXPECT_EQ(LoadScenarioFromText("backend: sim\n", "t.yaml").processing.extraction,
            core::ProcessingConfig{}.extraction);
}

TEST_F(ScenarioLoaderTest, RealCameraBackendLeavesTheWindowAlignmentOff) {
  // Off on the hw backend unless chosen (file or --set); the simulator keeps the default.
  EXPECT_EQ(LoadScenarioFromText("backend: hw\n", "t.yaml").processing.window_alignment_px, 0);
  EXPECT_EQ(LoadScenarioFromText("backend: hw\nprocessing: {window_alignment_px: 8}\n", "t.yaml")
                .processing.window_alignment_px,
            8);
  EXPECT_EQ(LoadScenarioFromText("backend: hw\n", "t.yaml",
                                 {ParseSetArgument("processing.window_alignment_px=12")})
                .processing.window_alignment_px,
            12);
  EXPECT_EQ(LoadScenarioFromText("backend: sim\n", "t.yaml").processing.window_alignment_px,
            core::ProcessingConfig{}.window_alignment_px);
}

TEST_F(ScenarioLoaderTest, FocusInsideTheFocalLengthIsRefused) {
  EXPECT_EQ(ErrorOf("sensor:\n  camera:\n    focus_distance_m: 0.002\n"),
            "t.yaml:3:23: key 'sensor.camera.focus_distance_m' must exceed the focal length "
            "focal_px x pixel_pitch_m (0.002520 m), got 0.002000");
}

TEST_F(ScenarioLoaderTest, UnknownKeyInsideAListItem) {
  EXPECT_EQ(ErrorOf("terrain:\n  regions:\n    - type: strip\n      colour: red\n"),
            "t.yaml:4:7: unknown key 'terrain.regions.0.colour' (allowed here: type, surface, "
            "x_from_m, x_to_m, width_m, amplitude_m, wavelength_m, centre_line, min_bend_radius_m, "
            "width_range_m, layout_seed, patches, obstacles, center_m, radius_m)");
}

TEST_F(ScenarioLoaderTest, DuplicateKey) {
  EXPECT_EQ(ErrorOf("frames: 3\nframes: 4\n"),
            "t.yaml:2:1: key 'frames' appears twice in the same map");
}

TEST_F(ScenarioLoaderTest, MalformedYaml) {
  const std::string e = ErrorOf("name: x\nsensor: [1, 2\n");
  EXPECT_EQ(e.rfind("t.yaml:3:1: malformed YAML: ", 0), 0u) << e;
  EXPECT_EQ(ErrorOf("- 1\n- 2\n"), "t.yaml:1:1: a scenario must be a map of keys, got a list");
  EXPECT_EQ(ErrorOf(""), "t.yaml:1:1: a scenario must be a map of keys, got nothing (null)");
}

TEST_F(ScenarioLoaderTest, MissingCalibrationAndHeightmapFiles) {
  const fs::path file = Write("s.yaml", "sensor:\n  calibration: nothere.yaml\n");
  try {
    LoadScenario(file);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              file.string() + ":2:16: key 'sensor.calibration' names a file that does not exist: " +
                  (dir_ / "nothere.yaml").string());
  }
  const fs::path map = Write("m.yaml", "terrain:\n  base: {type: heightmap, file: h.exr}\n");
  try {
    LoadScenario(map);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              map.string() + ":2:33: key 'terrain.base.file' names a file that does not exist: " +
                  (dir_ / "h.exr").string());
  }
  const fs::path missing = dir_ / "absent.yaml";
  try {
    LoadScenario(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), missing.string() + ": cannot open the scenario file");
  }
  // A relative path also names the absolute path tried and the working directory.
  const fs::path relative = fs::relative(missing, fs::current_path());
  try {
    LoadScenario(relative);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), relative.string() +
                                         ": cannot open the scenario file (looked for " +
                                         fs::absolute(relative).string() + "; working directory " +
                                         fs::current_path().string() + ")");
  }
}

TEST_F(ScenarioLoaderTest, RelativePathsResolveAgainstTheScenarioFolder) {
  fs::create_directories(dir_ / "cal");
  Write("cal/head.yaml", "%YAML:1.0\n");
  fs::create_directories(dir_ / "sub");
  const fs::path file =
      Write("sub/s.yaml", "sensor:\n  calibration: ../cal/head.yaml\nbackend: replay:rec\n");
  const Scenario s = LoadScenario(file);
  EXPECT_EQ(s.sensor.calibration, (dir_ / "cal" / "head.yaml").string());
  EXPECT_EQ(s.backend, "replay:" + (dir_ / "sub" / "rec").string());
  EXPECT_EQ(s.source.directory, dir_ / "sub");
}

TEST_F(ScenarioLoaderTest, SetArgumentIgnoresBlanksAroundKeyAndValue) {
  const ScenarioOverride o = ParseSetArgument(" sensor.camera.focal_px = 400 ");
  EXPECT_EQ(o.key, "sensor.camera.focal_px");
  EXPECT_EQ(o.value, "400");
  const Scenario s = LoadScenarioFromText("name: x\n", "t.yaml", {o});
  EXPECT_DOUBLE_EQ(s.sensor.camera.focal_px, 400.0);
  try {
    ParseSetArgument("  =3");
    ADD_FAILURE() << "a blank key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--set   =3: expected KEY=VALUE with a dotted key, e.g. "
              "lighting.sun.irradiance_w_m2=800");
  }
}

TEST_F(ScenarioLoaderTest, SetOverridesWithTheSameChecks) {
  const Scenario s = LoadScenarioFromText(
      "name: x\nterrain:\n  regions:\n    - {surface: grass}\n", "t.yaml",
      {ParseSetArgument("lighting.sun.irradiance_w_m2=800"),
       ParseSetArgument("processing.scales_m=[0.02, 0.1]"),
       ParseSetArgument("terrain.regions.0.surface=gravel"), ParseSetArgument("name=other")});
  EXPECT_DOUBLE_EQ(s.lighting.sun.irradiance_w_m2, 800.0);
  EXPECT_EQ(s.processing.scales_m, (std::vector<double>{0.02, 0.1}));
  EXPECT_EQ(s.terrain.regions[0].surface, sim::RegionSurface::kGravel);
  EXPECT_EQ(s.name, "other");
  EXPECT_EQ(s.source.Where("lighting.sun.irradiance_w_m2"),
            "--set lighting.sun.irradiance_w_m2=800");

  const std::string unknown = ErrorOf("name: x\n", {ParseSetArgument("sensor.camera.focal=3")});
  EXPECT_EQ(unknown.rfind("--set sensor.camera.focal=3: unknown key 'sensor.camera.focal' "
                          "(allowed here: width_px, height_px, focal_px, fps",
                          0),
            0u)
      << unknown;
  EXPECT_TRUE(unknown.ends_with("); did you mean 'focal_px'?")) << unknown;
  EXPECT_EQ(ErrorOf("name: x\n", {ParseSetArgument("sensor.laser.power_mw=-1")}),
            "--set sensor.laser.power_mw=-1: key 'sensor.laser.power_mw' must be >= 0 and <= "
            "10000, got -1");
  EXPECT_EQ(ErrorOf("name: x\n", {ParseSetArgument("frames=abc")}),
            "--set frames=abc: key 'frames' must be an integer, got 'abc'");
  EXPECT_EQ(ErrorOf("name: x\n", {ParseSetArgument("name.first=a")}),
            "--set name.first=a: key 'name.first': 'name' holds a value, not a section");
  EXPECT_EQ(ErrorOf("name: x\n", {ParseSetArgument("terrain.regions.3.surface=dirt")}),
            "--set terrain.regions.3.surface=dirt: key 'terrain.regions.3.surface': "
            "'terrain.regions' is a list of 0 items; '3' is not an index into it");
  EXPECT_EQ(ErrorOf("name: x\n", {ParseSetArgument("sensor..fps=3")}),
            "--set sensor..fps=3: key 'sensor..fps' is not a dotted path like "
            "'sensor.laser.power_mw'");
  const std::string bad_value = ErrorOf("name: x\n", {ParseSetArgument("processing.scales_m=[1,")});
  EXPECT_EQ(bad_value.rfind("--set processing.scales_m=[1,: key 'processing.scales_m' has a "
                            "malformed value '[1,': ",
                            0),
            0u)
      << bad_value;
  try {
    ParseSetArgument("frames");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--set frames: expected KEY=VALUE with a dotted key, e.g. "
              "lighting.sun.irradiance_w_m2=800");
  }
}

TEST_F(ScenarioLoaderTest, SeedOverrideAndCheckOverride) {
  const Scenario s = LoadScenarioFromText("seed: 3\n", "t.yaml", {{"seed", "99", "--seed 99"}});
  EXPECT_EQ(s.seed, 99u);
  EXPECT_EQ(ErrorOf("seed: 3\n", {{"seed", "x", "--seed x"}}),
            "--seed x: key 'seed' must be a non-negative integer below 2^64, got 'x'");
  EXPECT_NO_THROW(CheckOverride({"platform.speed_m_s", "0.2", "axis"}));
  try {
    CheckOverride({"platform.speed_m_s", "-1", "axis platform.speed_m_s"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "axis platform.speed_m_s: key 'platform.speed_m_s' must be >= 0 and <= 10, got -1");
  }
}

TEST_F(ScenarioLoaderTest, CommandLineOverridesApplyTheSetsThenTheFlags) {
  // Every --set in order, then --seed, --frames, --backend; empty flags are left out.
  const std::vector<ScenarioOverride> o =
      CommandLineOverrides({"frames=4", "seed=7"}, "11", "", "replay:rec");
  ASSERT_EQ(o.size(), 4u);
  EXPECT_EQ(o[0].key + "=" + o[0].value + " / " + o[0].origin, "frames=4 / --set frames=4");
  EXPECT_EQ(o[1].key + "=" + o[1].value + " / " + o[1].origin, "seed=7 / --set seed=7");
  EXPECT_EQ(o[2].key + "=" + o[2].value + " / " + o[2].origin, "seed=11 / --seed 11");
  EXPECT_EQ(o[3].key + "=" + o[3].value + " / " + o[3].origin,
            "backend=replay:rec / --backend replay:rec");
  EXPECT_TRUE(CommandLineOverrides({}, "", "").empty());
  // The dedicated flag wins over a --set of the same key, and its errors name the flag.
  const Scenario s = LoadScenarioFromText("seed: 3\nframes: 9\n", "t.yaml",
                                          CommandLineOverrides({"seed=4", "frames=5"}, "6", "2"));
  EXPECT_EQ(s.seed, 6u);
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(ErrorOf("name: x\n", CommandLineOverrides({}, "", "0"))
                .rfind("--frames 0: key 'frames' must be >= 1", 0),
            0u);
  EXPECT_THROW(CommandLineOverrides({"frames"}, "", ""), InputError);
}

// Mistakes of the session-12 audit (issue 20): each is refused with the place that made it.
TEST_F(ScenarioLoaderTest, ErrorsNameTheFileLineOrTheOverrideThatMadeThem) {
  // A key written twice in the file is the file's fault, even when --frames also sets it.
  EXPECT_EQ(ErrorOf("name: x\nframes: 3\nframes: 4\n", CommandLineOverrides({}, "", "3")),
            "t.yaml:3:1: key 'frames' appears twice in the same map");
  // A misspelt section that only an override wrote is the override's.
  EXPECT_EQ(ErrorOf("name: x\n", {ParseSetArgument("sensr.laser.power_mw=1")})
                .rfind("--set sensr.laser.power_mw=1: unknown key 'sensr' (allowed here: ", 0),
            0u);
  // An item of a list set by --set: the list's rule names the --set, not the file's line.
  EXPECT_EQ(ErrorOf("processing: {scales_m: [0.01, 0.02]}\n",
                    {ParseSetArgument("processing.scales_m.0=0.5")}),
            "--set processing.scales_m.0=0.5: key 'processing.scales_m' must be strictly "
            "increasing");
  // A value set inside a key that holds a string (not a section) is the override's.
  EXPECT_EQ(ErrorOf("processing: {detrend: ls}\n",
                    {ParseSetArgument("processing.stripe_window.row_from=2")}),
            "--set processing.stripe_window.row_from=2: key 'processing.stripe_window' must be "
            "a string, got a map");
  // --backend is a string as written: "replay:" is not read as a YAML map.
  EXPECT_EQ(ErrorOf("name: x\n", CommandLineOverrides({}, "", "", "replay:")),
            "--backend replay:: key 'backend' must be one of {sim,hw,replay:*}, got 'replay:'");
  // A second YAML document would be dropped unseen.
  EXPECT_EQ(ErrorOf("name: x\nframes: 2\n---\nframes: 3\n"),
            "t.yaml:4: a scenario file holds one YAML document; a second one starts here "
            "(after a '---' line): merge them or remove it");
  // The name is the default output folder: no path in it.
  for (const std::string name : {"../../etc", "a/b", "..", "''"})
    EXPECT_EQ(ErrorOf("name: " + name + "\n").rfind("t.yaml:1:7: key 'name' must be a plain "
                                                     "name without '/', '\\' or line breaks",
                                                     0),
              0u)
        << name;
  EXPECT_EQ(ErrorOf("name: my run.v2\n"), "");
}

// An empty file (blanks and comments only) is refused even when flags would fill it.
TEST_F(ScenarioLoaderTest, AnEmptyScenarioFileIsRefused) {
  const fs::path empty = Write("empty.yaml", "# nothing yet\n\n");
  try {
    LoadScenario(empty, CommandLineOverrides({}, "", "3"));
    ADD_FAILURE() << "loaded an empty file";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              empty.string() + ": the scenario file is empty (a scenario is a map of keys, e.g. "
                               "'name: demo'; scenarios/quickstart.yaml is a start)");
  }
}

TEST_F(ScenarioLoaderTest, ShippedScenariosLoad) {
  for (const auto& entry : fs::directory_iterator(fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(LoadScenario(entry.path()));
  }
}

}  // namespace
}  // namespace roughscan::app

namespace roughscan::app {
namespace {

// A random path layout on a 20 m x 10 m lawn (the navigation benchmark's terrain).
std::string RandomPathScenario(const std::string& path_extra, const std::string& more = "") {
  return "seed: 4\nterrain:\n  base: {type: grass}\n  size_m: [20.0, 10.0]\n"
         "  resolution_m: 0.004\n  regions:\n"
         "    - {type: path, surface: dirt, centre_line: random" +
         path_extra + "}\n" + more +
         "platform:\n  start_x_m: 2.5\n  start_on_path: true\nnavigation:\n  enabled: true\n";
}

TEST_F(ScenarioLoaderTest, RandomPathIsDrawnFromTheSeedWithTheStartOnIt) {
  const Scenario a =
      LoadScenarioFromText(RandomPathScenario(", patches: 4, obstacles: 2"), "t.yaml");
  const Scenario b =
      LoadScenarioFromText(RandomPathScenario(", patches: 4, obstacles: 2"), "t.yaml");
  const Scenario c = LoadScenarioFromText(RandomPathScenario(", patches: 4, obstacles: 2"),
                                          "t.yaml", {{"seed", "5", "--seed 5"}});
  const sim::RegionConfig& path = a.terrain.regions[0];
  ASSERT_TRUE(path.layout);
  // The generated patches and rocks follow the typed region; the same seed draws the same.
  ASSERT_EQ(a.terrain.regions.size(), 7u);
  ASSERT_EQ(b.terrain.regions.size(), 7u);
  for (std::size_t i = 1; i < 7; ++i)
    EXPECT_EQ(a.terrain.regions[i].center_m, b.terrain.regions[i].center_m);
  EXPECT_NE(c.terrain.regions[0].layout->y_m, path.layout->y_m);
  // The start pose is on the centre line at x = 2.5 m, along it.
  EXPECT_DOUBLE_EQ(a.platform.start_y_m, path.layout->CentreYAt(2.5));
  EXPECT_NEAR(a.platform.start_heading_deg, path.layout->HeadingAt(2.5) * 180 / 3.14159265358979,
              1e-9);
  EXPECT_TRUE(path.layout->Contains(a.platform.start_x_m, a.platform.start_y_m));
  // layout_seed pins the layout whatever the scenario seed.
  const Scenario d = LoadScenarioFromText(RandomPathScenario(", layout_seed: 4"), "t.yaml",
                                          {{"seed", "9", "--seed 9"}});
  EXPECT_EQ(d.terrain.regions[0].layout->y_m, path.layout->y_m);
}

TEST_F(ScenarioLoaderTest, SineStartOnPathDerivesTheTangent) {
  const Scenario s = LoadScenarioFromText(
      "terrain:\n  size_m: [20.0, 10.0]\n  regions:\n"
      "    - {type: path, surface: dirt, width_m: 1.0, amplitude_m: 1.0, wavelength_m: 10.0}\n"
      "platform:\n  start_x_m: 0.0\n  start_on_path: true\n",
      "t.yaml");
  // y = sin(2 pi x / 10): at x = 0, y = 0 and dy/dx = 2 pi / 10.
  EXPECT_NEAR(s.platform.start_y_m, 0.0, 1e-12);
  EXPECT_NEAR(s.platform.start_heading_deg,
              std::atan(2 * 3.14159265358979 / 10) * 180 / 3.14159265358979, 1e-9);
}

TEST_F(ScenarioLoaderTest, BadLayoutsNameTheKeyAndValue) {
  EXPECT_EQ(ErrorOf(RandomPathScenario(", min_bend_radius_m: 0.5")),
            "t.yaml:7:75: key 'terrain.regions.0.min_bend_radius_m' must be at least 0.8 m for a "
            "path up to 1.2 m wide (half the width plus 0.2 m), got 0.5");
  EXPECT_EQ(ErrorOf(RandomPathScenario(", width_range_m: [0.8, 9.0]")),
            "t.yaml:7:71: key 'terrain.regions.0.width_range_m' widest width 9 m does not fit the "
            "terrain (size_m y 10 m leaves at most 7 m with 1.5 m each side)");
  EXPECT_EQ(ErrorOf(RandomPathScenario("", ""),
                    {{"platform.start_x_m", "25", "--set platform.start_x_m=25"}}),
            "--set platform.start_x_m=25: key 'platform.start_x_m' start pose is off the terrain "
            "(x from 0 to 20 m), got 25");
  EXPECT_EQ(ErrorOf("terrain:\n  size_m: [4.0, 2.0]\nplatform:\n  start_y_m: -1.5\n"),
            "t.yaml:4:14: key 'platform.start_y_m' start pose is off the terrain (y from -1 to 1 "
            "m), got -1.5");
  // A rock on the start of a navigation run (the start's y is the drawn centre line's).
  const std::string rock = ErrorOf(RandomPathScenario(
      "", "    - {type: patch, surface: coarse_gravel, center_m: [2.6, 0.0], radius_m: 3}\n"));
  EXPECT_EQ(rock.rfind("t.yaml:8:55: key 'terrain.regions.1.center_m' a coarse_gravel patch "
                       "(radius 3 m at [2.6, 0]) covers the start pose (2.5, ",
                       0),
            0u)
      << rock;
  EXPECT_EQ(rock.back(), ')');
}

}  // namespace
}  // namespace roughscan::app
