// `roughscan schema`: prints every scenario key with type, unit, default, range and
// meaning as markdown (the text of docs/scenarios.md).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "app/schema.hpp"
#include "app/verbs.hpp"

namespace roughscan::app {

void AddSchemaVerb(CLI::App& root, VerbAction& action) {
  CLI::App* schema =
      root.add_subcommand("schema", "Print the scenario schema (docs/scenarios.md) as markdown");
  schema->callback([&action] {
    action = [] {
      const std::string text = ScenarioSchemaMarkdown();
      std::fwrite(text.data(), 1, text.size(), stdout);
      return 0;
    };
  });
}

}  // namespace roughscan::app
