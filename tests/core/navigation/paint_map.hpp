// Test helper: a traversability map painted cell by cell from a function of the world point.
#pragma once

#include <cmath>
#include <functional>

#include "core/navigation/traversability_map.hpp"

namespace roughscan::core::test {

// The map over [x0, x1] x [y0, y1] at 5 cm; each cell takes f(x, y) as a measurement (NaN
// leaves it unseen).
inline TraversabilityMap PaintMap(double x0, double y0, double x1, double y1,
                                  const std::function<double(double, double)>& f) {
  TraversabilityMap map(x0, y0, x1, y1, {.resolution_m = 0.05});
  for (int iy = 0; iy < map.height(); ++iy)
    for (int ix = 0; ix < map.width(); ++ix) {
      const Eigen::Vector2d c = map.CellCentre(ix, iy);
      const double t = f(c.x(), c.y());
      if (!std::isnan(t)) map.ObserveMeasured(c, 0.0, 0.0, t);
    }
  return map;
}

}  // namespace roughscan::core::test
