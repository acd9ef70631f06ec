// The command line's own errors: a misspelt verb or option gets one line with the closest
// name and exit code 2 (app/cli_usage.hpp), from the edit distance of app/did_you_mean.hpp;
// the same lines from `roughscan` and the lean `roughscan-analyze`.
#include "app/did_you_mean.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "tests/app/verb_process.hpp"

namespace roughscan::app {
namespace {

TEST(DidYouMeanTest, EditDistanceCountsSingleCharacterEdits) {
  EXPECT_EQ(EditDistance("", ""), 0u);
  EXPECT_EQ(EditDistance("run", "run"), 0u);
  EXPECT_EQ(EditDistance("runn", "run"), 1u);       // deletion
  EXPECT_EQ(EditDistance("rn", "run"), 1u);         // insertion
  EXPECT_EQ(EditDistance("gravle", "gravel"), 2u);  // a swap is two substitutions
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("abc", ""), 3u);
}

TEST(DidYouMeanTest, ClosestMatchIsNearOrAPrefix) {
  const std::vector<std::string> verbs{"run", "render", "record", "analyze", "templates"};
  EXPECT_EQ(ClosestMatch("runn", verbs), "run");
  EXPECT_EQ(ClosestMatch("rendr", verbs), "render");
  EXPECT_EQ(ClosestMatch("temp", verbs), "templates");  // a prefix of 3+ characters
  EXPECT_EQ(ClosestMatch("xyzzy", verbs), "");          // nothing is that close
  EXPECT_EQ(DidYouMean("analyse", verbs), "; did you mean 'analyze'?");
  EXPECT_EQ(DidYouMean("zz", verbs), "");
}

using test::VerbResult;

class CliTest : public test::VerbTest {
 protected:
  CliTest() : VerbTest("roughscan_cli_") {}
};

// The error has exactly one line and nothing of CLI11's own wording before it.
void ExpectOneLine(const VerbResult& r) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_EQ(r.err.find("following argument"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(CliTest, MisspeltVerbNamesTheClosestVerb) {
  const VerbResult r = Run("runn scenarios/quickstart.yaml");
  ExpectOneLine(r);
  EXPECT_EQ(r.err.rfind("roughscan: error: argument 1 'runn' is not a verb; did you mean 'run'? "
                        "(verbs: run, ",
                        0),
            0u)
      << r.err;
  EXPECT_EQ(Run("xyzzy").err.find("did you mean"), std::string::npos);
}

TEST_F(CliTest, MisspeltSubVerbNamesTheClosestSubVerb) {
  const VerbResult t = Run("templates buidl scenarios/templates.yaml");
  ExpectOneLine(t);
  EXPECT_EQ(t.err,
            "roughscan: error: argument 2 'buidl' is not a 'roughscan templates' verb; did you "
            "mean 'build'? (verbs: build, transfer; see roughscan templates --help)\n");
  const VerbResult h = Run("hw lst");
  ExpectOneLine(h);
  EXPECT_NE(h.err.find("'lst' is not a 'roughscan hw' verb; did you mean 'list'?"),
            std::string::npos)
      << h.err;
  const VerbResult none = Run("calibrate");
  ExpectOneLine(none);
  EXPECT_EQ(none.err,
            "roughscan: error: 'roughscan calibrate' needs a verb: camera, laser (see roughscan "
            "calibrate --help)\n");
}

TEST_F(CliTest, MisspeltOptionIsOneLineNamingItsPositionVerbAndClosestOption) {
  const VerbResult r = Run("run scenarios/quickstart.yaml --frame 10");
  ExpectOneLine(r);
  EXPECT_EQ(r.err,
            "roughscan: error: argument 3 '--frame' is not an option of 'roughscan run'; did you "
            "mean '--frames'? (see roughscan run --help)\n");
  // Before the positional, and as --name=value: the same option named.
  EXPECT_EQ(Run("run --frame 10 scenarios/quickstart.yaml").err,
            "roughscan: error: argument 2 '--frame' is not an option of 'roughscan run'; did you "
            "mean '--frames'? (see roughscan run --help)\n");
  EXPECT_NE(Run("run scenarios/quickstart.yaml --frame=10").err.find("argument 3 '--frame' is"),
            std::string::npos);
  const VerbResult a = Run("analyze p.csv --scales 0.1");
  ExpectOneLine(a);
  EXPECT_NE(a.err.find("did you mean '--scales-m'?"), std::string::npos) << a.err;
  // A misspelt option is named even where CLI11 stops first at the option it hides.
  const VerbResult hidden = Run("templates build scenarios/templates.yaml --ot x.yaml");
  ExpectOneLine(hidden);
  EXPECT_NE(hidden.err.find("argument 4 '--ot' is not an option of 'roughscan templates build'; "
                            "did you mean '--out'?"),
            std::string::npos)
      << hidden.err;
  // A word too many is named with its position.
  EXPECT_EQ(Run("run a.yaml b.yaml").err,
            "roughscan: error: argument 3 'b.yaml' was not expected by 'roughscan run' (see "
            "roughscan run --help)\n");
}

TEST_F(CliTest, EveryVerbGivesOneLineForAMisspeltOption) {
  // Every verb and sub-verb: `--frame 10` is one line naming the option and the command.
  // The verbs the root lists must all be here, so a new verb is not left out.
  const std::vector<std::string> commands{
      "run",          "analyze",         "stripe",         "sweep",           "sweep merge",
      "schema",       "hw list",         "hw ptu",         "hw camera",       "record",
      "calibrate camera", "calibrate laser", "templates build", "templates transfer", "render"};
  const std::string listed = Run("runn").err;
  const std::string verbs = listed.substr(listed.find("(verbs: ") + 8);
  for (std::size_t begin = 0; begin < verbs.size();) {
    const std::size_t end = verbs.find_first_of(",;", begin);
    const std::string verb = verbs.substr(begin, end - begin);
    const bool checked = std::any_of(commands.begin(), commands.end(), [&](const std::string& c) {
      return c == verb || c.rfind(verb + " ", 0) == 0;
    });
    EXPECT_TRUE(checked) << "verb '" << verb << "' is not checked below";
    if (verbs[end] == ';') break;
    begin = end + 2;
  }
  for (const std::string& command : commands) {
    const VerbResult r = Run(command + " --frame 10");
    ExpectOneLine(r);
    const std::string at = std::to_string(1 + std::count(command.begin(), command.end(), ' ') + 1);
    EXPECT_EQ(r.err.rfind("roughscan: error: argument " + at + " '--frame' is not an option of "
                          "'roughscan " + command + "'",
                          0),
              0u)
        << r.err;
    EXPECT_TRUE(r.err.ends_with("(see roughscan " + command + " --help)\n")) << r.err;
  }
}

TEST_F(CliTest, LeanAnalyzeGivesTheSameOneLineUsageErrors) {
  // roughscan-analyze is `roughscan analyze` without the verb: the same lines, naming
  // itself as the command and counting positions in its own arguments.
  const auto lean = [&](const std::string& args) {
    return test::RunRoughscan(args, dir_, ROUGHSCAN_ANALYZE_EXE);
  };
  const VerbResult option = lean("p.csv --scales 0.1");
  ExpectOneLine(option);
  EXPECT_EQ(option.err,
            "roughscan-analyze: error: argument 2 '--scales' is not an option of "
            "'roughscan-analyze'; did you mean '--scales-m'? (see roughscan-analyze --help)\n");
  EXPECT_EQ(Run("analyze p.csv --scales 0.1").err,
            "roughscan: error: argument 3 '--scales' is not an option of 'roughscan analyze'; "
            "did you mean '--scales-m'? (see roughscan analyze --help)\n");
  const VerbResult assigned = lean("--formt=csv p.csv");
  ExpectOneLine(assigned);
  EXPECT_NE(assigned.err.find("argument 1 '--formt' is not an option of 'roughscan-analyze'; did "
                              "you mean '--format'?"),
            std::string::npos)
      << assigned.err;
  // A choice value: the closest allowed one, from both executables.
  const VerbResult choice = lean("p.csv --detrend hubr");
  ExpectOneLine(choice);
  EXPECT_EQ(choice.err,
            "roughscan-analyze: error: --detrend: hubr not in {ls,huber,tukey,theil-sen}; did "
            "you mean 'huber'? (see roughscan-analyze --help)\n");
  EXPECT_EQ(Run("analyze p.csv --detrend hubr").err,
            "roughscan: error: 'roughscan analyze': --detrend: hubr not in "
            "{ls,huber,tukey,theil-sen}; did you mean 'huber'? (see roughscan analyze --help)\n");
  EXPECT_EQ(lean("p.csv --format xml").err.find("did you mean"), std::string::npos);
  // Nothing to analyse, and a word the verb does not take.
  const VerbResult none = lean("");
  ExpectOneLine(none);
  EXPECT_EQ(none.err,
            "roughscan-analyze: error: PROFILE is required (see roughscan-analyze --help)\n");
  const VerbResult missing = lean("p.csv --scales-m");
  ExpectOneLine(missing);
  EXPECT_EQ(missing.err.find("following argument"), std::string::npos) << missing.err;
  // Bad input is still the verb's own line.
  const VerbResult input = lean("no_such.csv");
  ExpectOneLine(input);
  EXPECT_EQ(input.err, "roughscan-analyze: error: no_such.csv: cannot open profile file\n");
}

// `roughscan analyze` with ROUGHSCAN_ANALYZE_IN_PROCESS set to `in_process` ("" unsets it).
VerbResult RunMain(const std::string& args, const std::filesystem::path& dir,
                   const std::string& in_process) {
  if (in_process.empty())
    ::unsetenv("ROUGHSCAN_ANALYZE_IN_PROCESS");
  else
    ::setenv("ROUGHSCAN_ANALYZE_IN_PROCESS", in_process.c_str(), 1);
  VerbResult r = test::RunRoughscan(args, dir);
  ::unsetenv("ROUGHSCAN_ANALYZE_IN_PROCESS");
  return r;
}

TEST_F(CliTest, AnalyzeHandedToTheLeanExecutableGivesTheSameBytes) {
  // `roughscan analyze` runs as the roughscan-analyze beside it (app/analyze_handoff.hpp):
  // every output, error line and exit code is the in-process verb's, byte for byte.
  std::string csv = "x_m,z_m\n";
  for (int i = 0; i < 40; ++i)
    csv += std::to_string(0.001 * i) + "," + std::to_string(0.0003 * ((i * 7) % 11)) + "\n";
  Write("p.csv", csv);
  Write("dup.csv", "x_m,z_m\n0,0\n0.001,0\n0.001,1\n0.002,0\n");
  const std::string p = "'" + (dir_ / "p.csv").string() + "'";
  const std::string dup = "'" + (dir_ / "dup.csv").string() + "'";
  for (const std::string& args : std::vector<std::string>{
           "analyze " + p + " --scales-m 0.005,0.01", "analyze " + p + " --scales-m 0.005 --format csv",
        "analyze " + p + " " + p + " --scales-m 0.004", "analyze /dev/fd/3 --scales-m 0.004 3< " + p,
        "analyze " + p + " --parameters --scales-m 0.005", std::string("analyze --help"),
        std::string("analyze"), "analyze " + p + " --scales 0.1",
        "analyze " + p + " --detrend hubr", std::string("analyze --version"),
        "analyze " + p + " --format xml", std::string("analyze no_such.csv"),
        "analyze " + dup + " --scales-m 0.003", "analyze " + p + " --scales-m 0.001"}) {
    const VerbResult in_process = RunMain(args, dir_, "1");
    const VerbResult handed = RunMain(args, dir_, "");
    EXPECT_EQ(handed.code, in_process.code) << args;
    EXPECT_EQ(handed.out, in_process.out) << args;
    EXPECT_EQ(handed.err, in_process.err) << args;
    EXPECT_EQ(in_process.code == 0, in_process.err.empty()) << args << ": " << in_process.err;
  }
}

TEST_F(CliTest, AnalyzeIsHandedToTheExecutableBesideItWithTheSameArguments) {
  // A copy of roughscan with a stand-in roughscan-analyze beside it that prints its arguments
  // and the hand-off variable: `analyze` goes there with its arguments unchanged, other verbs
  // do not, and ROUGHSCAN_ANALYZE_IN_PROCESS keeps it in process. (A script's $0 is its own
  // path; that argv[0] is passed unchanged shows in the previous test: the help text's
  // usage line names it.)
  const std::filesystem::path copy = dir_ / "roughscan";
  std::filesystem::copy_file(ROUGHSCAN_EXE, copy);
  const std::filesystem::path stand_in = Write(
      "roughscan-analyze", "#!/bin/sh\necho \"lean $ROUGHSCAN_ANALYZE_HANDOFF $*\"\n");
  std::filesystem::permissions(stand_in, std::filesystem::perms::owner_exec,
                               std::filesystem::perm_options::add);
  const VerbResult handed = test::RunRoughscan("analyze p.csv --scales-m 0.01", dir_, copy);
  EXPECT_EQ(handed.code, 0) << handed.err;
  EXPECT_EQ(handed.out, "lean 1 analyze p.csv --scales-m 0.01\n");
  const VerbResult kept = RunMain("analyze no_such.csv", dir_, "yes");
  EXPECT_EQ(kept.err, "roughscan: error: no_such.csv: cannot open profile file\n");
  const VerbResult other = test::RunRoughscan("schema --help", dir_, copy);
  EXPECT_EQ(other.out.find("lean"), std::string::npos) << other.out;
  EXPECT_EQ(other.code, 0) << other.err;
}

TEST_F(CliTest, AnalyzeBadInputIsOneLineAndExitTwoFromEveryExecutable) {
  // The bad profiles, from `roughscan analyze` (handed off and in process) and from
  // roughscan-analyze: exit 2, one line naming the file and the line or the scale.
  Write("short.csv", "x_m,z_m\n0,0\n0.001,1\n0.002,0\n0.003,1\n");
  Write("nan.csv", "x_m,z_m\n0,nan\n0.001,\n0.002,NaN\n0.003,nan\n");
  Write("back.csv", "x_m,z_m\n0,0\n0.002,0\n0.001,1\n0.003,0\n");
  Write("dup.csv", "x_m,z_m\n0,0\n0.001,0\n0.001,1\n0.002,0\n");
  Write("coarse.csv", "x_m,z_m\n0,0\n0.005,1\n0.010,0\n0.015,1\n0.020,0\n0.025,1\n");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"short.csv --scales-m 0.01",
       "short.csv: 4 samples are fewer than the smallest window (0.01 m at spacing 0.001 m)"},
      {"nan.csv", "nan.csv: no finite z_m among 4 samples (all empty or nan)"},
      {"back.csv", "back.csv:4: x_m 0.001 decreases after 0.002 (line 3); x must be strictly "
                   "monotonic"},
      {"dup.csv", "dup.csv:4: x_m 0.001 repeats line 3; x must be strictly monotonic"},
      {"coarse.csv --scales-m 0.01,0.02",
       "coarse.csv: scale 0.01 m is 2 sample(s) at the profile's spacing 0.005 m; each scale "
       "needs >= 3 samples (--scales-m)"}};
  const std::string folder = dir_.string() + "/";
  for (const auto& [args, line] : cases) {
    const std::string quoted = "'" + folder + args.substr(0, args.find(' ')) + "'" +
                               args.substr(std::min(args.find(' '), args.size()));
    for (const std::string in_process : {"", "1"}) {
      const VerbResult r = RunMain("analyze " + quoted, dir_, in_process);
      ExpectOneLine(r);
      EXPECT_EQ(r.err, "roughscan: error: " + folder + line + "\n") << args;
    }
    const VerbResult lean = test::RunRoughscan(quoted, dir_, ROUGHSCAN_ANALYZE_EXE);
    ExpectOneLine(lean);
    EXPECT_EQ(lean.err, "roughscan-analyze: error: " + folder + line + "\n") << args;
  }
}

TEST_F(CliTest, SetTrimsBlanksAndNamesTheKeyAndTheClosestChoice) {
  // Blanks around key and value are not part of them: the key is found, the value checked.
  const VerbResult trimmed = Run("run scenarios/quickstart.yaml --set ' sensor.camera.focal_px = -4 '");
  ExpectOneLine(trimmed);
  EXPECT_NE(trimmed.err.find(": key 'sensor.camera.focal_px' must be > 0"), std::string::npos)
      << trimmed.err;
  const VerbResult unknown = Run("run scenarios/quickstart.yaml --set 'focal_px = 400'");
  ExpectOneLine(unknown);
  EXPECT_NE(unknown.err.find("unknown key 'focal_px' (allowed here: name, "), std::string::npos)
      << unknown.err;
  const VerbResult choice = Run("run scenarios/quickstart.yaml --set terrain.base.type=gravle");
  ExpectOneLine(choice);
  EXPECT_TRUE(choice.err.ends_with("got 'gravle'; did you mean 'gravel'?\n")) << choice.err;
}

TEST_F(CliTest, AMissingRelativeScenarioShowsTheAbsolutePathAndTheWorkingDirectory) {
  const std::filesystem::path cwd = std::filesystem::current_path();
  const VerbResult r = Run("run no_such_folder/x.yaml");
  ExpectOneLine(r);
  EXPECT_EQ(r.err, "roughscan: error: no_such_folder/x.yaml: cannot open the scenario file "
                   "(looked for " + (cwd / "no_such_folder/x.yaml").string() +
                       "; working directory " + cwd.string() + ")\n");
}

// Mistakes of the session-12 audit of issue 20 that were wrong before (exit 0 in silence, a
// second line from libpng, a file blamed for a flag's value, a write outside --out): each is
// one line naming what and where, exit 2, and nothing written.
TEST_F(CliTest, AuditedMistakesAreOneLineAndWriteNothing) {
  const std::filesystem::path quickstart =
      std::filesystem::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "quickstart.yaml";
  const std::string q = "'" + quickstart.string() + "'";
  const std::string out = " --out '" + (dir_ / "out").string() + "' --no-figures --quiet";
  const std::filesystem::path empty = Write("empty.yaml", "# a comment only\n");
  const std::filesystem::path two = Write("two.yaml", "name: a\nframes: 2\n---\nname: b\n");
  const std::filesystem::path dup = Write("dup.yaml", "name: d\nframes: 3\nframes: 4\n");
  const std::filesystem::path escape = Write("escape.yaml", "name: ../../escaped\nframes: 2\n");
  const std::filesystem::path cache = Write("cache_file", "not a folder\n");
  const std::filesystem::path png =
      Write("corrupt.png", std::string("\x89PNG\r\n\x1a\nxxxxxxxx", 16));
  std::filesystem::create_directories(dir_ / "folder.png");
  struct Case {
    std::string args;
    std::string line;  // the whole stderr after "roughscan: error: "
  };
  const std::vector<Case> cases = {
      {"run '" + empty.string() + "' --frames 2" + out,
       empty.string() + ": the scenario file is empty (a scenario is a map of keys, e.g. 'name: "
                        "demo'; scenarios/quickstart.yaml is a start)"},
      {"run '" + two.string() + "'" + out,
       two.string() + ":4: a scenario file holds one YAML document; a second one starts here "
                      "(after a '---' line): merge them or remove it"},
      {"run '" + dup.string() + "' --frames 3" + out,
       dup.string() + ":3:1: key 'frames' appears twice in the same map"},
      {"run '" + escape.string() + "' --no-figures --quiet",
       escape.string() + ":1:7: key 'name' must be a plain name without '/', '\\' or line "
                         "breaks, not '.' or '..' (it names the output folder out/<name>), got "
                         "'../../escaped'"},
      {"run " + q + " --terrain-cache '" + cache.string() + "' --frames 2" + out,
       "--terrain-cache " + cache.string() + ": is a file, not a folder of built terrains"},
      {"run " + q + " --backend replay: --frames 2" + out,
       "--backend replay:: key 'backend' must be one of {sim,hw,replay:*}, got 'replay:'"},
      {"stripe '" + png.string() + "'",
       png.string() + ": cannot decode image (a corrupt or truncated PNG: Read Error)"},
      {"stripe '" + (dir_ / "folder.png").string() + "'",
       (dir_ / "folder.png").string() + ": is a folder, not an image file"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const VerbResult r = Run(c.args);
    ExpectOneLine(r);
    EXPECT_EQ(r.err, "roughscan: error: " + c.line + "\n");
  }
  // Nothing was written: not the output folder, not the escaped name's folder (relative to
  // the working directory).
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::current_path() / "out/../../escaped"));
}

