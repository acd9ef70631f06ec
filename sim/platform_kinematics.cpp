// Platform kinematics of the simulated robot: the planar pose advanced along the commanded
// arc, and the body pose on the terrain (wheels on the ground, vibration, jitter).
#include <algorithm>
#include <cmath>
#include <random>

#include "core/base/math.hpp"
#include "sim/detail/simulator_impl.hpp"

namespace roughscan::sim {

using Eigen::Isometry3d;
using Eigen::Vector3d;

// Height of the terrain under a wheel: the highest of three points along the heading
// within the wheel's half radius (a wheel rides over small bumps, not into them).
double Simulator::Impl::WheelHeight(double x, double y, double c, double s) const {
  const double r = 0.5 * config.platform.wheel_radius_m;
  const Heightfield& h = world.terrain.height;
  return std::max({h.Sample(x, y), h.Sample(x + r * c, y + r * s), h.Sample(x - r * c, y - r * s)});
}

// Body pose: planar pose, wheels on the terrain (bounce, pitch, roll), vibration at
// time t and the frame's jitter.
Isometry3d Simulator::Impl::WorldFromRobot(const core::Pose2& p, double t,
                                           const Vector3d& jitter) const {
  const PlatformConfig& pc = config.platform;
  const double c = std::cos(p.heading_rad), s = std::sin(p.heading_rad);
  double z = 0.0, pitch = 0.0, roll = 0.0;
  if (pc.follow_terrain) {
    const auto at = [&](double ax, double ay) {
      return WheelHeight(p.x_m + ax * c - ay * s, p.y_m + ax * s + ay * c, c, s);
    };
    const double front = pc.front_axle_x_m, rear = front - pc.wheelbase_m, half = 0.5 * pc.track_m;
    const double fl = at(front, half), fr = at(front, -half), rl = at(rear, half),
                 rr = at(rear, -half);
    const double z_front = 0.5 * (fl + fr), z_rear = 0.5 * (rl + rr);
    pitch = std::atan2(z_rear - z_front, pc.wheelbase_m);  // nose down when the front is lower
    roll = std::atan2(0.5 * (fl + rl) - 0.5 * (fr + rr), pc.track_m);
    z = z_front + (0.0 - front) * (z_front - z_rear) / pc.wheelbase_m;
  }
  const double w = 2 * core::kPi * pc.vibration.frequency_hz * t;
  z += pc.vibration.amplitude_m * std::sin(w + vibration_phase) + jitter.x();
  roll += pc.vibration.roll_amplitude_deg * core::kDegToRad * std::sin(w + vibration_roll_phase) +
          jitter.y();
  pitch += jitter.z();
  Isometry3d x = Isometry3d::Identity();
  x.translation() = Vector3d(p.x_m, p.y_m, z);
  x.linear() =
      (Eigen::AngleAxisd(p.heading_rad, Vector3d::UnitZ()) *
       Eigen::AngleAxisd(pitch, Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Vector3d::UnitX()))
          .toRotationMatrix();
  return x;
}

// Planar pose `dt` seconds after `p` at the commanded velocity (exact unicycle arc).
core::Pose2 Simulator::Impl::Advance(const core::Pose2& p, double dt) const {
  core::Pose2 q = p;
  const double w = turn_rad_s, v = forward_m_s;
  if (std::abs(w) < 1e-12) {
    q.x_m += v * dt * std::cos(p.heading_rad);
    q.y_m += v * dt * std::sin(p.heading_rad);
  } else {
    q.heading_rad = p.heading_rad + w * dt;
    q.x_m += v / w * (std::sin(q.heading_rad) - std::sin(p.heading_rad));
    q.y_m -= v / w * (std::cos(q.heading_rad) - std::cos(p.heading_rad));
  }
  return q;
}

// The ground points that must stay on the terrain, robot frame: the two front wheels'
// leading edges and, per laser, where its central ray (source + t * ray, from the camera
// frame through robot_from_camera) meets the nominal ground z = 0 (none for a ray that
// does not point down).
void Simulator::Impl::SetFootprint() {
  const PlatformConfig& pc = config.platform;
  const double front = pc.front_axle_x_m + pc.wheel_radius_m, half = 0.5 * pc.track_m;
  footprint_robot = {{front, half}, {front, -half}};
  for (const core::LaserPlane& l : calibration.lasers) {
    const Vector3d src = calibration.robot_from_camera * l.source_camera;
    const Vector3d ray = calibration.robot_from_camera.linear() * l.central_ray_camera;
    if (ray.z() >= -1e-9) continue;
    const double t = -src.z() / ray.z();
    if (t > 0) footprint_robot.emplace_back(src.x() + t * ray.x(), src.y() + t * ray.y());
  }
}

// True when every footprint point of pose `p` lies on the terrain: x in [0, size_x],
// y in [-size_y / 2, size_y / 2] (world frame, sim/simulator.hpp).
bool Simulator::Impl::FootprintOnTerrain(const core::Pose2& p) const {
  const double size_x = config.terrain.size_m[0], half_y = 0.5 * config.terrain.size_m[1];
  const double c = std::cos(p.heading_rad), s = std::sin(p.heading_rad);
  for (const Eigen::Vector2d& q : footprint_robot) {
    const double x = p.x_m + c * q.x() - s * q.y(), y = p.y_m + s * q.x() + c * q.y();
    if (x < 0.0 || x > size_x || y < -half_y || y > half_y) return false;
  }
  return true;
}

// This frame's jitter (vertical, roll, pitch), constant within the exposure.
Eigen::Vector3d Simulator::Impl::DrawJitter() {
  std::normal_distribution<double> unit(0.0, 1.0);
  const JitterConfig& jc = config.platform.jitter;
  const Vector3d jitter(jc.vertical_std_m * unit(jitter_rng),
                        jc.roll_std_deg * core::kDegToRad * unit(jitter_rng),
                        jc.pitch_std_deg * core::kDegToRad * unit(jitter_rng));
  return jitter;
}

}  // namespace roughscan::sim
