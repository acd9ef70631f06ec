#include "core/navigation/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace roughscan::core {

namespace {
// Slack of the sample and step loops: a bound reached up to rounding is included.
constexpr double kLoopSlack = 1e-9;
// The side-promise half ring (header comment): radii kRingInner .. kRingOuter times the
// lookahead, bearings kRingMinBearingDeg .. kRingMaxBearingDeg either side.
constexpr double kRingInner = 0.5, kRingOuter = 1.5;
constexpr double kRingMinBearingDeg = 2.0, kRingMaxBearingDeg = 90.0;
// A path follower does not go back: headings more than this from the travel direction.
constexpr double kNoGoingBackDeg = 90.0;
// Patch scores within this are equal (ties go to the smaller turn).
constexpr double kScoreTie = 1e-9;
}  // namespace

NavigatorOptions NavigatorOptions::FromConfig(const NavigationConfig& c) {
  NavigatorOptions o;
  o.robot_width_m = c.robot_width_m;
  o.margin_m = c.margin_m;
  o.lookahead_m = c.lookahead_m;
  o.patch_depth_m = c.patch_depth_m;
  o.drive_distance_m = c.drive_distance_m;
  o.max_heading_change_rad = c.max_heading_change_deg * kDegToRad;
  o.heading_step_rad = c.heading_step_deg * kDegToRad;
  o.rotate_step_rad = c.rotate_step_deg * kDegToRad;
  o.min_patch_score = c.min_patch_score;
  o.min_known_fraction = c.min_known_fraction;
  return o;
}

Navigator::Navigator(const NavigatorOptions& options) : options_(options) {
  if (!(options_.heading_step_rad > 0))
    throw std::invalid_argument("Navigator: heading_step_rad must be > 0, got " +
                                std::to_string(options_.heading_step_rad));
  if (!(options_.lookahead_m > 0) || !(options_.patch_depth_m > 0))
    throw std::invalid_argument("Navigator: lookahead_m and patch_depth_m must be > 0");
}

std::vector<Eigen::Vector2d> Navigator::PatchCorners(double h) const {
  const double half_w = 0.5 * options_.robot_width_m + options_.margin_m;
  const double near = options_.lookahead_m - 0.5 * options_.patch_depth_m;
  const double far = options_.lookahead_m + 0.5 * options_.patch_depth_m;
  const Eigen::Vector2d f(std::cos(h), std::sin(h)), l(-std::sin(h), std::cos(h));
  return {near * f + half_w * l, far * f + half_w * l, far * f - half_w * l, near * f - half_w * l};
}

PatchScore Navigator::ScorePatch(const TraversabilityMap& map, const Pose2& pose, double h) const {
  // Sample the rectangle at half the cell size in both directions.
  const double half_w = 0.5 * options_.robot_width_m + options_.margin_m;
  const double step = 0.5 * map.resolution_m();
  const double heading = pose.heading_rad + h;
  const Eigen::Vector2d f(std::cos(heading), std::sin(heading));
  const Eigen::Vector2d l(-std::sin(heading), std::cos(heading));
  const Eigen::Vector2d origin(pose.x_m, pose.y_m);
  int total = 0, seen = 0;
  double sum = 0.0;
  for (double a = -0.5 * options_.patch_depth_m; a <= 0.5 * options_.patch_depth_m + kLoopSlack;
       a += step) {
    for (double b = -half_w; b <= half_w + kLoopSlack; b += step) {
      const Eigen::Vector2d p = origin + (options_.lookahead_m + a) * f + b * l;
      const double t = map.TraversabilityAt(p);
      ++total;
      if (std::isnan(t)) continue;
      ++seen;
      sum += t;
    }
  }
  PatchScore s;
  s.heading_change_rad = h;
  s.known_fraction = total ? static_cast<double>(seen) / total : 0.0;
  s.score = seen ? sum / seen : 0.0;
  s.qualifies = s.known_fraction >= options_.min_known_fraction &&
                s.score >= options_.min_patch_score && seen > 0;
  return s;
}

std::vector<PatchScore> Navigator::ScoreHeadings(const TraversabilityMap& map,
                                                 const Pose2& pose) const {
  std::vector<PatchScore> scores;
  const int n = static_cast<int>(
      std::floor(options_.max_heading_change_rad / options_.heading_step_rad + kLoopSlack));
  for (int k = -n; k <= n; ++k)
    scores.push_back(ScorePatch(map, pose, k * options_.heading_step_rad));
  return scores;
}

