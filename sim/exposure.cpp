// The simulator's side of the camera's exposure: metering the last frame, settling the
// controller on the first scene, and exposing the frame's electron rates into DN. The
// controller itself is core's (core/measure/exposure_control.hpp), the same the real
// camera runs.
#include "sim/detail/simulator_impl.hpp"
#include "sim/random_streams.hpp"

namespace roughscan::sim {

// Exposure for this frame from the last frame's metering (the head's exposure loop).
void Simulator::Impl::MeterExposure() {
  if (last_metering)
    SetExposure(exposure_loop.Update(*last_metering, {exposure_s, gain, laser_power}));
}

void Simulator::Impl::SetExposure(const core::ExposureSetting& setting) {
  exposure_s = setting.exposure_s;
  gain = setting.gain;
  laser_power = setting.laser_power;
}

// Before the first frame the controller has had time to settle (the camera runs
// before the robot starts): iterate it on this scene, and render again at the settled
// exposure when motion blur depends on it, or at the settled laser power (the rates hold
// the laser's light: up to kSettleRenders renders).
void Simulator::Impl::SettleExposure(double t, const Vector3d& jitter) {
  const CameraConfig& cc = config.sensor.camera;
  const double highlight_fraction = cc.exposure_control.max_saturated;
  if (!cc.exposure_control.enabled || last_metering) return;
  for (int render = 0; render < kSettleRenders; ++render) {
    const double e0 = exposure_s, p0 = laser_power;
    for (int i = 0; i < kSettleFrames && laser_power == p0; ++i) {
      core::ExposureMeasurement m = camera.PredictedMeasurement(rate, width(), height(), exposure_s,
                                                                gain, highlight_fraction);
      m.laser_on = laser_on;
      SetExposure(exposure_loop.Update(m, {exposure_s, gain, laser_power}));
    }
    const bool blur = cc.motion_blur_samples > 1 && exposure_s != e0;
    if (!blur && laser_power == p0) return;
    RenderExposure(t, jitter);
  }
}

// The frame's image from the rates at this exposure and gain (with the frame's noise
// stream), and the measurement the controller meters for the next frame.
void Simulator::Impl::ExposeFrame(core::Frame& frame) {
  const CameraConfig& cc = config.sensor.camera;
  camera.Expose(rate, width(), height(), exposure_s, gain,
                StreamSeed(seed, Stream::kSensorNoise, frame_index), frame.bgr);
  if (cc.exposure_control.enabled) {
    last_metering = camera.Meter(frame.bgr, cc.exposure_control.max_saturated);
    last_metering->laser_on = laser_on;
  }
}

}  // namespace roughscan::sim
