// roughscan.analyze, extract_stripe, extract_stripe_rows, MultiscaleVariance and
// RunningAverage: the analyze and stripe verbs' cores and the pipeline's measuring stages,
// on numpy arrays read in place (float64 profiles, uint8/uint16/float32 images).
#include <cmath>
#include <optional>

#include <pybind11/stl.h>

#include "app/verb_analyze.hpp"
#include "app/verb_stripe.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/running_average.hpp"
#include "core/measure/stripe_extractor.hpp"
#include "python/bindings.hpp"

namespace roughscan::python {

namespace {

// A 1-D float64 array read in place when it is contiguous float64; anything else that
// numpy can convert (lists, float32, strided) is converted once.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Throws ValueError unless `array` is one-dimensional.
std::span<const double> SpanOf(const DoubleArray& array, const char* what) {
  if (array.ndim() != 1)
    throw py::value_error(std::string(what) + ": expected a 1-D array, got " +
                          std::to_string(array.ndim()) + " dimensions");
  return {array.data(), static_cast<std::size_t>(array.shape(0))};
}

// The scales of a call: the processing default when none, else each > 0 and increasing.
std::vector<double> ScalesOf(const std::optional<std::vector<double>>& scales_m) {
  if (!scales_m) return {core::kDefaultScalesM.begin(), core::kDefaultScalesM.end()};
  const std::vector<double>& s = *scales_m;
  if (s.empty()) throw py::value_error("scales_m: expected at least one scale (metres)");
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!(s[k] > 0) || !std::isfinite(s[k]))
      throw py::value_error("scales_m: each scale must be a number > 0 (metres), got " +
                            py::str(py::float_(s[k])).cast<std::string>());
    if (k > 0 && !(s[k] > s[k - 1]))
      throw py::value_error("scales_m: scales must be strictly increasing");
  }
  return s;
}

// core::RunningAverage with its number of scales, to check what Python adds.
struct RunningAverageHandle {
  core::RunningAverage average;
  int scales = 0;
};

// The result of one MultiscaleVariance::Compute as a dict of numpy arrays.
py::dict ResultDict(const core::MultiscaleResult& r) {
  py::dict d;
  d["scales_m"] = ArrayOf(r.scales_m);
  d["variance_m2"] = ArrayOf(r.variance_m2);
  d["windows"] = ArrayOf(r.windows);
  d["samples"] = ArrayOf(r.samples);
  d["dx_m"] = r.dx_m;
  return d;
}

// roughscan.analyze: the verb's checks, kernel and JSON, GIL released while computing.
py::object Analyze(const DoubleArray& x, const DoubleArray& z,
                   const std::optional<std::vector<double>>& scales_m, const std::string& detrend,
                   const std::string& name) {
  const auto x_m = SpanOf(x, "x_m");
  const auto z_m = SpanOf(z, "z_m");
  const core::Detrend d = core::ParseChoiceOrThrow<core::Detrend>(detrend, "detrend");
  const std::vector<double> scales = ScalesOf(scales_m);
  // One kernel per thread, kept while the scales and detrender stay the same: its working
  // arrays (about 14 doubles per sample) are then allocated once, not on every call.
  thread_local std::optional<core::MultiscaleVariance> kernel;
  thread_local core::Detrend kernel_detrend = core::Detrend::kLeastSquares;
  if (!kernel || kernel->scales_m() != scales || kernel_detrend != d) {
    kernel.emplace(scales, d);
    kernel_detrend = d;
  }
  nlohmann::json doc;
  {
    py::gil_scoped_release release;
    app::CheckProfileArrays(x_m, z_m, name);
    doc = app::AnalyzeProfile(name, x_m, z_m, *kernel, d);
  }
  return ToPython(doc);
}

// roughscan.extract_stripe: the stripe verb on an image in memory.
py::tuple ExtractStripeImage(const py::array& image, const std::optional<py::array>& background,
                             const std::optional<std::string>& window,
                             const std::string& extraction) {
  const cv::Mat on = MatOf(image, "image");
  std::optional<cv::Mat> off;
  if (background) off = MatOf(*background, "background");
  const core::Extraction kind =
      core::ParseChoiceOrThrow<core::Extraction>(extraction, "extraction");
  app::StripeRows rows;
  {
    py::gil_scoped_release release;
    rows = app::MeasureStripe(on, "image", off ? &*off : nullptr, "background", window.value_or(""),
                              kind);
  }
  py::array_t<int> row(static_cast<py::ssize_t>(rows.col_px.size()));
  for (std::size_t r = 0; r < rows.col_px.size(); ++r)
    row.mutable_data()[r] = rows.first_row + static_cast<int>(r);
  return py::make_tuple(row, ArrayOf(rows.col_px), ArrayOf(rows.confidence));
}

// roughscan.extract_stripe_rows: core::ExtractStripe itself on a difference image (the
// pipeline's extraction stage), read in place.
py::tuple ExtractStripeRows(const py::array& difference, int col_offset,
                            const std::string& extraction, int guard_px, bool reject_weak_rows,
                            double weak_row_confidence) {
  const cv::Mat diff = MatOf(difference, "difference");
  if (diff.channels() != 1 || (diff.depth() != CV_16U && diff.depth() != CV_32F))
    throw py::value_error("difference: expected a 2-D uint16 (8.8 fixed point) or float32 array");
  core::StripeExtractorOptions options;
  options.extraction = core::ParseChoiceOrThrow<core::Extraction>(extraction, "extraction");
  options.guard_px = guard_px;
  options.reject_weak_rows = reject_weak_rows;
  options.weak_row_confidence = weak_row_confidence;
  py::array_t<double> col(diff.rows);
  py::array_t<float> confidence(diff.rows);
  std::span<double> col_span(col.mutable_data(), diff.rows);
  std::span<float> conf_span(confidence.mutable_data(), diff.rows);
  {
    py::gil_scoped_release release;
    core::ExtractStripe(diff, col_offset, options, col_span, conf_span);
  }
  return py::make_tuple(col, confidence);
}

}  // namespace

