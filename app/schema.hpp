// The scenario schema as documentation: every key of Scenario::VisitFields with its type,
// unit, default, allowed range and meaning, rendered as markdown. `roughscan schema`
// prints it; docs/scenarios.md is this text (a test keeps the two equal).
#pragma once

#include <string>

namespace roughscan::app {

// The full markdown page (title, how to regenerate, one table per section).
std::string ScenarioSchemaMarkdown();

}  // namespace roughscan::app
