// The command line's own errors: a misspelt verb or option gets one line with the closest
// name and exit code 2 (app/cli_usage.hpp), from the edit distance of app/did_you_mean.hpp;
// the same lines from `roughscan` and the lean `roughscan-analyze`. The `roughscan`
// dispatcher (app/dispatch.hpp) hands every verb but `analyze` to roughscan-full unchanged.
#include "app/did_you_mean.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

namespace fs = std::filesystem;

// What one run of an executable started with RunExactly gave.
struct ExactRun {
  pid_t pid = -1;   // the process started
  int status = -1;  // its wait status (exit code or signal)
  std::string out;
  std::string err;
};

// `exe` started with exactly `argv` (argv[0] included) and the environment `env`, in `cwd`,
// with the bytes `in` as standard input and SIGPIPE ignored (an inherited disposition);
// stdout and stderr go to files in `scratch`.
ExactRun RunExactly(const fs::path& exe, const std::vector<std::string>& argv,
                    const std::vector<std::string>& env, const std::string& in, const fs::path& cwd,
                    const fs::path& scratch) {
  const fs::path in_file = scratch / "exact_stdin", out_file = scratch / "exact_stdout",
                 err_file = scratch / "exact_stderr";
  std::ofstream(in_file, std::ios::binary) << in;
  // Everything the child needs is made before fork: it only calls system functions.
  std::vector<char*> args, vars;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  for (const std::string& v : env) vars.push_back(const_cast<char*>(v.c_str()));
  args.push_back(nullptr);
  vars.push_back(nullptr);
  ExactRun r;
  r.pid = ::fork();
  if (r.pid == 0) {
    const int fd_in = ::open(in_file.c_str(), O_RDONLY);
    const int fd_out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fd_err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd_in < 0 || fd_out < 0 || fd_err < 0 || ::dup2(fd_in, 0) < 0 || ::dup2(fd_out, 1) < 0 ||
        ::dup2(fd_err, 2) < 0 || ::chdir(cwd.c_str()) != 0)
      ::_exit(126);
    ::signal(SIGPIPE, SIG_IGN);
    ::execve(exe.c_str(), args.data(), vars.data());
    ::_exit(127);
  }
  ::waitpid(r.pid, &r.status, 0);
  r.out = test::ReadAll(out_file);
  r.err = test::ReadAll(err_file);
  return r;
}

// A copy of the executable `from` at `to` (folders made).
fs::path CopyExecutable(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  return to;
}

// The process's own environment, in order.
std::vector<std::string> ThisEnvironment() {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) env.emplace_back(*e);
  return env;
}

// `text` without its first line (the stand-in's pid).
std::string AfterFirstLine(const std::string& text) {
  return text.substr(std::min(text.size(), text.find('\n') + 1));
}

