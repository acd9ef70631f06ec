// The simulated robot: an immutable World (terrain + Embree scene, built once) and a
// Simulator that owns one run's mutable state (pose, time, RNG streams) and renders frames
// through the core::SensorHead interface, with exact ground truth beside each frame.
// No Embree type appears here (Embree is PRIVATE to roughscan_sim).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/base/calibration.hpp"
#include "core/base/sensor_head.hpp"
#include "core/base/surface_class.hpp"
#include "sim/config.hpp"
#include "sim/terrain.hpp"

namespace roughscan::sim {

// Everything the simulator needs from a scenario.
struct SimConfig {
  TerrainConfig terrain;
  SensorConfig sensor;
  LightingConfig lighting;
  PlatformConfig platform;
};

// The default head for a sensor section: core::DefaultCalibrationFor its description.
core::Calibration DefaultCalibrationFor(const SensorConfig& sensor);

// Terrain geometry, materials and class map, plus the ray-tracing scene. Immutable after
// Build, so parallel runs may share one World. World frame: x along the terrain from 0
// to size_x (the robot drives +x), y across it from -size_y/2 to size_y/2, z up.
class World {
 public:
  // Throws std::runtime_error (bad file, terrain too large: the message has the estimate).
  static std::shared_ptr<const World> Build(const TerrainConfig& config, std::uint64_t seed);
  // The same world from a terrain generated before (GenerateTerrain(config, seed), or
  // read back by DeserializeTerrain): the ray-tracing scene over it.
  static std::shared_ptr<const World> Build(const TerrainConfig& config, Terrain terrain);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const TerrainConfig& config() const;
  const Terrain& terrain() const;
  double HeightAt(double x_m, double y_m) const;             // heightfield surface (m)
  core::SurfaceClass ClassAt(double x_m, double y_m) const;  // ground-truth class map
  // First hit of a world-frame ray; false when it misses. `t_max` bounds the search (in
  // units of |direction|); `normal` (unit, facing the ray origin) and `surface` may be null.
  bool Intersect(const double origin[3], const double direction[3], double t_max, double* t_hit,
                 double normal[3], core::SurfaceClass* surface) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  World();
  std::unique_ptr<Impl> impl_;
};

// Ground truth for the last rendered frame, per laser stripe and image row.
struct StripeTruth {
  std::vector<double> lateral_m;      // robot-frame y of the lit point on each row (NaN: none)
  std::vector<double> height_m;       // robot-frame z of the lit point on each row (NaN: none)
  std::vector<std::uint8_t> lit;      // the camera ray of the stripe point is lit by the laser
  std::vector<std::uint8_t> visible;  // and the camera sees it (not occluded)
  std::vector<double> col_px;         // true stripe column on each row (NaN when not visible)
};

struct GroundTruth {
  std::vector<StripeTruth> stripes;
  // Per pixel, from the time sample nearest mid-exposure (exactly mid for an odd number
  // of motion-blur samples, exposure / 2N after it for an even number): depth along the
  // optical axis (m, +inf where the ray misses the terrain) and the surface class
  // (core::SurfaceClass as uint8).
  cv::Mat depth_m;  // CV_32F
  cv::Mat labels;   // CV_8U
  // Poses at mid-exposure, with bounce, roll, pitch, jitter and vibration.
  Eigen::Isometry3d world_from_robot = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  double time_s = 0.0;
  double exposure_s = 0.0;
  double gain = 1.0;
  core::Pose2 pose;  // true planar pose of the robot
  // True image shift (columns, current minus previous) of the ground point seen at the
  // image centre in the previous frame; 0 on the first frame.
  double true_shift_px = 0.0;
  core::SurfaceClass class_under_stripe = core::SurfaceClass::kUnknown;
  double distance_m = 0.0;  // distance travelled since the start
};

// What truth scoring reads of a frame (eval/truth_scorer.hpp): the simulator itself, or the
// truth a simulator recording kept beside its frames (app/recorded_truth.hpp).
class TruthSource {
 public:
  virtual ~TruthSource() = default;
  // Truth for the frame just captured.
  virtual const GroundTruth& truth() const = 0;
  // The true surface height under laser plane `stripe` at robot-frame lateral positions
  // (NaN where no laser ray reaches the ground); see Simulator::TrueProfile.
  virtual void TrueProfile(int stripe, const std::vector<double>& lateral_m,
                           std::vector<double>& height_m) const = 0;
};

class Simulator : public core::SensorHead, public core::Platform, public TruthSource {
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

  // Moves the robot (planar pose; height and attitude follow the terrain).
  void SetPose(const core::Pose2& pose);

  // Truth for the frame the last Capture returned.
  const GroundTruth& truth() const override;
  // True once the platform stopped at the terrain's edge: Capture refused a step that would
  // have carried a front wheel or the centre of a laser stripe beyond the terrain
  // (x outside [0, size_x] or y outside [-size_y/2, size_y/2]) and returned false. The
  // robot stays at truth().pose; the frames it would have taken were not captured.
  bool stopped_at_terrain_edge() const;
  // True when the first frame's footprint (front wheels, stripe centres) was already beyond
  // the terrain: the robot is not held back then, and what it measures is the extruded
  // ground beyond the edge (a terrain smaller than the head's reach, a start off it).
  bool started_off_terrain() const;
  // How far the footprint reaches in the robot frame: (largest x ahead of the robot's
  // origin, largest |y| to the side), m; what a terrain must hold around the start.
  Eigen::Vector2d footprint_reach_m() const;
  // The true surface height under laser plane `stripe` at the given robot-frame lateral
  // positions for the last frame's pose: the robot-frame z of the first surface a laser
  // ray meets at that lateral position (NaN where no laser ray reaches it, e.g. in a
  // laser shadow, or the plane misses the terrain): the profile docs/design.md §5 puts
  // through the multiscale computation as ground truth.
  void TrueProfile(int stripe, const std::vector<double>& lateral_m,
                   std::vector<double>& height_m) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roughscan::sim
