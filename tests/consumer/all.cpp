// Links the installed simulator and hardware libraries (static: their private
// dependencies come through the package's find_dependency calls): builds a small world
// and asks the replay backend for a recording that does not exist.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "hw/replay.hpp"
#include "sim/simulator.hpp"

int main() {
  roughscan::sim::TerrainConfig terrain;
  terrain.size_m = {0.2, 0.2};
  terrain.resolution_m = 0.002;
  const auto world = roughscan::sim::World::Build(terrain, 1);
  const bool sim_ok = std::isfinite(world->HeightAt(0.1, 0.0));
  bool hw_ok = false;
  try {
    roughscan::hw::Replay replay("/nonexistent/roughscan-recording");
  } catch (const std::runtime_error&) {
    hw_ok = true;
  }
  std::printf("%s\n", sim_ok && hw_ok ? "ok" : "wrong");
  return sim_ok && hw_ok ? 0 : 1;
}