TEST_F(CliTest, DispatcherHandsEveryOtherVerbToTheFullProgramUnchanged) {
  // `roughscan` with a stand-in roughscan-full beside it that prints what it was started with
  // (tests/app/dispatch_stand_in.cpp): through the dispatcher it sees what it sees started
  // directly (argv with argv[0], working directory, environment in order, an ignored signal,
  // standard input's bytes), in the same process (the pid fork gave: exec, not a child), with
  // the same stdout, stderr, exit code and signal.
  const fs::path roughscan = CopyExecutable(ROUGHSCAN_EXE, dir_ / "bin" / "roughscan");
  const fs::path full = CopyExecutable(DISPATCH_STAND_IN_EXE, dir_ / "bin" / "roughscan-full");
  fs::create_directories(dir_ / "work");
  const fs::path work = fs::canonical(dir_ / "work");
  const std::vector<std::string> env{"B=2", "A=one two", "ROUGHSCAN_X=", "PATH=/usr/bin:/bin"};
  const std::string in("x_m,z_m\n0,1\n\0 \xff end", 20);
  const std::vector<std::vector<std::string>> argvs{
      {"roughscan", "run", "", "a b\tc", "--set=k=\xc3\xa9"},
      {"my-name", "--help"},
      {"roughscan"},
      {"roughscan", "analyse"},
      {"roughscan", "exit", "7"},
      {"roughscan", "signal"},
      {"roughscan", "--version"}};
  for (const std::vector<std::string>& argv : argvs) {
    const ExactRun direct = RunExactly(full, argv, env, in, work, dir_);
    const ExactRun dispatched = RunExactly(roughscan, argv, env, in, work, dir_);
    EXPECT_EQ(direct.out.rfind("pid " + std::to_string(direct.pid) + "\n", 0), 0u) << direct.out;
    EXPECT_EQ(dispatched.out.rfind("pid " + std::to_string(dispatched.pid) + "\n", 0), 0u)
        << dispatched.out;
    EXPECT_EQ(AfterFirstLine(dispatched.out), AfterFirstLine(direct.out)) << argv[1 % argv.size()];
    EXPECT_EQ(dispatched.err, direct.err);
    EXPECT_EQ(dispatched.status, direct.status) << argv[1 % argv.size()];
  }
  // What the stand-in saw is what it was given, exit code and signal included.
  const ExactRun seven = RunExactly(roughscan, {"my-name", "exit", "7"}, env, in, work, dir_);
  ASSERT_TRUE(WIFEXITED(seven.status));
  EXPECT_EQ(WEXITSTATUS(seven.status), 7);
  EXPECT_EQ(AfterFirstLine(seven.out),
            "argc 3\nargv[0] [my-name]\nargv[1] [exit]\nargv[2] [7]\ncwd [" + work.string() +
                "]\nenv [B=2]\nenv [A=one two]\nenv [ROUGHSCAN_X=]\nenv [PATH=/usr/bin:/bin]\n"
                "SIGPIPE ignored 1, SIGXFSZ ignored 0\nstdin [" +
                in + "]\n");
  EXPECT_EQ(seven.err, "stand-in: error: the stand-in's one line\n");
  const ExactRun killed = RunExactly(roughscan, {"roughscan", "signal"}, env, "", work, dir_);
  ASSERT_TRUE(WIFSIGNALED(killed.status)) << killed.status;
  EXPECT_EQ(WTERMSIG(killed.status), SIGTERM);
  // `analyze` stays in the dispatcher: the verb's own line, not the stand-in.
  const ExactRun analyze =
      RunExactly(roughscan, {"roughscan", "analyze", "no_such.csv"}, env, "", work, dir_);
  ASSERT_TRUE(WIFEXITED(analyze.status));
  EXPECT_EQ(WEXITSTATUS(analyze.status), 2);
  EXPECT_EQ(analyze.out, "");
  EXPECT_EQ(analyze.err, "roughscan: error: no_such.csv: cannot open profile file\n");
}

TEST_F(CliTest, DispatcherFindsTheFullProgramInTheInstallLayoutOrNamesWhereItLooked) {
  // PREFIX/bin/roughscan alone: one line naming both places and exit 2, nothing on stdout.
  const fs::path prefix = dir_ / "prefix";
  const fs::path roughscan = CopyExecutable(ROUGHSCAN_EXE, prefix / "bin" / "roughscan");
  const fs::path real = fs::canonical(prefix);
  const std::vector<std::string> env{"PATH=/usr/bin:/bin"};
  const ExactRun missing = RunExactly(roughscan, {"roughscan", "--version"}, env, "", dir_, dir_);
  ASSERT_TRUE(WIFEXITED(missing.status));
  EXPECT_EQ(WEXITSTATUS(missing.status), 2);
  EXPECT_EQ(missing.out, "");
  EXPECT_EQ(missing.err,
            "roughscan: error: the full program is missing: tried " +
                (real / "bin" / "roughscan-full").string() + " and " +
                (real / "libexec" / "roughscan-full").string() +
                " (build the roughscan-full target, or install with cmake --install)\n");
  // The install layout: PREFIX/libexec/roughscan-full runs.
  CopyExecutable(DISPATCH_STAND_IN_EXE, prefix / "libexec" / "roughscan-full");
  const ExactRun installed = RunExactly(roughscan, {"roughscan", "exit", "3"}, env, "", dir_, dir_);
  ASSERT_TRUE(WIFEXITED(installed.status));
  EXPECT_EQ(WEXITSTATUS(installed.status), 3);
  EXPECT_NE(installed.out.find("argv[1] [exit]\n"), std::string::npos) << installed.out;
  // Beside the dispatcher is looked at first; a file there that cannot run is named with why.
  std::ofstream(prefix / "bin" / "roughscan-full") << "not a program\n";
  fs::permissions(prefix / "bin" / "roughscan-full",
                  fs::perms::owner_read | fs::perms::owner_write);
  const ExactRun denied = RunExactly(roughscan, {"roughscan", "run"}, env, "", dir_, dir_);
  ASSERT_TRUE(WIFEXITED(denied.status));
  EXPECT_EQ(WEXITSTATUS(denied.status), 2);
  EXPECT_EQ(denied.err, "roughscan: error: cannot run the full program " +
                            (real / "bin" / "roughscan-full").string() + ": Permission denied\n");
}

