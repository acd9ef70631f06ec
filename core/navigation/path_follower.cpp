#include "core/navigation/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/base/math.hpp"

namespace roughscan::core {

namespace {

// Below this the target is at the robot (no steering from it).
constexpr double kMinTargetDistanceM = 1e-6;
// Circumradius of three points nearly in line: straight.
constexpr double kStraightRadiusM = 1e6;
// Points this far apart along the line give the local bend radius.
constexpr double kCurvatureSpanM = 0.4;
// Weight of a new chord change in the trace's mean turn per step.
constexpr double kTurnSmoothing = 0.3;

enum class Sample { kTraversable, kNot, kUnseen };

// One cross-section's best run: its middle's offset along `l` from q, its width and whether
// any sample of the section was seen.
struct Section {
  bool found = false;
  bool narrow_only = false;
  bool any_seen = false;
  double offset_m = 0.0;
};

Section CrossSection(const TraversabilityMap& map, const Eigen::Vector2d& q,
                     const Eigen::Vector2d& l, const PathFollowerOptions& o) {
  // Samples at half a cell from -W to W; runs of traversable samples; the wide-enough run
  // whose middle is nearest 0.
  const double step = 0.5 * map.resolution_m();
  const int n = static_cast<int>(std::floor(o.search_half_width_m / step));
  Section s;
  double best_distance = 1e9;
  int run_start = 0;
  bool in_run = false;
  for (int k = -n; k <= n + 1; ++k) {
    Sample sample = Sample::kNot;
    if (k <= n) {
      const double t = map.TraversabilityAt(q + k * step * l);
      sample = std::isnan(t) ? Sample::kUnseen
                             : (t >= o.traversable_min ? Sample::kTraversable : Sample::kNot);
      s.any_seen |= sample != Sample::kUnseen;
    }
    const bool traversable = sample == Sample::kTraversable;
    if (traversable && !in_run) run_start = k;
    if (!traversable && in_run) {
      // The run [run_start, k - 1]: width counts each sample as `step` wide.
      const double width = (k - run_start) * step;
      const double middle = 0.5 * (run_start + k - 1) * step;
      if (width + 1e-9 < o.min_width_m) {
        s.narrow_only = !s.found;
      } else if (std::abs(middle) < best_distance) {
        best_distance = std::abs(middle);
        s.found = true;
        s.narrow_only = false;
        s.offset_m = middle;
      }
    }
    in_run = traversable;
  }
  return s;
}

// Circumradius of a, b, c: |ab| |bc| |ca| / (4 area).
double Circumradius(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - a;
  const double twice_area = std::abs(u.x() * v.y() - u.y() * v.x());
  if (twice_area < 1e-12) return kStraightRadiusM;
  return u.norm() * (c - b).norm() * v.norm() / (2.0 * twice_area);
}

// The bend radius of `points` within `window_m` of the robot at `origin`: 1 / the median
// curvature of point triples kCurvatureSpanM apart (single centres jitter by half a cell,
// which a minimum would take for a bend).
double BendRadius(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& origin,
                  double step_m, double window_m) {
  const int k = std::max(1, static_cast<int>(std::lround(kCurvatureSpanM / step_m)));
  std::vector<double> curvature;
  for (int i = k; i + k < static_cast<int>(points.size()); ++i) {
    if ((points[i] - origin).norm() > window_m) break;
    curvature.push_back(1.0 / Circumradius(points[i - k], points[i], points[i + k]));
  }
  if (curvature.empty()) return kStraightRadiusM;
  std::nth_element(curvature.begin(), curvature.begin() + curvature.size() / 2, curvature.end());
  return 1.0 / std::max(curvature[curvature.size() / 2], 1.0 / kStraightRadiusM);
}

}  // namespace

void PathFollowerOptions::Validate() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0))
      throw std::invalid_argument(std::string("path follower: ") + name + " must be > 0, got " +
                                  std::to_string(v));
  };
  positive(step_m, "step_m");
  positive(max_length_m, "max_length_m");
  positive(search_half_width_m, "search_half_width_m");
  positive(min_turn_radius_m, "min_turn_radius_m");
  positive(lookahead_min_m, "lookahead_min_m");
  positive(max_turn_rate_rad_s, "max_turn_rate_rad_s");
  if (lookahead_max_m < lookahead_min_m)
    throw std::invalid_argument("path follower: lookahead_max_m must be >= lookahead_min_m, got " +
                                std::to_string(lookahead_max_m));
}