std::pair<double, double> Navigator::SidePromise(const TraversabilityMap& map,
                                                 const Pose2& pose) const {
  // Half ring 0.5 .. 1.5 lookahead, bearings 2 .. 90 degrees either side; a cell adds
  // max(0, 2 t - 1).
  double left = 0.0, right = 0.0;
  const double step = map.resolution_m();
  for (double r = kRingInner * options_.lookahead_m; r <= kRingOuter * options_.lookahead_m;
       r += step) {
    for (double b = kRingMinBearingDeg * kDegToRad; b <= kRingMaxBearingDeg * kDegToRad;
         b += step / r) {
      for (int side = -1; side <= 1; side += 2) {
        const double heading = pose.heading_rad + side * b;
        const double t =
            map.TraversabilityAt(Eigen::Vector2d(pose.x_m, pose.y_m) +
                                 r * Eigen::Vector2d(std::cos(heading), std::sin(heading)));
        if (std::isnan(t)) continue;
        (side > 0 ? left : right) += std::max(0.0, 2.0 * t - 1.0);
      }
    }
  }
  return {left, right};
}

namespace {
// Angle wrapped to (-pi, pi].
double Wrap(double a) { return std::remainder(a, 2.0 * kPi); }
}  // namespace

NavigationDecision Navigator::Decide(const TraversabilityMap& map, const Pose2& pose,
                                     double previous_rotation_rad,
                                     double travel_heading_rad) const {
  std::vector<PatchScore> scores = ScoreHeadings(map, pose);
  // No going back: patches more than 90 degrees from the travel direction do not qualify.
  const bool travelling = std::isfinite(travel_heading_rad);
  const double kQuarter = kNoGoingBackDeg * kDegToRad + kLoopSlack;
  if (travelling)
    for (PatchScore& p : scores)
      if (std::abs(Wrap(pose.heading_rad + p.heading_change_rad - travel_heading_rad)) > kQuarter)
        p.qualifies = false;
  // Best qualifying heading (ties: the smaller turn), then the middle of its run.
  int best = -1;
  for (int i = 0; i < static_cast<int>(scores.size()); ++i) {
    if (!scores[i].qualifies) continue;
    if (best < 0 || scores[i].score > scores[best].score + kScoreTie ||
        (std::abs(scores[i].score - scores[best].score) <= kScoreTie &&
         std::abs(scores[i].heading_change_rad) < std::abs(scores[best].heading_change_rad)))
      best = i;
  }
  NavigationDecision d;
  if (best >= 0) {
    int lo = best, hi = best;
    while (lo > 0 && scores[lo - 1].qualifies) --lo;
    while (hi + 1 < static_cast<int>(scores.size()) && scores[hi + 1].qualifies) ++hi;
    const int mid = (lo + hi) / 2;
    d.kind = NavigationDecision::Kind::kDrive;
    d.heading_change_rad = scores[mid].heading_change_rad;
    d.distance_m = options_.drive_distance_m;
    d.patch_score = scores[mid].score;
    const double heading = pose.heading_rad + d.heading_change_rad;
    d.patch_centre_world =
        Eigen::Vector2d(pose.x_m, pose.y_m) +
        options_.lookahead_m * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    return d;
  }
  // No patch: rotate toward the side with more seen traversable ground; a search in
  // progress keeps its direction unless only the other side has traversable ground.
  const auto [left, right] = SidePromise(map, pose);
  double sign = right > left ? -1.0 : 1.0;
  if (previous_rotation_rad != 0.0) {
    const double previous = previous_rotation_rad > 0 ? 1.0 : -1.0;
    const double ahead = previous > 0 ? left : right, behind = previous > 0 ? right : left;
    sign = (ahead <= 0.0 && behind > 0.0) ? -previous : previous;
  }
  d.kind = NavigationDecision::Kind::kRotate;
  d.heading_change_rad = sign * options_.rotate_step_rad;
  // A search that would turn past 90 degrees from the travel direction jumps to the
  // other side's first heading.
  if (travelling &&
      std::abs(Wrap(pose.heading_rad + d.heading_change_rad - travel_heading_rad)) > kQuarter)
    d.heading_change_rad =
        Wrap(travel_heading_rad - sign * options_.rotate_step_rad - pose.heading_rad);
  return d;
}

}  // namespace roughscan::core
