// The Python side's frame: a core::Frame whose image may be a numpy array's buffer (kept
// alive by `owner`), and the simulator's truth for it when it came from a Simulator.
#pragma once

#include <pybind11/pybind11.h>

#include "core/base/frame.hpp"

namespace roughscan::python {

struct FrameHandle {
  core::Frame frame;
  pybind11::object owner;  // the numpy array frame.bgr points into (None: frame owns it)
  pybind11::object truth;  // dict of the simulator's truth, or None
};

}  // namespace roughscan::python
