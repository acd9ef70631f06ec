// The simulated robot: an immutable World (terrain + Embree scene, built once) and a
// Simulator that owns one run's mutable state (pose, time, RNG streams) and renders frames
// through the core::SensorHead interface, with exact ground truth beside each frame.
// No Embree type appears here (Embree is PRIVATE to roughscan_sim).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/calibration.hpp"
#include "core/sensor_head.hpp"
#include "core/surface_class.hpp"
#include "sim/config.hpp"

namespace roughscan::sim {

// Everything the simulator needs from a scenario.
struct SimConfig {
  TerrainConfig terrain;
  SensorConfig sensor;
  LightingConfig lighting;
  PlatformConfig platform;
};

// Terrain geometry, materials and class map, plus the ray-tracing scene. Immutable after
// Build, so parallel runs may share one World.
class World {
 public:
  // Throws std::runtime_error (bad file, terrain too large: the message has the estimate).
  static std::shared_ptr<const World> Build(const TerrainConfig& config, std::uint64_t seed);
  ~World();

  double HeightAt(double x_m, double y_m) const;            // heightfield surface (m)
  core::SurfaceClass ClassAt(double x_m, double y_m) const;  // ground-truth class map
  // First hit of a world-frame ray; false when it misses. `t_max` bounds the search.
  bool Intersect(const double origin[3], const double direction[3], double t_max,
                 double* t_hit, double normal[3], core::SurfaceClass* surface) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  World();
  std::unique_ptr<Impl> impl_;
};

// Ground truth for the last rendered frame, per laser stripe and image row.
struct StripeTruth {
  std::vector<double> lateral_m;    // robot-frame y of the lit point on each row (NaN: none)
  std::vector<double> height_m;     // robot-frame z of the lit point on each row (NaN: none)
  std::vector<std::uint8_t> lit;      // the camera ray of the stripe point is lit by the laser
  std::vector<std::uint8_t> visible;  // and the camera sees it (not occluded)
  std::vector<double> col_px;       // true stripe column on each row (NaN when not visible)
};

struct GroundTruth {
  std::vector<StripeTruth> stripes;
  core::Pose2 pose;                  // true planar pose of the robot
  double true_shift_px = 0.0;        // true image shift of the ground since the last frame
  core::SurfaceClass class_under_stripe = core::SurfaceClass::kUnknown;
  double distance_m = 0.0;           // distance travelled since the start
};

class Simulator : public core::SensorHead, public core::Platform {
 public:
  Simulator(std::shared_ptr<const World> world, const SimConfig& config,
            const core::Calibration& calibration, std::uint64_t seed);
  ~Simulator() override;

  bool Capture(core::Frame& frame) override;
  core::Status SetLaser(bool on) override;
  core::Status SetPanTilt(double pan_rad, double tilt_rad) override;
  const core::Calibration& calibration() const override;
  core::Status SetVelocity(double forward_m_s, double turn_rad_s) override;
  std::optional<core::Pose2> Odometry() const override;

  // Truth for the frame the last Capture returned.
  const GroundTruth& truth() const;
  // The true surface height under laser plane `stripe` at the given robot-frame lateral
  // positions for the last frame's pose (NaN where the plane misses the terrain): the
  // profile DESIGN.md §5 puts through the multiscale computation as ground truth.
  void TrueProfile(int stripe, const std::vector<double>& lateral_m,
                   std::vector<double>& height_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roughscan::sim