TEST_F(CliTest, DispatcherGivesTheFullProgramsBytes) {
  // `roughscan` (the dispatcher: `analyze` in process, the rest exec'd) against roughscan-full
  // started directly with the same argv (argv[0] "roughscan", which the help text shows),
  // environment, working directory and standard input: every output, error line and exit
  // code, byte for byte.
  std::string csv = "x_m,z_m\n";
  for (int i = 0; i < 40; ++i)
    csv += std::to_string(0.001 * i) + "," + std::to_string(0.0003 * ((i * 7) % 11)) + "\n";
  Write("p.csv", csv);
  Write("dup.csv", "x_m,z_m\n0,0\n0.001,0\n0.001,1\n0.002,0\n");
  const std::vector<std::string> env = ThisEnvironment();
  using Args = std::vector<std::string>;
  const std::vector<std::pair<Args, std::string>> cases{
      {{"--version"}, ""},
      {{"--help"}, ""},
      {{}, ""},
      {{"analyse"}, ""},
      {{"run", "no_such.yaml"}, ""},
      {{"schema", "--help"}, ""},
      {{"templates", "buidl"}, ""},
      {{"analyze", "p.csv", "--scales-m", "0.005,0.01"}, ""},
      {{"analyze", "p.csv", "--scales-m", "0.005", "--format", "csv"}, ""},
      {{"analyze", "p.csv", "p.csv", "--scales-m", "0.004"}, ""},
      {{"analyze", "-", "--scales-m", "0.004"}, csv},
      {{"analyze", "p.csv", "-", "--format", "csv", "--scales-m", "0.004"}, csv},
      {{"analyze", "p.csv", "--parameters", "--scales-m", "0.005"}, ""},
      {{"analyze", "--help"}, ""},
      {{"analyze"}, ""},
      {{"analyze", "--version"}, ""},
      {{"analyze", "p.csv", "--scales", "0.1"}, ""},
      {{"analyze", "p.csv", "--detrend", "hubr"}, ""},
      {{"analyze", "p.csv", "--format", "xml"}, ""},
      {{"analyze", "no_such.csv"}, ""},
      {{"analyze", "dup.csv", "--scales-m", "0.003"}, ""},
      {{"analyze", "p.csv", "--scales-m", "0.001"}, ""},
      {{"analyze", "-"}, "x_m,z_m\n"}};
  for (const auto& [words, in] : cases) {
    Args argv{"roughscan"};
    argv.insert(argv.end(), words.begin(), words.end());
    std::string shown;
    for (const std::string& w : words) shown += w + " ";
    const ExactRun full = RunExactly(ROUGHSCAN_FULL_EXE, argv, env, in, dir_, dir_);
    const ExactRun dispatched = RunExactly(ROUGHSCAN_EXE, argv, env, in, dir_, dir_);
    ASSERT_TRUE(WIFEXITED(full.status)) << shown;
    EXPECT_EQ(dispatched.status, full.status) << shown;
    EXPECT_EQ(dispatched.out, full.out) << shown;
    EXPECT_EQ(dispatched.err, full.err) << shown;
    // Either a result and no error, or one error line.
    if (WEXITSTATUS(full.status) == 0) {
      EXPECT_NE(full.out, "") << shown;
      EXPECT_EQ(full.err, "") << shown;
    } else {
      EXPECT_EQ(full.err.find('\n'), full.err.size() - 1) << shown << ": " << full.err;
    }
  }
}

