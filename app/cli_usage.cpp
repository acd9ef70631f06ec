#include "app/cli_usage.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/did_you_mean.hpp"

namespace roughscan::app {

std::string OneLine(const char* message) {
  std::string out;
  for (const char* c = message; *c; ++c) {
    if ((*c == '\n' || *c == '\r') && (c[1] == '\0' || c[1] == ')'))
      continue;
    else if (*c == '\n')
      out += "\\n";
    else if (*c == '\r')
      out += "\\r";
    else
      out += *c;
  }
  return out;
}

namespace {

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

// "roughscan VERB SUB": the command a (sub-)verb is typed as, e.g. "roughscan templates
// build"; the implied verb is not typed ("roughscan-analyze").
std::string CommandPath(const CLI::App* app, const CommandLineName& name) {
  std::string path;
  for (; app != nullptr && app->get_parent() != nullptr; app = app->get_parent())
    if (app != name.implied_verb) path = " " + app->get_name() + path;
  return name.program + path;
}

// An argument that names an option ("--frames", "--frames=3", "-j"), not a value such as -0.5.
bool LooksLikeOption(const std::string& arg) {
  if (arg.size() < 2 || arg[0] != '-') return false;
  const char c = arg[1] == '-' ? (arg.size() > 2 ? arg[2] : '\0') : arg[1];
  return !(c >= '0' && c <= '9') && c != '.';
}

// The 1-based position on the command line of the first argument equal to `arg` or (an
// option given as NAME=VALUE) starting with `arg` and '=', or 0 when none is.
int ArgumentPosition(int argc, char** argv, const std::string& arg) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == arg || a.rfind(arg + "=", 0) == 0) return i;
  }
  return 0;
}

// "argument N 'X'" (or "'X'" when its position is unknown).
std::string Where(int argc, char** argv, const std::string& arg) {
  const int at = ArgumentPosition(argc, argv, arg);
  return (at > 0 ? "argument " + std::to_string(at) + " " : std::string()) + "'" +
         OneLine(arg.c_str()) + "'";
}

// The one line for arguments the selected verb did not expect: the first one that looks
// like an option (the value after a misspelt option is an extra too, and is not the
// mistake), named with its position, the verb and the verb's closest option; else the first
// unexpected word.
std::string ExtrasMessage(const CLI::App& root, const std::vector<std::string>& extras, int argc,
                          char** argv, const CommandLineName& name) {
  const CLI::App* verb = SelectedVerb(root);
  const std::string command = CommandPath(verb, name);
  for (const std::string& arg : extras)
    if (LooksLikeOption(arg)) {
      const std::string option = arg.substr(0, arg.find('='));
      return Where(argc, argv, option) + " is not an option of '" + command + "'" +
             DidYouMean(option, OptionNames(verb)) + " (see " + command + " --help)";
    }
  const std::string first = extras.empty() ? std::string() : extras.front();
  return Where(argc, argv, first) + " was not expected by '" + command + "' (see " + command +
         " --help)";
}

// CLI::IsMember's message "OPTION: VALUE not in {A,B,...}" (the option name first, as
// CLI11 prefixes it) with "; did you mean 'B'?" for the closest allowed value; other
// messages unchanged.
std::string WithClosestChoice(const std::string& message) {
  const std::size_t in = message.rfind(" not in {");
  const std::size_t close = message.rfind('}');
  const std::size_t colon = message.rfind(": ", in);
  if (in == std::string::npos || close == std::string::npos || close < in ||
      colon == std::string::npos)
    return message;
  const std::string value = message.substr(colon + 2, in - colon - 2);
  std::vector<std::string> choices;
  const std::string list = message.substr(in + 9, close - in - 9);
  for (std::size_t b = 0; b <= list.size();) {
    const std::size_t e = std::min(list.find(',', b), list.size());
    choices.push_back(list.substr(b, e - b));
    b = e + 1;
  }
  return message.substr(0, close + 1) + DidYouMean(value, choices) + message.substr(close + 1);
}

// CLI11's range check, "--threads: Value x not in range 1 to 1024", in the loader's words:
// "--threads: must be a number from 1 to 1024, got 'x'" (the same for a number out of range).
std::string WithRangeWording(const std::string& message) {
  const std::size_t value = message.find("Value ");
  const std::size_t range = message.find(" not in range ", value);
  if (value == std::string::npos || range == std::string::npos) return message;
  const std::string got = message.substr(value + 6, range - value - 6);
  const std::string bounds = message.substr(range + 14);
  const std::size_t to = bounds.find(" to ");
  if (to == std::string::npos) return message;
  return message.substr(0, value) + "must be a number from " + bounds.substr(0, to) + " to " +
         bounds.substr(to + 4) + ", got '" + got + "'";
}

}  // namespace

std::string UnknownVerbMessage(const CLI::App& root, int argc, char** argv,
                               const CommandLineName& name) {
  const CLI::App* app = &root;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return "";
    const std::vector<std::string> verbs = VerbNames(*app);
    if (std::find(verbs.begin(), verbs.end(), word) != verbs.end()) {
      app = app->get_subcommand(word);
      continue;
    }
    if (verbs.empty() || app->get_require_subcommand_min() == 0) return "";
    std::string list;
    for (const auto& v : verbs) list += (list.empty() ? "" : ", ") + v;
    const std::string command = CommandPath(app, name);
    const std::string kind = app == &root ? "verb" : "'" + command + "' verb";
    return "argument " + std::to_string(i) + " '" + OneLine(word.c_str()) + "' is not a " + kind +
           DidYouMean(word, verbs) + " (verbs: " + list + "; see " + command + " --help)";
  }
  return "";
}

std::string UsageMessage(const CLI::App& root, const CLI::ParseError& e, int argc, char** argv,
                         const CommandLineName& name) {
  // Unexpected arguments first, also when CLI11 stopped at a missing one: a misspelt
  // `--ot` is why `--out` is missing.
  const std::vector<std::string> extras = SelectedVerb(root)->remaining(true);
  const bool misspelt_option = std::any_of(extras.begin(), extras.end(), LooksLikeOption);
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr || misspelt_option)
    return ExtrasMessage(root, extras, argc, argv, name);
  const CLI::App* verb = SelectedVerb(root);
  const std::string command = CommandPath(verb, name);
  // A verb that needs a sub-verb and got none: list them.
  const std::vector<std::string> subs = VerbNames(*verb);
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && !subs.empty() &&
      std::string(e.what()).find("subcommand") != std::string::npos) {
    std::string list;
    for (const auto& v : subs) list += (list.empty() ? "" : ", ") + v;
    return "'" + command + "' needs a verb: " + list + " (see " + command + " --help)";
  }
  const bool typed_verb = verb != &root && verb != name.implied_verb;
  return (typed_verb ? "'" + command + "': " : std::string()) +
         WithRangeWording(WithClosestChoice(OneLine(e.what()))) + " (see " + command +
         " --help)";
}

int ParseCommandLine(CLI::App& root, int argc, char** argv) {
  const std::string unknown_verb = UnknownVerbMessage(root, argc, argv);
  if (!unknown_verb.empty()) {
    std::fprintf(stderr, "roughscan: error: %s\n", unknown_verb.c_str());
    return 2;
  }
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);  // --help, --version
    std::fprintf(stderr, "roughscan: error: %s\n", UsageMessage(root, e, argc, argv).c_str());
    return 2;
  }
  return -1;
}

}  // namespace roughscan::app
