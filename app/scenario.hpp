// A scenario: everything one run needs, as validated value structs (docs/design.md §3, §7).
// The keys are listed once, in VisitFields; the YAML loader, `--set`, the generated schema
// (docs/scenarios.md, `roughscan schema`) and the report's config dump all walk that list.
//
// Adding a section (e.g. for a new issue) is one member and one line:
//   core::ClassificationConfig classification;                       // member
//   v.Section("classification", classification, "surface classes"); // in VisitFields
// A section struct follows core/config_schema.hpp: defaults in the class, a VisitFields,
// and optionally `void Validate() const` throwing core::ConfigError with the dotted key;
// the loader calls it and adds the file, line and column.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "app/check_config.hpp"
#include "app/experiment_config.hpp"
#include "core/base/config_schema.hpp"
#include "core/classify/classification_config.hpp"
#include "core/measure/processing_config.hpp"
#include "core/navigation/navigation_config.hpp"
#include "hw/config.hpp"
#include "sim/config.hpp"
#include "sim/simulator.hpp"

namespace roughscan::app {

// Where each key of a loaded scenario came from, for messages that name file:line:column.
struct ScenarioSource {
  struct Location {
    std::string origin;  // "path/to/file.yaml" or "--set KEY=VALUE"
    int line = 0;        // 1-based; 0 when the origin is not a file
    int column = 0;      // 1-based
  };
  std::filesystem::path file;       // the scenario file as given (empty: built in code)
  std::filesystem::path directory;  // absolute folder of `file`; relative paths resolve here
  std::map<std::string, Location> locations;  // dotted key -> where its value was written

  // "file:line:column" (or "--set K=V", or the file alone) for `dotted_key`, falling back
  // to the nearest enclosing key that has a location.
  std::string Where(const std::string& dotted_key) const;
};

struct Scenario {
  std::string name{"unnamed"};
  std::uint64_t seed{1};
  std::int64_t frames{100};
  std::string backend{"sim"};  // sim | hw | replay:DIR (DIR made absolute by the loader)
  sim::TerrainConfig terrain;
  sim::SensorConfig sensor;
  sim::LightingConfig lighting;
  sim::PlatformConfig platform;
  core::ProcessingConfig processing;
  core::ClassificationConfig classification;  // surface classes (issue 5)
  ExperimentConfig experiment;                // the paper's figures (issue 5)
  core::NavigationConfig navigation;          // paper §4 loop (issue 6)
  hw::HardwareConfig hardware;                // the real head (backend: hw)
  std::vector<CheckConfig> checks;  // acceptance criteria (issue 20, app/check_config.hpp)

  // Not a key: filled by the loader.
  ScenarioSource source;

  template <class V>
  void VisitFields(V& v) {
    v.Field("name", name,
            {.doc = "name of the scenario, copied into the report; the default output folder is "
                    "out/<name>, so a plain name (no /, not . or ..)"});
    v.Field("seed", seed,
            {.doc = "seed of every random stream (terrain, noise, jitter); --seed overrides"});
    v.Field("frames", frames,
            {.doc = "frames to capture and process; --frames overrides",
             .unit = "frames",
             .min = 1,
             .max = 10000000});
    v.Field("backend", backend,
            {.doc = "where frames come from: the simulator, the real head, or a recording "
                    "(replay:DIR, relative to the scenario file); --backend overrides",
             .choices = "sim|hw|replay:*"});
    v.Section("terrain", terrain, "the simulated ground (sim backend)");
    v.Section("sensor", sensor, "camera, laser and their geometry");
    v.Section("lighting", lighting, "sun and sky (sim backend)");
    v.Section("platform", platform, "the robot's motion (sim backend)");
    v.Section("processing", processing, "how the measuring core turns frames into roughness");
    v.Section("classification", classification, "surface classes from template signatures");
    v.Section("experiment", experiment, "the paper's experiments: survey, edges, stages");
    v.Section("navigation", navigation,
              "survey, segmentation, traversability map and navigator (paper §4)");
    v.Section("hardware", hardware,
              "camera, pan/tilt unit and laser switch of the real head (hw backend)");
    v.List("checks", checks,
           "acceptance criteria: report.json metrics against thresholds, PASS/FAIL after the "
           "run (--check exits 1 when one fails)");
  }

  // Rules across sections that no single range can state; throws core::ConfigError.
  void Validate() const;

  // The simulator's part of the scenario.
  sim::SimConfig ToSimConfig() const;
};

}  // namespace roughscan::app
