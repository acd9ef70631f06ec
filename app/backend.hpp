// The one place where a backend is chosen (docs/design.md §2): the scenario's `backend` key (or
// --backend) picks what produces frames. The core only sees core::SensorHead and
// core::Platform; the run loop also gets the simulator when there is one, for the ground
// truth only a simulator can know.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/recorded_truth.hpp"
#include "app/scenario.hpp"
#include "core/base/calibration.hpp"
#include "core/base/sensor_head.hpp"
#include "core/measure/pipeline.hpp"
#include "sim/simulator.hpp"

namespace roughscan::app {

struct Backend {
  std::string name;                         // "sim", "hw", "replay:DIR"
  std::shared_ptr<core::SensorHead> head;   // frames, laser, pan/tilt
  core::Platform* platform = nullptr;       // motion; null when the backend cannot move
  sim::Simulator* simulator = nullptr;      // ground truth; null for hardware and replays
  std::shared_ptr<const sim::World> world;  // the simulated world (sim only)
  // A simulator recording's kept truth (replay only, when the recording has truth.jsonl);
  // add it to the loop before the truth scorer.
  std::shared_ptr<RecordedTruth> recorded_truth;
  // What reading a recording found wrong but could play past (a cut last line of
  // frames.jsonl: the recorder was interrupted); the run raises each as a warning.
  std::vector<std::string> recording_notes;
  // What truth scoring reads: the simulator, the recording's truth, or null (none).
  const sim::TruthSource* truth() const {
    if (simulator) return simulator;
    return recorded_truth.get();
  }
};

// The head's geometry: the calibration file when `sensor.calibration` is set, otherwise
// the default head (core::DefaultCalibration) for the scenario's camera and stripes.
// Throws InputError naming the scenario key when the file cannot be used.
core::Calibration CalibrationFor(const Scenario& scenario);

// Builds the backend the scenario names. Throws InputError for a backend this build does
// not provide or bad input files, std::runtime_error when building it fails.
// `terrain_cache`: a folder of built terrains shared by runs (a sweep's), or empty for
// none: the world's terrain is read from DIR/<key>.terrain when there, else built and
// written there. The key is a hash of the scenario's terrain section, the seed and this
// executable (size and time: another build may generate differently); a heightmap
// terrain is never cached (its file may change). An unreadable entry is rebuilt.
Backend MakeBackend(const Scenario& scenario, const core::Calibration& calibration,
                    const std::filesystem::path& terrain_cache = {});

// The geometry the pipeline triangulates with once the backend exists: the scenario's
// `sensor.calibration` file when it names one (re-processing a recording with a newer
// calibration), otherwise the head's own (a replay's recorded calibration, the hardware
// head's, the simulator's), so that a recording made with another head is measured with
// that head's geometry and not with the scenario's default one.
core::Calibration PipelineCalibration(const Scenario& scenario, const Backend& backend,
                                      const core::Calibration& scenario_calibration);

// Builds the run's pipeline into `slot` and returns it. A processing setting the pipeline
// cannot use is bad input (InputError) naming the key where it was written, not a failure:
// a stripe window that leaves no room beside it for the motion patch, a window that does
// not fit the image.
core::RoughnessPipeline& BuildPipeline(std::optional<core::RoughnessPipeline>& slot,
                                       const Scenario& scenario,
                                       const core::Calibration& calibration,
                                       const core::PipelineOptions& options = {});

}  // namespace roughscan::app
