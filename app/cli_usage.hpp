// The command line's usage errors as one line each (docs/design.md §7): what, where (the
// argument's position and the verb it was given to) and the closest name (did you mean,
// app/did_you_mean.hpp), with none of CLI11's own wording. Shared by `roughscan`
// (app/verbs.cpp) and the lean `roughscan-analyze` (app/analyze_main.cpp); CLI11 only, so
// the lean executable links nothing heavier for it.
#pragma once

#include <string>

namespace CLI {
class App;
class ParseError;
}  // namespace CLI

namespace roughscan::app {

// How a command line names itself in the error lines.
struct CommandLineName {
  std::string program = "roughscan";  // the executable's name, first word of every command
  // A verb the executable runs without its name being typed (roughscan-analyze is
  // `analyze`): left out of the command paths. Null for none.
  const CLI::App* implied_verb = nullptr;
};

// `message` on one line: line breaks in a quoted value become \n, \r; one that ends the
// message, or a library's message quoted in parentheses, is dropped.
std::string OneLine(const char* message);

// Walks the verbs typed on the command line (`templates build ...`): a word where a verb
// that needs a sub-verb expects one, and is none of its sub-verbs, gives the line naming it
// and the closest sub-verb ("" when the verbs are all known). CLI11 would only say that a
// subcommand is required. `argc`/`argv` are the words as the user typed them.
std::string UnknownVerbMessage(const CLI::App& root, int argc, char** argv,
                               const CommandLineName& name = {});

// The one line for the usage error `e` that `root.parse` threw: an unexpected or misspelt
// option named with its position, the verb and the closest option; a choice value that is
// not allowed with the closest allowed one; a verb without its sub-verb with the list of
// them; any other CLI11 error with the verb it came from. Positions count in `argv`, the
// words as the user typed them (which may differ from what was parsed).
std::string UsageMessage(const CLI::App& root, const CLI::ParseError& e, int argc, char** argv,
                         const CommandLineName& name = {});

// Parses `argc`/`argv` into `root` as roughscan's main() does: a misspelt verb or a usage error
// is one line "roughscan: error: ..." on stderr (UnknownVerbMessage, UsageMessage) and exit
// code 2, --help and --version are printed with exit code 0. Returns that exit code, or -1 when
// the command line parsed and the verb is to run. `roughscan` (app/verbs.cpp) and
// `roughscan-analyze` handed `roughscan analyze` (app/analyze_main.cpp) both call it.
int ParseCommandLine(CLI::App& root, int argc, char** argv);

}  // namespace roughscan::app
