#include "app/verbs.hpp"

#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "core/config_schema.hpp"

namespace roughscan::app {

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
  AddTemplatesVerb(root, action);
  AddRenderVerb(root, action);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = root.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "roughscan: error: %s\n", e.what());
    return 2;
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "roughscan: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roughscan: failed: %s\n", e.what());
    return 1;
  }
}

}  // namespace roughscan::app
