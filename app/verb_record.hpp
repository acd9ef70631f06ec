// `roughscan record [SCENARIO.yaml] --backend sim|hw --out DIR [--frames N] [--seed N]
//  [--set KEY=VALUE]... [--format png|exr]`: captures frames from the simulator or the
// real head into a crash-safe recording (hw/recording.hpp) that `--backend replay:DIR`
// plays back through the same pipeline. A navigation scenario is recorded by running its
// navigation loop, with odometry and commands per frame (app/navigation_run.hpp), so that
// its replay drives and can be compared decision by decision.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "app/scenario.hpp"

namespace roughscan::app {

// Records up to scenario.frames frames from the scenario's backend into `out_dir`;
// returns the number written. Throws InputError / std::runtime_error like a run.
std::int64_t RecordScenario(const Scenario& scenario, const std::filesystem::path& out_dir,
                            const std::string& format);

}  // namespace roughscan::app
