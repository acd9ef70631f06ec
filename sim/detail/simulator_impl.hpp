// Simulator internals shared by its parts (sim/simulator.cpp: construction, the frame
// step and the public interface; platform_kinematics.cpp: the robot's motion and body pose;
// render_pass.cpp: ray tracing the image; exposure.cpp: metering and applying the exposure;
// ground_truth.cpp: the truth of a frame). Not installed (sim/detail is excluded): Embree
// stays out of the public headers.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "core/base/calibration.hpp"
#include "core/measure/exposure_control.hpp"
#include "sim/camera_model.hpp"
#include "sim/detail/world_impl.hpp"
#include "sim/simulator.hpp"

namespace roughscan::sim {

// A laser plane in the world: n . X = c, its source, central ray and in-plane fan axis.
struct LaserWorld {
  Eigen::Vector3d n, source, central, across;
  double c = 0.0;
  Eigen::Vector3f n_f;  // n and c in float, for the per-pixel "near the plane?" test
  float c_f = 0.0f;
};

// The calibration's laser plane `l` in the world, for the camera at `world_from_camera`.
LaserWorld ToWorld(const core::LaserPlane& l, const Eigen::Isometry3d& world_from_camera);

// Everything a render pass needs, in float for the inner loop.
struct PassSetup {
  Eigen::Matrix3f r;  // world_from_camera rotation
  Eigen::Vector3f centre;
  float fx, fy, cx, cy;
  int width, height;
  bool sun = false;
  Eigen::Vector3f sun_dir;  // toward the sun
  float sun_w_m2 = 0, sky_w_m2 = 0;
  std::vector<LaserWorld> lasers;
  // Farthest distance from a laser plane at which a point can be lit (the Gaussian's
  // 4 sigma plus the largest pixel footprint LaserIrradiance allows), plus a margin for
  // the float test.
  float laser_reach_m = 0.0f;
};

struct Simulator::Impl {
  using Isometry3d = Eigen::Isometry3d;
  using Vector3d = Eigen::Vector3d;

  std::shared_ptr<const World> world_ptr;
  const World::Impl& world;
  SimConfig config;
  core::Calibration calibration;
  std::uint64_t seed;
  CameraModel camera;
  // The same camera without the band-pass filter: the laser-off frames' when the filter
  // swings out (sensor.camera.bandpass_in_surveys false).
  CameraModel camera_open;
  const CameraModel& ActiveCamera() const {
    return laser_on || config.sensor.camera.bandpass_in_surveys ? camera : camera_open;
  }

  // Run state.
  core::Pose2 pose;
  double forward_m_s = 0.0, turn_rad_s = 0.0;
  std::int64_t frame_index = 0;
  bool laser_on = true;
  double pan_rad = 0.0, tilt_rad = 0.0;
  double exposure_s = 0.0, gain = 1.0;
  double laser_power = 1.0;  // the loop's laser power, fraction of sensor.laser.power_mw
  // The head's exposure loop (core/measure/exposure_control.hpp) and its input: the
  // measurement of the last frame (none before the first).
  core::ExposureController exposure_loop;
  std::optional<core::ExposureMeasurement> last_metering;
  std::mt19937_64 jitter_rng;
  double vibration_phase = 0.0, vibration_roll_phase = 0.0;
  GroundTruth truth;
  // The terrain's edge (platform_kinematics.cpp): robot-frame ground points that must stay
  // on the terrain (the front wheels, where each laser's central ray meets the nominal
  // ground), and whether the platform stopped because a step would have left it.
  std::vector<Eigen::Vector2d> footprint_robot;
  bool stopped_at_edge = false;
  bool started_off_terrain = false;  // the first frame's footprint was not on the terrain
  bool have_previous_centre = false;
  Vector3d previous_centre{0, 0, 0};
  // Sun visibility per heightfield cell: 0 not yet known, 1 lit, 2 in shadow.
  std::unique_ptr<std::atomic<std::uint8_t>[]> sun_cache;
  // Per finest heightfield block, the height above which a shadow ray toward the sun
  // meets no ground (HeightfieldCaster::ClearHeights), made at the first frame.
  std::vector<float> sun_clear;
  std::vector<float> rate;  // electron rate per pixel and channel (R, G, B)
  // The laser's share of it, irradiance x reflectance per pixel (W/m^2), kept only when
  // the camera models speckle (the share speckle multiplies).
  std::vector<float> laser_rate;

