// The closed loop of paper §4 on a backend (issue 6): measure the roughness of the ground
// in front while driving (core::RoughnessPipeline), survey with the laser off, mosaic,
// smooth (SNN), segment (CSC), label the regions (measured roughness + colour memory), map
// them on the ground (flat earth), and steer toward a smooth patch about 1.5 m ahead.
// On the simulator it scores the run against the ground-truth class map:
//   navigation.distance_followed_m  distance driven before the robot first leaves the
//                                   traversable ground (or reaches the path's end)
//   navigation.on_path_fraction     fraction of driven frames on traversable ground
//   navigation.cross_track_error_m  mean / max distance to the path's centre line
//   survey.traversable_pixel_accuracy  per mosaic pixel on the ground within map range,
//                                   predicted traversable (belief > 0.5) vs the true class
// and the same accuracy for the OpenCV graph-segmentation baseline on the same mosaics.
// Writes report.json (the run report plus these sections), series.csv, map.pgm/.yaml
// (ROS map_server) and figures/navigation_*.png (the paper's Fig. 5).
#pragma once

#include "app/runner.hpp"
#include "app/scenario.hpp"

namespace roughscan::app {

// Runs the navigation loop of `scenario` (navigation.enabled); throws like RunScenario.
RunOutcome RunNavigation(const Scenario& scenario, const RunOptions& options);

}  // namespace roughscan::app
