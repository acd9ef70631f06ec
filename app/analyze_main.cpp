// roughscan-analyze: `roughscan analyze` as a small executable that links only what the verb
// needs (the profile numerics of core/measure, CLI11 and the usage lines of
// app/cli_usage.hpp; no OpenCV, simulator, image codecs or ray tracer), without typing the
// verb. Same options, output, error lines and exit codes:
//   roughscan-analyze [--scales-m ...] [--detrend ...] [--format json|csv] PROFILE...
// (`roughscan analyze ...` itself runs the same code in the `roughscan` dispatcher,
// app/dispatch.hpp.)
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cli_usage.hpp"
#include "app/dispatch.hpp"

int main(int argc, char** argv) {
  using namespace roughscan::app;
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
  return RunVerbAction(action, "roughscan-analyze");
}
