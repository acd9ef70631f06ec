// The module roughscan._core (docs/python.md): exceptions, the numpy/OpenCV views, and the
// registration of each part (python/bind_*.cpp).
#include <pybind11/pybind11.h>

#include "app/verbs.hpp"
#include "core/base/config_schema.hpp"
#include "python/bindings.hpp"

namespace roughscan::python {

py::array MatView(const cv::Mat& mat) {
  // The capsule owns a cv::Mat header sharing the buffer: the pixels live while the array does.
  auto* owner = new cv::Mat(mat);
  py::capsule base(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  py::dtype dtype;
  switch (mat.depth()) {
    case CV_8U:
      dtype = py::dtype::of<std::uint8_t>();
      break;
    case CV_16U:
      dtype = py::dtype::of<std::uint16_t>();
      break;
    case CV_32F:
      dtype = py::dtype::of<float>();
      break;
    case CV_64F:
      dtype = py::dtype::of<double>();
      break;
    default:
      throw std::logic_error("MatView: unsupported matrix depth");
  }
  const py::ssize_t elem = static_cast<py::ssize_t>(mat.elemSize1());
  const py::ssize_t step = static_cast<py::ssize_t>(mat.step[0]);
  if (mat.channels() == 1)
    return py::array(dtype, {mat.rows, mat.cols}, {step, elem * 1}, mat.data, base);
  const py::ssize_t c = mat.channels();
  return py::array(dtype,
                   {static_cast<py::ssize_t>(mat.rows), static_cast<py::ssize_t>(mat.cols), c},
                   {step, elem * c, elem}, mat.data, base);
}

cv::Mat MatOf(const py::array& array, const std::string& what) {
  // Element type and shape.
  int depth = -1;
  if (array.dtype().is(py::dtype::of<std::uint8_t>())) depth = CV_8U;
  if (array.dtype().is(py::dtype::of<std::uint16_t>())) depth = CV_16U;
  if (array.dtype().is(py::dtype::of<float>())) depth = CV_32F;
  if (depth < 0)
    throw py::value_error(what + ": array dtype must be uint8, uint16 or float32, got " +
                          py::str(array.dtype()).cast<std::string>());
  const int channels = array.ndim() == 3 ? static_cast<int>(array.shape(2)) : 1;
  if ((array.ndim() != 2 && array.ndim() != 3) || channels < 1 || channels > 4)
    throw py::value_error(what + ": array must be H x W or H x W x C (C <= 4), got " +
                          std::to_string(array.ndim()) + " dimension(s)");
  // Pixels of a row next to each other (channel stride = element, column stride = pixel);
  // rows may be apart by any positive step (a crop of a larger image).
  const py::ssize_t elem = array.itemsize();
  const bool packed = (channels == 1 || array.strides(2) == elem) &&
                      array.strides(1) == elem * channels &&
                      array.strides(0) >= elem * channels * array.shape(1);
  if (!packed)
    throw py::value_error(what + ": array rows must be contiguous (use numpy.ascontiguousarray)");
  return cv::Mat(static_cast<int>(array.shape(0)), static_cast<int>(array.shape(1)),
                 CV_MAKETYPE(depth, channels), const_cast<void*>(array.data()),
                 static_cast<std::size_t>(array.strides(0)));
}

}  // namespace roughscan::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace roughscan;
  m.doc() =
      "roughscan's C++ core: multiscale roughness, stripe extraction, scenarios, the simulator, "
      "the measuring pipeline and whole runs (docs/python.md).";
  // C++ errors as Python exceptions with the same one-line message: a missing file
  // FileNotFoundError, other bad input (the CLI's exit 2) ValueError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const app::MissingFileError& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    } catch (const app::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const core::ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  python::BindAnalyze(m);
  python::BindScenario(m);
  python::BindSim(m);
  python::BindPipeline(m);
}
