#include "app/verbs.hpp"

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "core/base/config_schema.hpp"

namespace roughscan::app {

namespace {
// The message on one line (docs/design.md §7): line breaks in a quoted value become \n, \r.
std::string OneLine(const char* message) {
  std::string out;
  for (const char* c = message; *c; ++c) {
    if (*c == '\n')
      out += "\\n";
    else if (*c == '\r')
      out += "\\r";
    else
      out += *c;
  }
  return out;
}
}  // namespace

int Main(int argc, char** argv) {
  CLI::App root{"roughscan: ground roughness from a camera and a laser stripe, simulated or real"};
  root.set_version_flag("--version", std::string(ROUGHSCAN_VERSION));
  root.require_subcommand(1);
  VerbAction action;

  // One line per verb; each verb file adds its own sub-command.
  AddRunVerb(root, action);
  AddAnalyzeVerb(root, action);
  AddStripeVerb(root, action);
  AddSweepVerb(root, action);
  AddSchemaVerb(root, action);
  AddHwVerb(root, action);
  AddRecordVerb(root, action);
  AddCalibrateVerb(root, action);
  AddTemplatesVerb(root, action);
  AddRenderVerb(root, action);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);  // --help, --version
    // Bad usage: one line (CLI11's own print adds a second "Run with --help" line).
    std::fprintf(stderr, "roughscan: error: %s (see --help)\n", OneLine(e.what()).c_str());
    return 2;
  }
  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "roughscan: error: %s\n", OneLine(e.what()).c_str());
    return 2;
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "roughscan: error: %s\n", OneLine(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roughscan: failed: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace roughscan::app
