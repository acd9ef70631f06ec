// Shared pieces of the Python module (python/module.cpp and python/bind_*.cpp): JSON to
// Python objects, numpy views of OpenCV matrices, and each part's registration function.
#pragma once

#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace roughscan::python {

namespace py = pybind11;

// A JSON document (nlohmann::json or ordered_json) as Python dict/list/str/float/int/bool/
// None, keys in the document's order.
template <class J>
py::object ToPython(const J& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = ToPython(it.value());
      return d;
    }
    case nlohmann::json::value_t::array: {
      py::list l(j.size());
      for (std::size_t i = 0; i < j.size(); ++i) l[i] = ToPython(j[i]);
      return l;
    }
    case nlohmann::json::value_t::string:
      return py::str(j.template get_ref<const std::string&>());
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.template get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.template get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.template get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.template get<double>());
    default:
      return py::none();
  }
}

// A numpy array over the pixels of `mat` without copying: the array keeps a reference to
// the matrix's buffer (cv::Mat reference count) through its base capsule. Shape H x W or
// H x W x C; strides from the matrix (a window of a larger image stays a view).
py::array MatView(const cv::Mat& mat);

// A cv::Mat header over the buffer of a 2-D (H x W) or 3-D (H x W x C, C <= 4) numpy array of
// uint8, uint16 or float32 whose rows are contiguous (any row stride); no copy. Throws
// ValueError naming `what` for another layout or type. The array must outlive the header.
cv::Mat MatOf(const py::array& array, const std::string& what);

// A copy of a std::vector as a new 1-D numpy array.
template <class T>
py::array_t<T> ArrayOf(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

void BindAnalyze(py::module_& m);
void BindScenario(py::module_& m);
void BindSim(py::module_& m);
void BindPipeline(py::module_& m);

}  // namespace roughscan::python
