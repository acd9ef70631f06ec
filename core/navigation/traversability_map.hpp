// A traversability grid on the ground plane of the world (odometry) frame, filled from the
// segmented survey mosaics under the flat-earth assumption (paper §4.2) and from the
// roughness measured under the laser while driving.
//
// Each cell holds a traversability in 0..1 (NaN: never seen), the mean colour of the
// region that labelled it, and whether it was measured directly. A survey overwrites the
// cells it sees (beliefs improve as the colour memory grows) except cells measured under
// the laser, which only a new measurement changes.
// Export: a ROS map_server map, PGM (P5) + YAML. Occupancy = 1 - traversability; a pixel
// is 255 * (1 - occupancy) (white free, black occupied, 205 unknown), row 0 at the largest
// y; YAML: image, resolution, origin [x, y, yaw] of the lower-left cell, negate 0,
// occupied_thresh, free_thresh, mode trinary.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/base/sensor_head.hpp"
#include "core/navigation/navigation_config.hpp"
#include "core/navigation/region_labeller.hpp"
#include "core/survey/mosaic.hpp"

namespace roughscan::core {

// Defaults: NavigationConfig's (navigation_config.hpp), written once there.
struct TraversabilityMapOptions {
  double resolution_m = NavigationConfig{}.map_resolution_m;
  double range_m = NavigationConfig{}.map_range_m;  // farthest cell a survey writes
  double free_threshold = NavigationConfig{}.free_threshold;
  double occupied_threshold = NavigationConfig{}.occupied_threshold;
};

// World point of a robot-frame point for a planar pose.
Eigen::Vector2d WorldFromRobot(const Pose2& pose, const Eigen::Vector2d& robot_xy);
Eigen::Vector2d RobotFromWorld(const Pose2& pose, const Eigen::Vector2d& world_xy);

class TraversabilityMap {
 public:
  // The map covers [x_min, x_max] x [y_min, y_max] of the world frame.
  TraversabilityMap(double x_min_m, double y_min_m, double x_max_m, double y_max_m,
                    const TraversabilityMapOptions& options);

  // Writes the beliefs of one survey taken at `pose`: each cell within range whose centre
  // projects into the valid mosaic takes the belief of the region there.
  // Returns the number of cells written.
  int IntegrateSurvey(const Mosaic& mosaic, const Segmentation& segmentation,
                      const std::vector<RegionBelief>& beliefs, const Pose2& pose);

  // A roughness measurement under the laser: the cells within `half_width_m` of the world
  // point along the stripe (perpendicular to `heading_rad`) take `traversability`.
  void ObserveMeasured(const Eigen::Vector2d& world_xy, double heading_rad, double half_width_m,
                       double traversability);

  bool Cell(const Eigen::Vector2d& world_xy, int& ix, int& iy) const;
  // NaN outside the map or when unseen.
  double TraversabilityAt(const Eigen::Vector2d& world_xy) const;
  // Mean colour of the region that labelled the cell (false when unseen or measured only).
  bool ColourAt(const Eigen::Vector2d& world_xy, cv::Vec3d& bgr) const;
  Eigen::Vector2d CellCentre(int ix, int iy) const;

  int width() const { return nx_; }
  int height() const { return ny_; }
  double resolution_m() const { return options_.resolution_m; }
  Eigen::Vector2d origin() const { return {x0_, y0_}; }
  const TraversabilityMapOptions& options() const { return options_; }

  // Saves `stem`.pgm and `stem`.yaml (the YAML names the PGM by its file name).
  void SaveRosMap(const std::string& stem) const;
  // The map as an 8-bit image in the PGM's orientation (row 0 at the largest y).
  cv::Mat ToImage() const;

 private:
  std::size_t Index(int ix, int iy) const { return static_cast<std::size_t>(iy) * nx_ + ix; }
  TraversabilityMapOptions options_;
  double x0_, y0_;
  int nx_, ny_;
  std::vector<float> traversability_;
  std::vector<cv::Vec3f> colour_;
  std::vector<std::uint8_t> state_;  // 0 unseen, 1 from a survey, 2 measured
};

}  // namespace roughscan::core
