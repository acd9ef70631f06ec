// The navigation behaviour of paper §4.2 on the traversability map: look for a patch of
// ground about `lookahead_m` ahead that is traversable and wide enough for the robot (its
// width plus a margin each side), turn toward it and drive about `drive_distance_m`; when
// no heading has such a patch, rotate toward the more promising side and survey again.
//
// For each candidate heading change h in [-max, max] (step heading_step) the patch is the
// rectangle of width robot_width + 2 margin and depth patch_depth centred lookahead ahead
// along heading + h. Its score is the mean traversability of its seen cells; it qualifies
// when at least min_known_fraction of its samples are seen and the score reaches
// min_patch_score. Of the qualifying headings the navigator takes the middle of the
// contiguous run that holds the best score, which centres the robot on a path rather than
// grazing its edge. The most promising side is the one with more seen traversable ground
// in a half ring 0.5 .. 1.5 lookahead around the robot: each seen cell adds
// max(0, 2 t - 1), so ground believed untraversable or unknown (t <= 0.5) adds nothing
// however much of it there is. A search keeps its direction: when the previous decision
// was a rotation, the next rotation goes the same way (two rotations never undo each
// other, which would leave the robot swinging between two views); only a side with no
// traversable ground at all and the other with some reverses it.
// A path follower does not go back: given the heading of the last drive (the travel
// direction), no patch more than 90 degrees from it qualifies, and a search that would
// turn past 90 degrees from it jumps to the first unexplored heading on the other side
// (travel heading -/+ one rotation step) instead.
#pragma once

#include <limits>
#include <utility>
#include <vector>

#include "core/base/sensor_head.hpp"
#include "core/navigation/navigation_config.hpp"
#include "core/navigation/traversability_map.hpp"

namespace roughscan::core {

// The defaults are NavigationConfig's (navigation_config.hpp), written once there; the
// conversion is the one FromConfig does.
struct NavigatorOptions {
  double robot_width_m = NavigationConfig{}.robot_width_m;
  double margin_m = NavigationConfig{}.margin_m;
  double lookahead_m = NavigationConfig{}.lookahead_m;
  double patch_depth_m = NavigationConfig{}.patch_depth_m;
  double drive_distance_m = NavigationConfig{}.drive_distance_m;
  double max_heading_change_rad = NavigationConfig{}.max_heading_change_deg * kDegToRad;
  double heading_step_rad = NavigationConfig{}.heading_step_deg * kDegToRad;
  double rotate_step_rad = NavigationConfig{}.rotate_step_deg * kDegToRad;
  double min_patch_score = NavigationConfig{}.min_patch_score;
  double min_known_fraction = NavigationConfig{}.min_known_fraction;

  static NavigatorOptions FromConfig(const NavigationConfig& config);
};

struct NavigationDecision {
  enum class Kind { kDrive, kRotate };
  Kind kind = Kind::kRotate;
  double heading_change_rad = 0.0;  // turn first (left positive)
  double distance_m = 0.0;          // then drive (0 for kRotate)
  double patch_score = 0.0;         // score of the chosen patch (kDrive)
  Eigen::Vector2d patch_centre_world{0, 0};
};

struct PatchScore {
  double heading_change_rad = 0.0;
  double score = 0.0;           // mean traversability over seen samples
  double known_fraction = 0.0;  // seen samples / all samples
  bool qualifies = false;
};

class Navigator {
 public:
  explicit Navigator(const NavigatorOptions& options);

  // Scores the patch at heading change h from `pose`.
  PatchScore ScorePatch(const TraversabilityMap& map, const Pose2& pose, double h_rad) const;
  // All candidate headings, ascending.
  std::vector<PatchScore> ScoreHeadings(const TraversabilityMap& map, const Pose2& pose) const;
  // `previous_rotation_rad`: the heading change of the previous decision when it was a
  // rotation (no patch found), else 0. `travel_heading_rad`: the heading of the last drive
  // (NaN before the first).
  NavigationDecision Decide(const TraversabilityMap& map, const Pose2& pose,
                            double previous_rotation_rad = 0.0,
                            double travel_heading_rad = kNoTravelHeading) const;
  static constexpr double kNoTravelHeading = std::numeric_limits<double>::quiet_NaN();
  // Seen traversable ground left and right of the robot (the half-ring sums above).
  std::pair<double, double> SidePromise(const TraversabilityMap& map, const Pose2& pose) const;
  // Robot-frame corners of the patch at heading change h (for figures).
  std::vector<Eigen::Vector2d> PatchCorners(double h_rad) const;
  const NavigatorOptions& options() const { return options_; }

 private:
  NavigatorOptions options_;
};

}  // namespace roughscan::core