CentreLine TraceCentreLine(const TraversabilityMap& map, const Pose2& pose,
                           const PathFollowerOptions& o) {
  CentreLine line;
  const Eigen::Vector2d origin(pose.x_m, pose.y_m);
  Eigen::Vector2d p = origin;
  double heading = pose.heading_rad;
  const double max_turn = o.step_m / o.min_turn_radius_m;
  double turn_per_step = 0.0, previous_chord = heading;
  line.end = TraceEnd::kLength;
  for (double s = o.step_m; s <= o.max_length_m + 1e-9; s += o.step_m) {
    const Eigen::Vector2d d(std::cos(heading), std::sin(heading)), l(-d.y(), d.x());
    const Eigen::Vector2d q = p + o.step_m * d;
    const Section section = CrossSection(map, q, l, o);
    if (!section.found) {
      // Not seen this close: step over it (straight on); else the trace ends here.
      if (!section.any_seen && line.points.empty() && s < o.unseen_skip_m) {
        p = q;
        continue;
      }
      line.end = section.narrow_only ? TraceEnd::kNarrow
                                     : (section.any_seen ? TraceEnd::kBlocked : TraceEnd::kUnseen);
      break;
    }
    // The centre c. The chord p -> c lags the tangent at c by half the step's turn, so the
    // direction is the chord plus half the mean turn per step (the chords' changes,
    // smoothed: single centres jitter by half a cell), bounded by the smallest bend.
    const Eigen::Vector2d c = q + section.offset_m * l;
    const double chord = std::atan2((c - p).y(), (c - p).x());
    if (!line.points.empty())
      turn_per_step = (1.0 - kTurnSmoothing) * turn_per_step +
                      kTurnSmoothing * std::remainder(chord - previous_chord, 2.0 * kPi);
    turn_per_step = std::clamp(turn_per_step, -max_turn, max_turn);
    previous_chord = chord;
    const double wanted = chord + 0.5 * turn_per_step;
    heading += std::clamp(std::remainder(wanted - heading, 2.0 * kPi), -max_turn, max_turn);
    line.points.push_back(c);
    p = c;
  }
  if (!line.points.empty()) {
    line.reach_m = (line.points.back() - origin).norm();
    line.end_bearing_rad = std::remainder(heading - pose.heading_rad, 2.0 * kPi);
  }
  line.bend_radius_m = BendRadius(line.points, origin, o.step_m, o.curvature_window_m);
  return line;
}

PursuitCommand PurePursuit(const CentreLine& line, const Pose2& pose, double speed_m_s,
                           const PathFollowerOptions& o) {
  PursuitCommand cmd;
  const Eigen::Vector2d origin(pose.x_m, pose.y_m);
  cmd.lookahead_m = std::clamp(line.bend_radius_m, o.lookahead_min_m, o.lookahead_max_m);
  if (line.points.empty() || line.reach_m < o.lookahead_min_m) {
    cmd.reason = "no traversable region ahead: the centre line reaches " +
                 std::to_string(line.reach_m).substr(0, 4) + " m (" +
                 std::string(ChoiceName(line.end)) + "), less than the " +
                 std::to_string(o.lookahead_min_m).substr(0, 4) + " m lookahead";
    return cmd;
  }
  // Target: where the polyline (from the robot) first reaches the lookahead distance; the
  // last point when the line ends nearer.
  cmd.lookahead_m = std::min(cmd.lookahead_m, line.reach_m);
  Eigen::Vector2d target = line.points.back();
  Eigen::Vector2d previous = origin;
  for (const Eigen::Vector2d& point : line.points) {
    const double dp = (previous - origin).norm(), dq = (point - origin).norm();
    if (dq >= cmd.lookahead_m) {
      // Linear interpolation of the distance between the two points.
      const double f = dq > dp ? (cmd.lookahead_m - dp) / (dq - dp) : 1.0;
      target = previous + std::clamp(f, 0.0, 1.0) * (point - previous);
      break;
    }
    previous = point;
  }
  // kappa = 2 y / (x^2 + y^2) in the robot frame; the speed keeps |v kappa| in bounds.
  const Eigen::Vector2d t = RobotFromWorld(pose, target);
  const double d2 = t.squaredNorm();
  cmd.target = target;
  cmd.curvature_per_m = d2 > kMinTargetDistanceM ? 2.0 * t.y() / d2 : 0.0;
  cmd.forward_m_s = speed_m_s;
  if (std::abs(speed_m_s * cmd.curvature_per_m) > o.max_turn_rate_rad_s)
    cmd.forward_m_s = o.max_turn_rate_rad_s / std::abs(cmd.curvature_per_m);
  cmd.turn_rad_s = cmd.forward_m_s * cmd.curvature_per_m;
  cmd.ok = true;
  return cmd;
}

FollowView ViewTowardTheLine(const CentreLine& line, double lookahead_min_m,
                             double bend_bearing_rad) {
  if (line.reach_m < lookahead_min_m) return FollowView::kWide;
  if (line.end_bearing_rad > bend_bearing_rad) return FollowView::kLeft;
  if (line.end_bearing_rad < -bend_bearing_rad) return FollowView::kRight;
  return FollowView::kPlain;
}

}  // namespace roughscan::core
