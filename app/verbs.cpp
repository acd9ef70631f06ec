#include "app/verbs.hpp"

#include "app/fault_guard.hpp"

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "app/cli_usage.hpp"
#include "app/dispatch.hpp"
#include "core/base/config_schema.hpp"

namespace roughscan::app {

int Main(int argc, char** argv) {
  CLI::App root{kRoughscanDescription};  // app/dispatch.hpp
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

  // Every usage error is one line, "roughscan: error: " and what, where (the argument's
  // position and the verb) and the closest name; exit code 2.
  if (const int code = ParseCommandLine(root, argc, argv); code >= 0) return code;
  IgnoreFileSizeSignal();
  try {
    return action ? action() : 2;
  } catch (const EarlyEndExit& e) {
    return e.code;  // the verb wrote its partial outputs and said so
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
