// roughscan.Pipeline: core::RoughnessPipeline stepped from Python, its result as numpy
// arrays, and the pipeline's own stages (extraction, triangulation, multiscale variance)
// callable one by one so Python can replace any of them.
#include <chrono>
#include <memory>

#include <pybind11/stl.h>

#include "app/backend.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/pipeline.hpp"
#include "core/measure/stripe_extractor.hpp"
#include "core/measure/triangulation.hpp"
#include "python/bindings.hpp"
#include "python/frame_handle.hpp"
#include "python/scenario_handle.hpp"

namespace roughscan::python {

namespace {

constexpr const char* kStageNames[] = {"motion",        "difference", "extraction",
                                       "triangulation", "multiscale", "average"};
static_assert(std::size(kStageNames) == static_cast<int>(core::Stage::kCount));

// One stripe's profile of a result (copies of the pipeline's per-row arrays).
struct ProfileHandle {
  py::array row, col_px, confidence, lateral_m, height_m;
};

// What one Step returned, copied into numpy arrays (the pipeline reuses its buffers).
struct ResultHandle {
  std::int64_t frame_index = 0;
  bool has_measurement = false, first_of_chain = false;
  double motion_px = 0.0, motion_rows_px = 0.0;
  py::tuple ground_motion_m;
  std::vector<ProfileHandle> profiles;
  py::array instant_variance_m2, average_variance_m2;
  py::dict stage_ms;
  py::object difference;  // list of arrays (debug_view) or None
};

struct PipelineHandle {
  std::shared_ptr<const app::Scenario> scenario;
  core::Calibration calibration;
  std::unique_ptr<core::RoughnessPipeline> pipeline;
  std::vector<core::Triangulator> triangulators;  // one per stripe, pan = tilt = 0
  std::unique_ptr<core::MultiscaleVariance> variance;
};

// The scenario's processing on the geometry `roughscan run` measures the simulator's
// frames with (the scenario's calibration).
std::unique_ptr<PipelineHandle> MakePipeline(const ScenarioHandle& s, bool debug_view) {
  auto h = std::make_unique<PipelineHandle>();
  h->scenario = s.scenario;
  h->calibration = app::CalibrationFor(*s.scenario);
  const core::ProcessingConfig& pc = s.scenario->processing;
  h->pipeline = std::make_unique<core::RoughnessPipeline>(h->calibration, pc,
                                                          core::PipelineOptions{debug_view});
  for (int p = 0; p < static_cast<int>(h->calibration.lasers.size()); ++p)
    h->triangulators.emplace_back(h->calibration, p, pc.triangulation);
  h->variance =
      std::make_unique<core::MultiscaleVariance>(pc.scales_m, pc.detrend, pc.window_variance);
  return h;
}

ResultHandle ToResult(const core::FrameResult& r) {
  ResultHandle out;
  out.frame_index = r.frame_index;
  out.has_measurement = r.has_measurement;
  out.first_of_chain = r.first_of_chain;
  out.motion_px = r.motion_px;
  out.motion_rows_px = r.motion_rows_px;
  out.ground_motion_m = py::make_tuple(r.ground_motion_m[0], r.ground_motion_m[1]);
  for (const core::Profile& p : r.profiles)
    out.profiles.push_back({ArrayOf(p.row), ArrayOf(p.col_px), ArrayOf(p.confidence),
                            ArrayOf(p.lateral_m), ArrayOf(p.height_m)});
  out.instant_variance_m2 = ArrayOf(r.instant_variance_m2);
  out.average_variance_m2 = ArrayOf(r.average_variance_m2);
  for (int s = 0; s < static_cast<int>(core::Stage::kCount); ++s)
    out.stage_ms[kStageNames[s]] = r.stage_ms[s];
  out.difference = py::none();
  if (r.debug) {
    py::list diffs;
    for (const cv::Mat& d : r.debug->difference) diffs.append(MatView(d.clone()));
    out.difference = diffs;
  }
  return out;
}

ResultHandle Step(PipelineHandle& h, const FrameHandle& f) {
  const core::FrameResult* r = nullptr;
  {
    py::gil_scoped_release release;
    r = &h.pipeline->Step(f.frame);
  }
  return ToResult(*r);
}

// Wall time of `repeats` Steps over `frames` in turn, in C++ with no Python in the loop:
// the baseline of the Python per-call overhead (bench/python_benchmark.py).
double TimeSteps(PipelineHandle& h, const std::vector<const FrameHandle*>& frames, int repeats) {
  if (frames.empty()) throw py::value_error("_time_steps: no frames");
  py::gil_scoped_release release;
  core::Frame frame;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) {
    const core::Frame& src = frames[i % frames.size()]->frame;
    frame.bgr = src.bgr;
    frame.index = i;
    h.pipeline->Step(frame);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Pipeline.triangulate: the triangulation stage on rows and columns Python chose.
py::tuple Triangulate(const PipelineHandle& h, int stripe,
                      const py::array_t<int, py::array::forcecast>& rows,
                      const py::array_t<double, py::array::forcecast>& col_px, double pan_rad,
                      double tilt_rad) {
  if (stripe < 0 || stripe >= static_cast<int>(h.triangulators.size()))
    throw py::value_error("triangulate: stripe " + std::to_string(stripe) + " out of range (" +
                          std::to_string(h.triangulators.size()) + " stripes)");
  if (rows.ndim() != 1 || col_px.ndim() != 1 || rows.shape(0) != col_px.shape(0))
    throw py::value_error("triangulate: rows and col_px must be 1-D arrays of the same length");
  const int height = h.calibration.camera.height_px;
  const py::ssize_t n = rows.shape(0);
  py::array_t<double> lateral(n), z(n);
  const int* r = rows.data();
  const double* c = col_px.data();
  double* lat = lateral.mutable_data();
  double* hz = z.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i)
    if (r[i] < 0 || r[i] >= height)
      throw py::value_error("triangulate: row " + std::to_string(r[i]) + " outside the image (0.." +
                            std::to_string(height - 1) + ")");
  {
    py::gil_scoped_release release;
    // At the measuring pose the pipeline's own triangulators; elsewhere one for the pose.
    std::optional<core::Triangulator> posed;
    if (pan_rad != 0.0 || tilt_rad != 0.0)
      posed.emplace(h.calibration, stripe, h.scenario->processing.triangulation, pan_rad, tilt_rad);
    const core::Triangulator& t = posed ? *posed : h.triangulators[stripe];
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (py::ssize_t i = 0; i < n; ++i) {
      lat[i] = hz[i] = nan;
      if (std::isfinite(c[i])) t.ToRobot(r[i], c[i], lat[i], hz[i]);
    }
  }
  return py::make_tuple(lateral, z);
}

}  // namespace

void BindPipeline(py::module_& m) {
  py::class_<ProfileHandle>(m, "Profile", "One stripe's profile (per image row of its window).")
      .def_readonly("row", &ProfileHandle::row, "image row (int32)")
      .def_readonly("col_px", &ProfileHandle::col_px, "stripe column, sub-pixel (NaN: none)")
      .def_readonly("confidence", &ProfileHandle::confidence, "0..1 (float32)")
      .def_readonly("lateral_m", &ProfileHandle::lateral_m, "robot y of the lit point (NaN: none)")
      .def_readonly("height_m", &ProfileHandle::height_m, "robot z of the lit point (NaN: none)");

  py::class_<ResultHandle>(m, "Result", "What Pipeline.step measured on one frame.")
      .def_readonly("frame_index", &ResultHandle::frame_index)
      .def_readonly("has_measurement", &ResultHandle::has_measurement,
                    "False on the first frame of a chain or without a usable stripe")
      .def_readonly("first_of_chain", &ResultHandle::first_of_chain)
      .def_readonly("motion_px", &ResultHandle::motion_px,
                    "measured image shift of the ground (columns; NaN when unknown)")
      .def_readonly("motion_rows_px", &ResultHandle::motion_rows_px)
      .def_readonly("ground_motion_m", &ResultHandle::ground_motion_m)
      .def_readonly("profiles", &ResultHandle::profiles, "one Profile per laser stripe")
      .def_readonly("instant_variance_m2", &ResultHandle::instant_variance_m2,
                    "this frame's variance per scale (NaN where none)")
      .def_readonly("average_variance_m2", &ResultHandle::average_variance_m2,
                    "running average over the last K measured frames, per scale")
      .def_readonly("stage_ms", &ResultHandle::stage_ms,
                    "wall time per stage: motion, difference, extraction, triangulation, "
                    "multiscale, average")
      .def_readonly("difference", &ResultHandle::difference,
                    "per stripe window the difference image the extractor searched (uint16, "
                    "8.8 fixed point; Pipeline(..., debug_view=True) only, else None)");

  py::class_<PipelineHandle>(m, "Pipeline",
                             "The measuring core (core::RoughnessPipeline) with a scenario's "
                             "processing and calibration.")
      .def(py::init(&MakePipeline), py::arg("scenario"), py::arg("debug_view") = false,
           "debug_view=True also returns the difference images (Result.difference).")
      .def("step", &Step, py::arg("frame"),
           "Processes one Frame; returns a Result. The GIL is released while it runs.")
      .def(
          "reset", [](PipelineHandle& h) { h.pipeline->Reset(); },
          "Forgets the previous frame and the running average.")
      .def_property_readonly(
          "stripe_windows",
          [](const PipelineHandle& h) {
            std::vector<std::tuple<int, int, int, int>> out;
            for (const cv::Rect& w : h.pipeline->stripe_windows())
              out.emplace_back(w.x, w.y, w.width, w.height);
            return out;
          },
          "(x, y, w, h) of each stripe's search window in the image")
      .def_property_readonly(
          "scales_m", [](const PipelineHandle& h) { return h.scenario->processing.scales_m; })
      .def(
          "extract",
          [](const PipelineHandle& h, const py::array& difference, int stripe) {
            const auto& windows = h.pipeline->stripe_windows();
            if (stripe < 0 || stripe >= static_cast<int>(windows.size()))
              throw py::value_error("extract: stripe " + std::to_string(stripe) + " out of range");
            const auto& pc = h.scenario->processing;
            return py::module_::import("roughscan._core")
                .attr("extract_stripe_rows")(difference, windows[stripe].x,
                                             std::string(core::ChoiceName(pc.extraction)), 4,
                                             pc.reject_weak_rows, pc.weak_row_confidence);
          },
          py::arg("difference"), py::arg("stripe") = 0,
          "The extraction stage with the scenario's options on a difference image of stripe "
          "window `stripe`: (col_px, confidence) per window row.")
      .def("triangulate", &Triangulate, py::arg("stripe"), py::arg("rows"), py::arg("col_px"),
           py::arg("pan_rad") = 0.0, py::arg("tilt_rad") = 0.0,
           "The triangulation stage: (lateral_m, height_m) of stripe columns on image rows "
           "(NaN where the column is NaN or the ray misses the plane).")
      .def(
          "variance",
          [](PipelineHandle& h,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& x,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& z) {
            if (x.ndim() != 1 || z.ndim() != 1 || x.shape(0) != z.shape(0))
              throw py::value_error(
                  "variance: lateral_m and height_m must be 1-D arrays of the same length");
            core::MultiscaleResult r;
            {
              py::gil_scoped_release release;
              h.variance->Compute({x.data(), static_cast<std::size_t>(x.shape(0))},
                                  {z.data(), static_cast<std::size_t>(z.shape(0))}, r);
            }
            return ArrayOf(r.variance_m2);
          },
          py::arg("lateral_m"), py::arg("height_m"),
          "The multiscale stage with the scenario's scales, detrender and window variance: "
          "variance per scale (m^2, NaN where no window) of one profile.")
      .def("_time_steps", &TimeSteps, py::arg("frames"), py::arg("repeats"),
           "Seconds for `repeats` steps over `frames` looped in C++ (benchmark baseline).");
}

}  // namespace roughscan::python
