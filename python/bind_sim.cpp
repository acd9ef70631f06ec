// roughscan.Frame and roughscan.Simulator: frames from the simulator (sim::Simulator via the
// run verb's backend), each with its ground truth as numpy arrays.
#include <memory>

#include <pybind11/stl.h>

#include "app/backend.hpp"
#include "core/base/surface_class.hpp"
#include "python/bindings.hpp"
#include "python/frame_handle.hpp"
#include "python/scenario_handle.hpp"

namespace roughscan::python {

namespace {

// The run verb's backend for a scenario whose backend is the simulator, driving at the
// scenario's speed as `roughscan run` does.
struct SimulatorHandle {
  std::shared_ptr<const app::Scenario> scenario;
  core::Calibration calibration;
  app::Backend backend;
};

SimulatorHandle MakeSimulator(const ScenarioHandle& s) {
  if (s.scenario->backend != "sim")
    throw py::value_error("Simulator: the scenario's backend is '" + s.scenario->backend +
                          "', not 'sim'");
  SimulatorHandle h{s.scenario, {}, {}};
  py::gil_scoped_release release;
  h.calibration = app::CalibrationFor(*s.scenario);
  h.backend = app::MakeBackend(*s.scenario, h.calibration);
  if (h.backend.platform) h.backend.platform->SetVelocity(s.scenario->platform.speed_m_s, 0.0);
  return h;
}

// The truth of the frame just rendered, copied (the simulator reuses its buffers).
py::dict TruthDict(const sim::GroundTruth& t) {
  py::dict d;
  d["depth_m"] = MatView(t.depth_m.clone());
  d["labels"] = MatView(t.labels.clone());
  py::list stripes;
  for (const sim::StripeTruth& s : t.stripes) {
    py::dict sd;
    sd["lateral_m"] = ArrayOf(s.lateral_m);
    sd["height_m"] = ArrayOf(s.height_m);
    sd["col_px"] = ArrayOf(s.col_px);
    sd["lit"] = py::array_t<bool>(ArrayOf(s.lit));
    sd["visible"] = py::array_t<bool>(ArrayOf(s.visible));
    stripes.append(sd);
  }
  d["stripes"] = stripes;
  d["time_s"] = t.time_s;
  d["exposure_s"] = t.exposure_s;
  d["pose"] = py::make_tuple(t.pose.x_m, t.pose.y_m, t.pose.heading_rad);
  d["true_shift_px"] = t.true_shift_px;
  d["class_under_stripe"] = std::string(core::SurfaceClassName(t.class_under_stripe));
  d["distance_m"] = t.distance_m;
  return d;
}

// Simulator.capture: one frame (a new image buffer each time, so earlier frames' arrays
// stay valid) with its truth; None when the simulator has no more frames.
py::object Capture(SimulatorHandle& h) {
  FrameHandle f;
  bool ok = false;
  {
    py::gil_scoped_release release;
    ok = h.backend.head->Capture(f.frame);
  }
  if (!ok) return py::none();
  f.owner = py::none();
  f.truth = h.backend.simulator ? py::object(TruthDict(h.backend.simulator->truth())) : py::none();
  return py::cast(std::move(f));
}

// Frame(image, ...): a frame over a numpy H x W x 3 uint8 BGR array, without copying it.
FrameHandle MakeFrame(const py::array& image, std::int64_t index, double time_s, bool laser_on,
                      double pan_rad, double tilt_rad, double exposure_s, double gain) {
  FrameHandle f;
  f.frame.bgr = MatOf(image, "image");
  if (f.frame.bgr.type() != CV_8UC3)
    throw py::value_error(
        "image: a frame is an H x W x 3 uint8 array (BGR), got another shape or type");
  f.frame.index = index;
  f.frame.time_s = time_s;
  f.frame.laser_on = laser_on;
  f.frame.pan_rad = pan_rad;
  f.frame.tilt_rad = tilt_rad;
  // The exposure the frame was taken at (0: unknown), so that the pipeline can scale the
  // previous frame to this one's exposure as it does for a camera's frames.
  if (!(exposure_s >= 0.0)) throw py::value_error("exposure_s: must be >= 0 (0: unknown)");
  if (!(gain > 0.0)) throw py::value_error("gain: must be > 0");
  f.frame.exposure_s = exposure_s;
  f.frame.gain = gain;
  f.owner = image;
  f.truth = py::none();
  return f;
}

}  // namespace

void BindSim(py::module_& m) {
  py::class_<FrameHandle>(m, "Frame", "One camera frame and the head's state when it was taken.")
      .def(py::init(&MakeFrame), py::arg("image"), py::arg("index") = 0, py::arg("time_s") = 0.0,
           py::arg("laser_on") = true, py::arg("pan_rad") = 0.0, py::arg("tilt_rad") = 0.0,
           py::arg("exposure_s") = 0.0, py::arg("gain") = 1.0,
           "A frame over `image` (H x W x 3 uint8, BGR), which is used in place, not copied; "
           "`exposure_s` (0: unknown) and `gain` are the camera's settings for it.")
      .def_property_readonly(
          "image",
          [](const FrameHandle& f) -> py::object {
            // A frame made from an array is that array; a captured one a view of its buffer.
            if (!f.owner.is_none()) return f.owner;
            return MatView(f.frame.bgr);
          },
          "The pixels, H x W x 3 uint8 in BGR order (a view, no copy; image[..., ::-1] is RGB).")
      .def_property_readonly("index", [](const FrameHandle& f) { return f.frame.index; })
      .def_property_readonly("time_s", [](const FrameHandle& f) { return f.frame.time_s; })
      .def_property_readonly("laser_on", [](const FrameHandle& f) { return f.frame.laser_on; })
      .def_property_readonly("pan_rad", [](const FrameHandle& f) { return f.frame.pan_rad; })
      .def_property_readonly("tilt_rad", [](const FrameHandle& f) { return f.frame.tilt_rad; })
      .def_property_readonly("exposure_s", [](const FrameHandle& f) { return f.frame.exposure_s; })
      .def_property_readonly("gain", [](const FrameHandle& f) { return f.frame.gain; })
      .def_property_readonly(
          "truth", [](const FrameHandle& f) { return f.truth; },
          R"(The simulator's truth for this frame (None for other frames): a dict with depth_m
(H x W float32, inf where the ray misses), labels (H x W uint8 surface classes), stripes (per
laser: lateral_m, height_m, col_px per image row, NaN where none; lit, visible), time_s,
exposure_s, pose (x_m, y_m, heading_rad), true_shift_px, class_under_stripe, distance_m.)");

  py::class_<SimulatorHandle>(m, "Simulator",
                              "The simulated robot and head of a scenario (backend: sim).")
      .def(py::init(&MakeSimulator), py::arg("scenario"),
           "Builds the scenario's world and head and drives at platform.speed_m_s.")
      .def("capture", &Capture,
           "Renders the next frame; returns a Frame with .truth, or None at the end.")
      .def(
          "set_pan_tilt",
          [](SimulatorHandle& h, double pan_rad, double tilt_rad) {
            const core::Status s = h.backend.head->SetPanTilt(pan_rad, tilt_rad);
            if (!s.ok) throw py::value_error("set_pan_tilt: " + s.message);
          },
          py::arg("pan_rad"), py::arg("tilt_rad"))
      .def(
          "set_laser",
          [](SimulatorHandle& h, bool on) {
            const core::Status s = h.backend.head->SetLaser(on);
            if (!s.ok) throw py::value_error("set_laser: " + s.message);
          },
          py::arg("on"))
      .def(
          "set_velocity",
          [](SimulatorHandle& h, double forward_m_s, double turn_rad_s) {
            const core::Status s = h.backend.platform->SetVelocity(forward_m_s, turn_rad_s);
            if (!s.ok) throw py::value_error("set_velocity: " + s.message);
          },
          py::arg("forward_m_s"), py::arg("turn_rad_s") = 0.0)
      .def(
          "true_profile",
          [](const SimulatorHandle& h, int stripe, const std::vector<double>& lateral_m) {
            std::vector<double> height;
            if (stripe < 0 || stripe >= static_cast<int>(h.calibration.lasers.size()))
              throw py::value_error("true_profile: stripe " + std::to_string(stripe) +
                                    " out of range");
            {
              py::gil_scoped_release release;
              h.backend.simulator->TrueProfile(stripe, lateral_m, height);
            }
            return ArrayOf(height);
          },
          py::arg("stripe"), py::arg("lateral_m"),
          "True surface height under laser `stripe` at robot-frame lateral positions, for the "
          "last frame's pose (NaN where no laser ray reaches).");
}

}  // namespace roughscan::python
