// The `roughscan` verbs. Each verb lives in its own app/verb_*.cpp and registers itself
// through one Add*Verb function listed in verbs.cpp. A verb's action returns the exit code
// (docs/design.md §7): 0 success, 2 bad usage or bad input, 1 runtime failure. Bad input is
// thrown as InputError with one line naming what and where; main() prints it and exits 2.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace CLI {
class App;
}

namespace roughscan::app {

// Bad input from the user: a scenario value, a missing file, a corrupt image. The message
// is one line naming the file (and line, column, key where known) and the fault.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input that is a file that cannot be opened (missing, unreadable): the same one line,
// told apart so that callers can map it (the Python module raises FileNotFoundError).
class MissingFileError : public InputError {
 public:
  using InputError::InputError;
};

// Set by a verb's callback; main() runs it after parsing.
using VerbAction = std::function<int()>;

// Each registers a sub-command on `root` whose callback stores its action in `action`.
void AddRunVerb(CLI::App& root, VerbAction& action);
void AddAnalyzeVerb(CLI::App& root, VerbAction& action);
void AddStripeVerb(CLI::App& root, VerbAction& action);
void AddSweepVerb(CLI::App& root, VerbAction& action);
void AddSchemaVerb(CLI::App& root, VerbAction& action);
void AddHwVerb(CLI::App& root, VerbAction& action);
void AddRecordVerb(CLI::App& root, VerbAction& action);
void AddCalibrateVerb(CLI::App& root, VerbAction& action);
void AddTemplatesVerb(CLI::App& root, VerbAction& action);
void AddRenderVerb(CLI::App& root, VerbAction& action);

// Parses argv and runs the chosen verb; returns the process exit code.
int Main(int argc, char** argv);

}  // namespace roughscan::app
