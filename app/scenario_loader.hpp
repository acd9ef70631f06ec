// Loads a scenario YAML file into a validated app::Scenario, walking Scenario::VisitFields.
// Every fault throws app::InputError with one line that names where and what:
//   scenarios/q.yaml:12:15: key 'sensor.camera.focal_px' must be > 0, got -450
//   scenarios/q.yaml:3:5: unknown key 'sensor.camera.focal' (allowed here: width_px,
//     height_px, focal_px, fps); did you mean 'focal_px'?
//   --set frames=abc: key 'frames' must be an integer, got 'abc'
// Overrides (`--set KEY=VALUE`, `--seed N`, ...) are applied to the parsed document before
// it is read, so they pass exactly the same checks as the file. Relative paths (keys whose
// FieldSpec has is_path, and replay:DIR) resolve against the scenario file's folder; those
// given on the command line resolve against the working directory.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "app/scenario.hpp"

namespace roughscan::app {

// One override of a dotted key ("lighting.sun.irradiance_w_m2") with a YAML value text
// ("800", "[0.01, 0.02]", "replay:rec"). `origin` names it in messages ("--set K=V").
struct ScenarioOverride {
  std::string key;
  std::string value;
  std::string origin;
  bool literal = false;  // the value is a string as written, not YAML (--backend)
};

// Parses the text of `--set KEY=VALUE`; throws InputError when there is no '=' or no key.
ScenarioOverride ParseSetArgument(const std::string& text);

// The overrides a scenario verb (run, render, record) takes from its command line, in the
// order they apply: each `--set KEY=VALUE` as given, then `--seed N`, `--frames N` and
// `--backend B` (an empty one is not given). Each names its flag in messages
// ("--seed x: key 'seed' must be ..."); throws InputError for a --set without '='.
std::vector<ScenarioOverride> CommandLineOverrides(const std::vector<std::string>& sets,
                                                   const std::string& seed,
                                                   const std::string& frames,
                                                   const std::string& backend = {});

// Reads `file`, applies `overrides` in order, validates; throws InputError.
Scenario LoadScenario(const std::filesystem::path& file,
                      const std::vector<ScenarioOverride>& overrides = {});

// Same from text; `file` names the text in messages and anchors relative paths.
Scenario LoadScenarioFromText(const std::string& text, const std::filesystem::path& file,
                              const std::vector<ScenarioOverride>& overrides = {});

// Checks one override against the schema alone (applied to the default scenario), e.g.
// every value of a sweep axis before the sweep starts; throws InputError naming `origin`.
void CheckOverride(const ScenarioOverride& override_value);

}  // namespace roughscan::app
