#include "core/measure/processing_config.hpp"

#include <algorithm>
#include <cstdio>

namespace roughscan::core {

void ProcessingConfig::Validate() const {
  for (std::size_t i = 1; i < scales_m.size(); ++i)
    if (!(scales_m[i] > scales_m[i - 1]))
      throw ConfigError("processing.scales_m", "must be strictly increasing");
  if (stripe_window != "auto") {
    int x = 0, y = 0, w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(stripe_window.c_str(), "%d,%d,%d,%d%c", &x, &y, &w, &h, &tail) != 4 || x < 0 ||
        y < 0 || w < 3 || h < 1)
      throw ConfigError(
          "processing.stripe_window",
          "must be 'auto' or 'x,y,w,h' with x,y >= 0, w >= 3, h >= 1, got '" + stripe_window + "'");
  }
}

}  // namespace roughscan::core
