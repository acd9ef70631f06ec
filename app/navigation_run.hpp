// The closed loop of paper §4 on a backend (issue 6), as wiring: the backend's head feeds
// one core::FrameLoop (pipeline core::RoughnessPipeline) whose observers are the standard
// truth scoring (eval::TruthScorer), progress and the path scores with the truth-based stop
// rules (app::PathScorer); core::NavigationBehaviour drives, surveys, decides and turns
// over that loop and the backend's platform; its observers score each survey
// (app::SurveyScorer) and run the OpenCV graph-segmentation baseline (app::GraphBaseline).
// On the simulator the run is scored against the ground-truth class map:
//   navigation.distance_followed_m  distance driven before the robot first leaves the
//                                   traversable ground (or reaches the path's end)
//   navigation.on_path_fraction     fraction of driven frames on traversable ground
//   navigation.cross_track_error_m  mean / max distance to the path's centre line
//   navigation.stop                 the rule that ended the run
//   survey.traversable_pixel_accuracy  per mosaic pixel on the ground within map range,
//                                   predicted traversable (belief > 0.5) vs the true class
// and the same accuracy for the OpenCV graph-segmentation baseline on the same mosaics.
// Writes report.json (the run report plus these sections), series.csv, map.pgm/.yaml
// (ROS map_server), navigation.csv and figures/navigation_*.png (the paper's Fig. 5).
//
// Recorded and replayed (docs/hardware.md, "Navigation recordings"): `record` of a
// navigation scenario runs this loop with a recording, which keeps every frame with the
// platform's odometry and command (hw/recording.hpp), from the simulator each frame's truth
// (app/recorded_truth.hpp) and world.json, a fingerprint of the world the path was driven
// in. A replay of it (`--backend replay:DIR`) drives open loop along the recorded path
// (hw/replay.hpp), rebuilds the scenario's world for the path and survey scores when the
// recording has truth (refused when its fingerprint is not the recorded one), and adds
// report.json `replay`: frames replayed of recorded, and where the replayed decisions first
// differ from the recorded ones (a warning when they do).
#pragma once

#include <filesystem>
#include <string>

#include "app/runner.hpp"
#include "app/scenario.hpp"

namespace roughscan::app {

// The file of a navigation recording that names the world it was driven in.
inline constexpr const char* kRecordedWorldFileName = "world.json";

// Where `record` of a navigation scenario writes its recording.
struct NavigationRecordingOptions {
  std::filesystem::path dir;   // the recording folder (hw::RecordingWriter)
  std::string format = "png";  // png | exr
};

// Runs the navigation loop of `scenario` (navigation.enabled); throws like RunScenario.
// With `recording` (the record verb), every frame is also recorded, and from the simulator
// its truth and the world's fingerprint (report.json navigation.frames counts them).
RunOutcome RunNavigation(const Scenario& scenario, const RunOptions& options,
                         const NavigationRecordingOptions* recording = nullptr);

}  // namespace roughscan::app
