// The simulator's side of the camera's exposure: metering the last frame, settling the
// controller on the first scene, and exposing the frame's electron rates into DN. The
// controller itself is CameraModel's (sim/camera_model.hpp).
#include "sim/detail/simulator_impl.hpp"
#include "sim/random_streams.hpp"

namespace roughscan::sim {

// Exposure for this frame from the last frame's level (the camera's controller).
void Simulator::Impl::MeterExposure() {
  const CameraConfig& cc = config.sensor.camera;
  const double fps = cc.fps;
  if (cc.auto_exposure && metered_mean_dn >= 0)
    camera.UpdateExposure(metered_mean_dn, fps, exposure_s, gain);
}

// Before the first frame the controller has had time to settle (the camera runs
// before the robot starts): iterate it on this scene, and render again at the settled
// exposure when motion blur depends on it.
void Simulator::Impl::SettleExposure(double t, const Vector3d& jitter) {
  const CameraConfig& cc = config.sensor.camera;
  const double fps = cc.fps;
  if (cc.auto_exposure && metered_mean_dn < 0) {
    const double e0 = exposure_s;
    for (int i = 0; i < 40; ++i)
      camera.UpdateExposure(camera.PredictedMeanDn(rate, exposure_s, gain), fps, exposure_s, gain);
    if (cc.motion_blur_samples > 1 && exposure_s != e0) RenderExposure(t, jitter);
  }
}

// The frame's image from the rates at this exposure and gain (with the frame's noise
// stream), and the level the controller meters for the next frame.
void Simulator::Impl::ExposeFrame(core::Frame& frame) {
  camera.Expose(rate, width(), height(), exposure_s, gain,
                StreamSeed(seed, Stream::kSensorNoise, frame_index), frame.bgr);
  metered_mean_dn = camera.MeteredMeanDn(frame.bgr);
}

}  // namespace roughscan::sim
