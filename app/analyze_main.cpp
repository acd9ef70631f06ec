// roughscan-analyze: `roughscan analyze` as a small executable that links only what the verb
// needs (the profile numerics of core/measure, CLI11 and the usage lines of
// app/cli_usage.hpp; no OpenCV, simulator, image codecs or ray tracer), so a long profile is
// not charged the main executable's start-up. Same options, output, error lines and exit
// codes:
//   roughscan-analyze [--scales-m ...] [--detrend ...] [--format json|csv] PROFILE...
// Exec'd by `roughscan analyze ...` (app/analyze_handoff.hpp), it is that command: the root
// command of `roughscan` with the verb typed, error lines naming `roughscan`.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/analyze_handoff.hpp"
#include "app/cli_usage.hpp"
#include "app/verbs.hpp"
#include "core/base/config_schema.hpp"

namespace {

using namespace roughscan::app;

// Runs the verb's action, its faults as one line after `program` (exit 2 bad input, 1 failure).
int RunAction(const VerbAction& action, const char* program) {
  // As roughscan's main(): a write beyond the file-size limit fails instead of killing.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, OneLine(e.what()).c_str());
    return 2;
  } catch (const roughscan::core::ConfigError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, OneLine(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: failed: %s\n", program, OneLine(e.what()).c_str());
    return 1;
  }
}

// `roughscan analyze ARGS`, handed off by the main executable: its root command (description,
// --version) with only this verb, parsed as app/verbs.cpp's Main parses it.
int RunAsRoughscanVerb(int argc, char** argv) {
  CLI::App root{kRoughscanDescription};
  root.set_version_flag("--version", std::string(ROUGHSCAN_VERSION));
  root.require_subcommand(1);
  VerbAction action;
  AddAnalyzeVerb(root, action);
  if (const int code = ParseCommandLine(root, argc, argv); code >= 0) return code;
  return RunAction(action, "roughscan");
}

}  // namespace

int main(int argc, char** argv) {
  if (std::getenv(kAnalyzeHandoffVariable)) {
    ::unsetenv(kAnalyzeHandoffVariable);
    if (argc >= 2 && std::strcmp(argv[1], "analyze") == 0) return RunAsRoughscanVerb(argc, argv);
  }
  CLI::App root{"roughscan-analyze: multiscale detrended roughness of profile CSVs"};
  root.require_subcommand(1);
  VerbAction action;
  AddAnalyzeVerb(root, action);
  // The verb's own options, without typing the verb: argv gains "analyze" after the name.
  // Error lines name the command "roughscan-analyze" and count positions in the user's argv.
  const CommandLineName name{"roughscan-analyze", root.get_subcommand("analyze")};
  std::vector<const char*> args{argv[0], "analyze"};
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  try {
    root.parse(static_cast<int>(args.size()), const_cast<char**>(args.data()));
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);  // --help
    std::fprintf(stderr, "roughscan-analyze: error: %s\n",
                 UsageMessage(root, e, argc, argv, name).c_str());
    return 2;
  }
  return RunAction(action, "roughscan-analyze");
}
