// The Python side's handle of a loaded scenario: immutable and shared, so a Simulator or
// Pipeline made from it can keep it alive.
#pragma once

#include <memory>

#include "app/scenario.hpp"

namespace roughscan::python {

struct ScenarioHandle {
  std::shared_ptr<const app::Scenario> scenario;
};

}  // namespace roughscan::python