  Impl(std::shared_ptr<const World> w, const SimConfig& c, const core::Calibration& cal,
       std::uint64_t s);

  int width() const { return calibration.camera.width_px; }
  int height() const { return calibration.camera.height_px; }

  // The frame step (simulator.cpp): move, render, expose, record the truth.
  bool Capture(core::Frame& frame);

  // Platform kinematics (platform_kinematics.cpp).
  double WheelHeight(double x, double y, double c, double s) const;
  Isometry3d WorldFromRobot(const core::Pose2& p, double t, const Vector3d& jitter) const;
  core::Pose2 Advance(const core::Pose2& p, double dt) const;
  void SetFootprint();
  bool FootprintOnTerrain(const core::Pose2& p) const;
  Vector3d DrawJitter();

  // The render pass (render_pass.cpp).
  struct PassContext;
  struct BandScratch;
  struct BlockHits;
  struct BlockShade;
  PassSetup Setup(const Isometry3d& world_from_camera) const;
  double LaserSigma() const;
  double LaserIrradiance(const LaserWorld& l, const Vector3d& p, const Vector3d& ns,
                         const Vector3d& centre, const Vector3d& dir_u, const Vector3d& dir_v,
                         const Vector3d& dir) const;
  // Renders bands [band_begin, band_end) of four rows (all when band_end < 0).
  void RenderPass(const Isometry3d& world_from_camera, float weight, std::vector<float>& out,
                  bool maps, int band_begin = 0, int band_end = -1);
  void RenderBand(const PassContext& pass, int band, BandScratch& s);
  void ElementHits(const PassContext& pass, int v0, int u0, BandScratch& s) const;
  void PrimaryHits(const PassContext& pass, int v0, int u0, BandScratch& s, BlockHits& hits) const;
  void ShadeBlock(const PassContext& pass, int v0, int u0, BandScratch& s, BlockHits& hits);
  void QueueSunRay(const PassContext& pass, int lane, const Eigen::Vector3f& p,
                   const Eigen::Vector3f& n, std::size_t cell, bool on_ground, BandScratch& s,
                   BlockShade& sh) const;
  void RenderExposure(double t, const Vector3d& jitter);
  // Row groups of a rolling shutter, each rendered at its own time (at most one per band).
  static constexpr int kRollingShutterGroups = 32;

  // Exposure, the simulator's side of the camera's controller (exposure.cpp).
  void MeterExposure();
  void SettleExposure(double t, const Vector3d& jitter);
  void ExposeFrame(core::Frame& frame);
  void ApplyOptics();  // defocus and speckle on the frame's rates (sim/camera_optics.hpp)
  void SetExposure(const core::ExposureSetting& setting);
  // Frames the exposure loop runs on the noiseless scene before the first frame.
  static constexpr int kSettleFrames = 40;
  // Renders the settling may take (the laser power changes the rates).
  static constexpr int kSettleRenders = 6;

  // Ground truth of the frame (ground_truth.cpp).
  bool Cast(const Vector3d& o, const Vector3d& d, double t_max, Vector3d* hit) const;
  bool Clear(const Vector3d& from, const Vector3d& to) const;
  void StripeRows();
  void TrueShift();
  void TrueProfile(int stripe, const std::vector<double>& lateral,
                   std::vector<double>& height) const;
};

}  // namespace roughscan::sim
