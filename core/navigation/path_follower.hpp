// Following the traversable region's centre line (docs/navigation.md, "Following the
// centre line"): the centre line is traced on the traversability map from the robot
// forward, and a pure-pursuit law steers the robot toward the point of that line one
// lookahead away, every frame while it drives and measures.
//
// Trace. From the robot's position p and heading d, step `step_m` along d to q and take
// the cross-section through q perpendicular to d, out to `search_half_width_m` each side,
// sampled at half a map cell. Each sample is traversable (t >= traversable_min), not
// (t < traversable_min) or unseen (NaN). Of the runs of traversable samples at least
// `min_width_m` wide, the one whose middle is nearest q wins; its middle c is the next
// centre-line point. The next direction is that of c - p plus half the mean turn per step
// (a chord lags the tangent at its end by half the turn; the mean is an exponential one of
// the chords' changes, weight 0.3), turning by at most step / min_turn_radius per step (a
// path bends no tighter than that), and p = c. The trace ends when a cross-section has
// no wide enough run (kBlocked: the ground there was seen; kUnseen: it was not; kNarrow:
// only narrower runs), or after max_length_m. Cross-sections closer than `unseen_skip_m`
// that were not seen at all are stepped over (the survey mosaic starts a little ahead of
// the robot).
//
// Pure pursuit. The target T is where the line is first `lookahead` from the robot
// (interpolated along the polyline). In the robot frame T = (x, y) and the arc through the
// robot tangent to its heading and through T has curvature
//   kappa = 2 y / (x^2 + y^2),
// so the command is (v, v kappa). On a circle of radius R with the robot on it, T lies on
// the circle and kappa = 1 / R exactly, whatever the lookahead; off it, the robot closes on
// the line over about one lookahead. A long lookahead cuts bends (the chord of a bend leaves
// it by R - sqrt(R^2 - L^2 / 4)), a short one follows the noise of the traced centres, so
// the lookahead is the bend radius traced in the next `curvature_window_m` (1 / the
// median curvature of point triples 0.4 m apart),
// clamped to [lookahead_min_m, lookahead_max_m]. The speed drops so that |v kappa| stays
// within max_turn_rate_rad_s (on a tight bend the robot slows rather than leaving it).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/choice.hpp"
#include "core/base/sensor_head.hpp"
#include "core/navigation/traversability_map.hpp"

namespace roughscan::core {

struct PathFollowerOptions {
  double step_m = 0.1;               // between cross-sections
  double max_length_m = 3.0;         // longest trace
  double search_half_width_m = 0.8;  // cross-section extent each side
  double min_width_m = 0.4;          // narrowest run that counts (the robot's width)
  double min_turn_radius_m = 0.8;    // the trace's direction turns no faster
  double traversable_min = 0.5;      // traversability of a traversable sample
  double unseen_skip_m = 0.6;        // unseen cross-sections this close are stepped over
  double lookahead_min_m = 0.4;      // pure pursuit lookahead bounds
  double lookahead_max_m = 1.0;
  double curvature_window_m = 1.5;    // the bend radius that sets the lookahead, this far
  double max_turn_rate_rad_s = 0.52;  // |v kappa| bound
  void Validate() const;              // throws std::invalid_argument naming the field
};

// Why a trace ended.
enum class TraceEnd { kLength, kUnseen, kBlocked, kNarrow };
inline constexpr ChoiceTable<TraceEnd, 4> kTraceEndNames{{{TraceEnd::kLength, "length"},
                                                          {TraceEnd::kUnseen, "unseen"},
                                                          {TraceEnd::kBlocked, "blocked"},
                                                          {TraceEnd::kNarrow, "narrow"}}};
constexpr const auto& ChoiceNames(TraceEnd) { return kTraceEndNames; }

struct CentreLine {
  std::vector<Eigen::Vector2d> points;  // world frame, from the robot outward
  TraceEnd end = TraceEnd::kUnseen;
  double reach_m = 0.0;          // straight distance robot -> last point
  double bend_radius_m = 0.0;    // median bend radius within curvature_window_m
  double end_bearing_rad = 0.0;  // direction at the last point, relative to the heading
};

// Traces the centre line of the traversable region ahead of `pose` (header comment).
CentreLine TraceCentreLine(const TraversabilityMap& map, const Pose2& pose,
                           const PathFollowerOptions& options);

struct PursuitCommand {
  bool ok = false;  // false: no centre line ahead far enough (reason says why)
  double forward_m_s = 0.0;
  double turn_rad_s = 0.0;
  double lookahead_m = 0.0;
  double curvature_per_m = 0.0;
  Eigen::Vector2d target{0, 0};  // world frame
  std::string reason;
};

// The pure-pursuit command at `speed_m_s` toward `line` from `pose` (header comment).
PursuitCommand PurePursuit(const CentreLine& line, const Pose2& pose, double speed_m_s,
                           const PathFollowerOptions& options);

// Where the next survey should look, from the centre line traced before it (the follower's
// surveys, navigation.follow): wide when the line does not reach `lookahead_min_m` (it left
// the view), toward the bend when the direction at its end turns by more than
// `bend_bearing_rad` either way, else the plain view.
enum class FollowView { kPlain, kWide, kLeft, kRight };
FollowView ViewTowardTheLine(const CentreLine& line, double lookahead_min_m,
                             double bend_bearing_rad);

}  // namespace roughscan::core
