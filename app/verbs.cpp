#include "app/verbs.hpp"

#include "app/fault_guard.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/did_you_mean.hpp"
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
// The names of `app`'s sub-commands (verbs), in the order they were added.
std::vector<std::string> VerbNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  return names;
}

// Every long option name (with its dashes) of `app` and of its parents' non-positional
// options, e.g. "--frames".
std::vector<std::string> OptionNames(const CLI::App* app) {
  std::vector<std::string> names;
  for (; app != nullptr; app = app->get_parent())
    for (const CLI::Option* o : app->get_options())
      for (const std::string& name : o->get_lnames()) names.push_back("--" + name);
  return names;
}

// The deepest sub-command the command line selected (the root when none was).
const CLI::App* SelectedVerb(const CLI::App& root) {
  const CLI::App* app = &root;
  for (bool deeper = true; deeper;) {
    deeper = false;
    for (const CLI::App* sub : app->get_subcommands())
      if (sub->parsed()) {
        app = sub;
        deeper = true;
        break;
      }
  }
  return app;
}

// "; did you mean ..." for the first unexpected "--option" of an extras error, or "".
std::string SuggestOption(const CLI::App& root, const std::vector<std::string>& extras) {
  for (const std::string& arg : extras)
    if (arg.rfind("--", 0) == 0) {
      const std::string name = arg.substr(0, arg.find('='));
      const std::string hint = DidYouMean(name, OptionNames(SelectedVerb(root)));
      if (!hint.empty()) return "'" + name + "' is not an option here" + hint;
    }
  return "";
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

  // A first word that is not an option must be a verb: name it and the closest verb
  // (CLI11 would only say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    const std::vector<std::string> verbs = VerbNames(root);
    if (std::find(verbs.begin(), verbs.end(), argv[1]) == verbs.end()) {
      std::string list;
      for (const auto& v : verbs) list += (list.empty() ? "" : ", ") + v;
      std::fprintf(stderr, "roughscan: error: unknown verb '%s'%s (verbs: %s; see --help)\n",
                   OneLine(argv[1]).c_str(), DidYouMean(argv[1], verbs).c_str(), list.c_str());
      return 2;
    }
  }
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);  // --help, --version
    // Bad usage: one line (CLI11's own print adds a second "Run with --help" line); an
    // unknown option gets the closest one of its verb.
    std::string hint;
    if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr)
      hint = SuggestOption(root, SelectedVerb(root)->remaining(true));
    std::fprintf(stderr, "roughscan: error: %s%s%s (see --help)\n", OneLine(e.what()).c_str(),
                 hint.empty() ? "" : "; ", hint.c_str());
    return 2;
  }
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