TEST_F(CliTest, AnalyzeBadInputIsOneLineAndExitTwoFromEveryExecutable) {
  // The bad profiles, from `roughscan analyze` (the dispatcher and roughscan-full) and
  // from roughscan-analyze: exit 2, one line naming the file and the line or the scale.
  Write("short.csv", "x_m,z_m\n0,0\n0.001,1\n0.002,0\n0.003,1\n");
  Write("nan.csv", "x_m,z_m\n0,nan\n0.001,\n0.002,NaN\n0.003,nan\n");
  Write("back.csv", "x_m,z_m\n0,0\n0.002,0\n0.001,1\n0.003,0\n");
  Write("dup.csv", "x_m,z_m\n0,0\n0.001,0\n0.001,1\n0.002,0\n");
  Write("coarse.csv", "x_m,z_m\n0,0\n0.005,1\n0.010,0\n0.015,1\n0.020,0\n0.025,1\n");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"short.csv --scales-m 0.01",
       "short.csv: 4 samples are fewer than the smallest window (0.01 m at spacing 0.001 m)"},
      {"nan.csv", "nan.csv: no finite z_m among 4 samples (all empty or nan)"},
      {"back.csv",
       "back.csv:4: x_m 0.001 decreases after 0.002 (line 3); x must be strictly "
       "monotonic"},
      {"dup.csv", "dup.csv:4: x_m 0.001 repeats line 3; x must be strictly monotonic"},
      {"coarse.csv --scales-m 0.01,0.02",
       "coarse.csv: scale 0.01 m is 2 sample(s) at the profile's spacing 0.005 m; each scale "
       "needs >= 3 samples (--scales-m)"}};
  const std::string folder = dir_.string() + "/";
  for (const auto& [args, line] : cases) {
    const std::string quoted = "'" + folder + args.substr(0, args.find(' ')) + "'" +
                               args.substr(std::min(args.find(' '), args.size()));
    for (const std::string exe : {ROUGHSCAN_EXE, ROUGHSCAN_FULL_EXE}) {
      const VerbResult r = test::RunRoughscan("analyze " + quoted, dir_, exe);
      ExpectOneLine(r);
      EXPECT_EQ(r.err, "roughscan: error: " + folder + line + "\n") << exe << " " << args;
    }
    const VerbResult lean = test::RunRoughscan(quoted, dir_, ROUGHSCAN_ANALYZE_EXE);
    ExpectOneLine(lean);
    EXPECT_EQ(lean.err, "roughscan-analyze: error: " + folder + line + "\n") << args;
  }
}

TEST_F(CliTest, SetTrimsBlanksAndNamesTheKeyAndTheClosestChoice) {
  // Blanks around key and value are not part of them: the key is found, the value checked.
  const VerbResult trimmed =
      Run("run scenarios/quickstart.yaml --set ' sensor.camera.focal_px = -4 '");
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
      // CLI11's range check in the loader's words, for a word and for a number.
      {"run " + q + " --threads x" + out,
       "'roughscan run': --threads: must be a number from 1 to 1024, got 'x' (see roughscan run "
       "--help)"},
      {"run " + q + " --threads 0" + out,
       "'roughscan run': --threads: must be a number from 1 to 1024, got '0' (see roughscan run "
       "--help)"},
      {"analyze '" + (dir_ / "folder.png").string() + "'",
       (dir_ / "folder.png").string() + ": is a folder, not a profile file (a CSV of x,z columns)"},
      {"record " + q + " --backend sim --frames 1 --out '" + cache.string() + "'",
       "--out " + cache.string() + ": is a file, not a folder for a recording"},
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