TEST_F(CliTest, ABadTemplatesFileGivenBySetIsNamedNotTheScenario) {
  // Not YAML at all, and YAML broken on line 5: either way the error names the database
  // given by --set, on one line, and not a line of the scenario file.
  const std::filesystem::path scenario =
      std::filesystem::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "dirt_path_crossing.yaml";
  for (const std::string& text :
       {std::string("format: [unclosed\n  x: 1\n"),
        std::string("%YAML:1.0\n---\nformat: \"roughscan-surface-templates\"\nversion: 2\n"
                    "scales_m: [0.01\n")}) {
    const std::filesystem::path db = Write("db.yaml", text);
    const VerbResult r = Run("run '" + scenario.string() + "' --set classification.templates='" +
                             db.string() + "' --frames 1 --no-figures --quiet --out '" +
                             (dir_ / "out").string() + "'");
    ExpectOneLine(r);
    EXPECT_NE(r.err.find(": " + db.string() + ": not a readable YAML template database"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("dirt_path_crossing.yaml:"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
  }
}

TEST_F(CliTest, ANavigationRunRefusesARecordingThatWasNotDriven) {
  // A recording without odometry and commands (here: quickstart's) cannot be steered: the
  // run says so on one line before writing anything.
  const std::string rec = (dir_ / "rec").string();
  ASSERT_EQ(Run("record scenarios/quickstart.yaml --backend sim --frames 2 --set "
                "terrain.size_m=[1.0,0.6] --out '" + rec + "'")
                .code,
            0);
  const VerbResult r = Run("run scenarios/follow_dirt_path.yaml --backend replay:" + rec +
                           " --out '" + (dir_ / "out").string() + "'");
  ExpectOneLine(r);
  EXPECT_EQ(r.err, "roughscan: error: navigation.enabled is true but backend 'replay:" + rec +
                       "' cannot drive the robot (the recording has no odometry and commands: "
                       "it was not recorded from a navigation run); record it with "
                       "navigation.enabled, or run it with --backend sim or hw\n");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
}

}  // namespace
}  // namespace roughscan::app
