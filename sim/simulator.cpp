// The simulated sensor head and platform: construction of the run state, the frame step
// and the public interface. The parts of a frame live beside it: platform_kinematics.cpp,
// render_pass.cpp, exposure.cpp and ground_truth.cpp (sim/detail/simulator_impl.hpp).
#include "sim/simulator.hpp"

#include <cmath>
#include <random>

#include "core/base/math.hpp"
#include "sim/detail/simulator_impl.hpp"
#include "sim/random_streams.hpp"

namespace roughscan::sim {

namespace {
CameraConfig WithoutBandpass(CameraConfig c) {
  c.bandpass_nm = 0.0;
  return c;
}
}  // namespace

core::Calibration DefaultCalibrationFor(const SensorConfig& sensor) {
  return core::DefaultCalibrationFor(sensor.Description());
}

Simulator::Impl::Impl(std::shared_ptr<const World> w, const SimConfig& c,
                      const core::Calibration& cal, std::uint64_t s)
    : world_ptr(std::move(w)),
      world(world_ptr->impl()),
      config(c),
      calibration(cal),
      seed(s),
      camera(c.sensor.camera, c.sensor.laser.wavelength_nm),
      camera_open(WithoutBandpass(c.sensor.camera), c.sensor.laser.wavelength_nm),
      exposure_loop(c.sensor.camera.exposure_control, 1.0 / c.sensor.camera.fps, true),
      jitter_rng(MakeStream(s, Stream::kPlatformJitter)) {
  calibration.Validate();
  const std::size_t cells = world.terrain.height.z.size();
  sun_cache.reset(new std::atomic<std::uint8_t>[cells]);
  for (std::size_t k = 0; k < cells; ++k) sun_cache[k].store(0, std::memory_order_relaxed);
  pose.x_m = c.platform.start_x_m;
  pose.y_m = c.platform.start_y_m;
  pose.heading_rad = c.platform.start_heading_deg * core::kDegToRad;
  forward_m_s = c.platform.speed_m_s;
  exposure_s = c.sensor.camera.exposure_s;
  gain = c.sensor.camera.gain;
  const double sun_on_ground =
      c.lighting.sun.irradiance_w_m2 * std::sin(c.lighting.sun.elevation_deg * core::kDegToRad);
  camera.SetWhiteBalance(sun_on_ground, c.lighting.sky.irradiance_w_m2);
  camera_open.SetWhiteBalance(sun_on_ground, c.lighting.sky.irradiance_w_m2);
  std::mt19937_64 vib = MakeStream(s, Stream::kPlatformVibration);
  std::uniform_real_distribution<double> phase(0.0, 2 * core::kPi);
  vibration_phase = phase(vib);
  vibration_roll_phase = phase(vib);
  SetFootprint();
}

// One frame: advance the platform, render the exposure, expose, record the truth.
bool Simulator::Impl::Capture(core::Frame& frame) {
  const CameraConfig& cc = config.sensor.camera;
  const double fps = cc.fps;
  // The platform stops at the terrain's edge: a step that would carry a front wheel or a
  // stripe's centre off the terrain is not taken and the head has no more frames (a
  // robot that starts off the terrain is not held back).
  if (frame_index == 0) started_off_terrain = !FootprintOnTerrain(pose);
  if (frame_index > 0) {
    const core::Pose2 next = Advance(pose, 1.0 / fps);
    if (FootprintOnTerrain(pose) && !FootprintOnTerrain(next)) {
      stopped_at_edge = true;
      forward_m_s = turn_rad_s = 0.0;
      return false;
    }
    pose = next;
  }
  const double t = frame_index / fps;
  const Vector3d jitter = DrawJitter();
  MeterExposure();
  RenderExposure(t, jitter);
  SettleExposure(t, jitter);
  ExposeFrame(frame);

  truth.pose = pose;
  truth.time_s = t;
  truth.exposure_s = exposure_s;
  truth.gain = gain;
  truth.distance_m += frame_index > 0 ? std::abs(forward_m_s) / fps : 0.0;
  StripeRows();
  TrueShift();

  frame.index = frame_index;
  frame.time_s = t;
  frame.laser_on = laser_on;
  frame.pan_rad = pan_rad;
  frame.tilt_rad = tilt_rad;
  frame.exposure_s = exposure_s;
  frame.gain = gain;
  frame.laser_power_mw = config.sensor.laser.power_mw * laser_power;
  frame.pixel_format = config.sensor.camera.pixel_format;
  if (last_metering) frame.stripe_contrast = last_metering->stripe_contrast;
  ++frame_index;
  return true;
}

Simulator::Simulator(std::shared_ptr<const World> world, const SimConfig& config,
                     const core::Calibration& calibration, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(std::move(world), config, calibration, seed)) {}
Simulator::~Simulator() = default;

bool Simulator::Capture(core::Frame& frame) { return impl_->Capture(frame); }

core::Status Simulator::SetLaser(bool on) {
  impl_->laser_on = on;
  return core::Status::Ok();
}

core::Status Simulator::SetPanTilt(double pan_rad, double tilt_rad) {
  impl_->pan_rad = pan_rad;
  impl_->tilt_rad = tilt_rad;
  return core::Status::Ok();
}

const core::Calibration& Simulator::calibration() const { return impl_->calibration; }

core::Status Simulator::SetVelocity(double forward_m_s, double turn_rad_s) {
  impl_->forward_m_s = forward_m_s;
  impl_->turn_rad_s = turn_rad_s;
  return core::Status::Ok();
}

std::optional<core::Pose2> Simulator::Odometry() const { return impl_->pose; }

void Simulator::SetPose(const core::Pose2& pose) {
  impl_->pose = pose;
  impl_->have_previous_centre = false;
}

const GroundTruth& Simulator::truth() const { return impl_->truth; }

bool Simulator::stopped_at_terrain_edge() const { return impl_->stopped_at_edge; }
bool Simulator::started_off_terrain() const { return impl_->started_off_terrain; }
Eigen::Vector2d Simulator::footprint_reach_m() const {
  Eigen::Vector2d reach(0.0, 0.0);
  for (const Eigen::Vector2d& q : impl_->footprint_robot)
    reach = reach.cwiseMax(Eigen::Vector2d(q.x(), std::abs(q.y())));
  return reach;
}

void Simulator::TrueProfile(int stripe, const std::vector<double>& lateral_m,
                            std::vector<double>& height_m) const {
  impl_->TrueProfile(stripe, lateral_m, height_m);
}

}  // namespace roughscan::sim