void BindAnalyze(py::module_& m) {
  m.def("analyze", &Analyze, py::arg("x_m"), py::arg("z_m"), py::arg("scales_m") = py::none(),
        py::arg("detrend") = "ls", py::arg("name") = "array",
        R"(Multiscale detrended roughness of one profile, as `roughscan analyze` computes it.

x_m, z_m: 1-D arrays of the same length (float64 arrays are read in place; NaN marks a
  missing sample); the finite x must be strictly monotonic.
scales_m: window widths in metres, increasing (default: the processing default).
detrend: "ls", "huber", "tukey" or "theil-sen".
name: what the result's "profile" key and error messages call the profile.
Returns the verb's JSON object as a dict: profile, detrend, samples, valid_samples, dx_m,
scales_m, variance_m2, std_m, windows, window_samples (None where a scale has no window).
Raises ValueError with the verb's one-line message for bad input. The GIL is released
while it computes.)");

  m.def("extract_stripe", &ExtractStripeImage, py::arg("image"), py::arg("background") = py::none(),
        py::arg("window") = py::none(), py::arg("extraction") = "cog",
        R"(The laser stripe's column on every row, as `roughscan stripe` finds it.

image: H x W (grey) or H x W x 3/4 (BGR(A), OpenCV's channel order) uint8 or uint16 array,
  read in place when its rows are contiguous.
background: a laser-off image of the same shape and type, or None (then each row's median
  is subtracted).
window: "x,y,w,h" or None for the whole image.
extraction: "max", "parabola", "gaussian", "centroid", "flanks", "cog" (the default, as
  `roughscan stripe`) or "steger".
Returns (rows, col_px, confidence): int32, float64 (NaN where no stripe) and float32 arrays,
one entry per row of the window.)");

  m.def("extract_stripe_rows", &ExtractStripeRows, py::arg("difference"), py::arg("col_offset") = 0,
        py::arg("extraction") = "max", py::arg("guard_px") = 4, py::arg("reject_weak_rows") = false,
        py::arg("weak_row_confidence") = 0.2,
        R"(core::ExtractStripe on a difference image (the pipeline's extraction stage).

difference: 2-D float32 or uint16 (8.8 fixed point, as Result.difference) array, read in
  place; col_offset: image column of its first column.
Returns (col_px, confidence) per row: float64 (NaN where none) and float32.)");

  py::class_<core::MultiscaleVariance>(m, "MultiscaleVariance",
                                       "The multiscale detrended variance (docs/design.md §5).")
      .def(py::init([](const std::optional<std::vector<double>>& scales_m,
                       const std::string& detrend) {
             return core::MultiscaleVariance(
                 ScalesOf(scales_m), core::ParseChoiceOrThrow<core::Detrend>(detrend, "detrend"));
           }),
           py::arg("scales_m") = py::none(), py::arg("detrend") = "ls")
      .def(
          "compute",
          [](core::MultiscaleVariance& self, const DoubleArray& x, const DoubleArray& z) {
            const auto x_m = SpanOf(x, "x_m");
            const auto z_m = SpanOf(z, "z_m");
            if (x_m.size() != z_m.size())
              throw py::value_error("x_m and z_m differ in length: " + std::to_string(x_m.size()) +
                                    " and " + std::to_string(z_m.size()));
            core::MultiscaleResult result;
            {
              py::gil_scoped_release release;
              self.Compute(x_m, z_m, result);
            }
            return ResultDict(result);
          },
          py::arg("x_m"), py::arg("z_m"),
          R"(Variance per scale of a profile (NaN in x or z: missing; x need not be monotonic).
Returns a dict of arrays: scales_m, variance_m2 (NaN where no window), windows, samples,
and dx_m (the median spacing).)")
      .def_property_readonly("scales_m", &core::MultiscaleVariance::scales_m);

  py::class_<RunningAverageHandle>(m, "RunningAverage",
                                   "Running mean of per-frame variances over the last K frames "
                                   "(the pipeline's average stage).")
      .def(py::init([](int frames, int scales) {
             if (frames < 1 || scales < 1)
               throw py::value_error("RunningAverage: frames and scales must be >= 1");
             return RunningAverageHandle{core::RunningAverage(frames, scales), scales};
           }),
           py::arg("frames"), py::arg("scales"))
      .def(
          "add",
          [](RunningAverageHandle& self, const DoubleArray& v) {
            const auto span = SpanOf(v, "variance_m2");
            if (static_cast<int>(span.size()) != self.scales)
              throw py::value_error("RunningAverage.add: expected " + std::to_string(self.scales) +
                                    " variances, got " + std::to_string(span.size()));
            self.average.Add(span);
          },
          py::arg("variance_m2"), "Pushes one frame's variances (NaN entries are skipped).")
      .def(
          "mean",
          [](const RunningAverageHandle& self) {
            py::array_t<double> out(self.scales);
            self.average.Mean(std::span<double>(out.mutable_data(), self.scales));
            return out;
          },
          "Mean per scale over the window (NaN where none was finite).")
      .def("reset", [](RunningAverageHandle& self) { self.average.Reset(); })
      .def_property_readonly("count",
                             [](const RunningAverageHandle& self) { return self.average.count(); });
}

}  // namespace roughscan::python
