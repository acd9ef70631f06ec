// roughscan-analyze: `roughscan analyze` as a small executable that links only core/measure
// (no simulator, image codecs or ray tracer), so a long profile is not charged the main
// executable's start-up of ~270 shared libraries. Same options, output and exit codes:
//   roughscan-analyze [--scales-m ...] [--detrend ...] [--format json|csv] PROFILE...
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/verbs.hpp"
#include "core/base/config_schema.hpp"

namespace {

// The message on one line (a newline would split the error in two).
std::string OneLine(const char* message) {
  std::string s(message);
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace roughscan::app;
  CLI::App root{"roughscan-analyze: multiscale detrended roughness of profile CSVs"};
  root.require_subcommand(1);
  VerbAction action;
  AddAnalyzeVerb(root, action);
  // The verb's own options, without typing the verb: argv gains "analyze" after the name.
  std::vector<const char*> args{argv[0], "analyze"};
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  try {
    root.parse(static_cast<int>(args.size()), const_cast<char**>(args.data()));
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);  // --help
    std::fprintf(stderr, "roughscan-analyze: error: %s (see --help)\n", OneLine(e.what()).c_str());
    return 2;
  }
  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "roughscan-analyze: error: %s\n", OneLine(e.what()).c_str());
    return 2;
  } catch (const roughscan::core::ConfigError& e) {
    std::fprintf(stderr, "roughscan-analyze: error: %s\n", OneLine(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roughscan-analyze: failed: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}
