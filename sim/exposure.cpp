// The simulator's side of the camera's exposure: metering the last frame, settling the
// controller on the first scene, and exposing the frame's electron rates into DN. The
// controller itself is core's (core/measure/exposure_control.hpp), the same the real
// camera runs.
#include <optional>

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
    // The prediction depends on the rates (fixed within this render), the exposure and
    // the gain only: while the controller holds them, the last one is measured again.
    std::optional<core::ExposureMeasurement> m;
    double m_exposure_s = 0.0, m_gain = 0.0;
    for (int i = 0; i < kSettleFrames && laser_power == p0; ++i) {
      if (!m || exposure_s != m_exposure_s || gain != m_gain) {
        m = ActiveCamera().PredictedMeasurement(rate, width(), height(), exposure_s, gain,
                                                highlight_fraction);
        m->laser_on = laser_on;
        m_exposure_s = exposure_s, m_gain = gain;
      }
      SetExposure(exposure_loop.Update(*m, {exposure_s, gain, laser_power}));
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
  ApplyOptics();
  ActiveCamera().Expose(rate, width(), height(), exposure_s, gain,
                        StreamSeed(seed, Stream::kSensorNoise, frame_index), frame.bgr);
  if (cc.exposure_control.enabled) {
    last_metering = ActiveCamera().Meter(frame.bgr, cc.exposure_control.max_saturated);
    last_metering->laser_on = laser_on;
  }
}

// The lens's defocus on the rates (from the frame's depth map), then the stripe's speckle
// on the laser's share (blurred like the rest): its pattern is new every frame, because the
// ground moves by many grains between frames.
void Simulator::Impl::ApplyOptics() {
  const CameraConfig& cc = config.sensor.camera;
  const double wavelength_m = config.sensor.laser.wavelength_nm * 1e-9;
  if (cc.focus_distance_m > 0) {
    const DefocusLens lens{.focal_m = calibration.camera.fx_px * cc.pixel_pitch_m,
                           .f_number = cc.f_number,
                           .focus_m = cc.focus_distance_m,
                           .wavelength_m = wavelength_m,
                           .pixel_pitch_m = cc.pixel_pitch_m};
    ApplyDefocus(lens, truth.depth_m, width(), height(), rate);
    if (cc.speckle) {
      // The laser share as a 3-channel image, so that one blur serves both.
      std::vector<float> share(3 * laser_rate.size());
      for (std::size_t p = 0; p < laser_rate.size(); ++p) share[3 * p] = laser_rate[p];
      ApplyDefocus(lens, truth.depth_m, width(), height(), share);
      for (std::size_t p = 0; p < laser_rate.size(); ++p) laser_rate[p] = share[3 * p];
    }
  }
  if (cc.speckle) {
    const SpeckleModel model(wavelength_m, cc.f_number, cc.pixel_pitch_m);
    const double* laser_channel = ActiveCamera().rates().laser.data();
    ApplySpeckle(model, cc.pixel_pitch_m, laser_rate, laser_channel, width(), height(),
                 StreamSeed(seed, Stream::kLaserSpeckle, static_cast<std::uint64_t>(frame_index)),
                 rate);
  }
}

}  // namespace roughscan::sim
