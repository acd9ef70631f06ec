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
#pragma once

#include "app/runner.hpp"
#include "app/scenario.hpp"

namespace roughscan::app {

// Runs the navigation loop of `scenario` (navigation.enabled); throws like RunScenario.
RunOutcome RunNavigation(const Scenario& scenario, const RunOptions& options);

}  // namespace roughscan::app
