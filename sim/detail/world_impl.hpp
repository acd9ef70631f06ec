// World internals shared by world.cpp and simulator.cpp: the Embree device and scene. Not
// installed (sim/detail is excluded), so no Embree type reaches a public header.
#pragma once

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sim/config.hpp"
#include "sim/simulator.hpp"
#include "sim/terrain.hpp"

namespace roughscan::sim {

// RAII Embree device with its error callback set at creation.
class EmbreeDevice {
 public:
  EmbreeDevice();
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;
  RTCDevice get() const { return device_; }

 private:
  RTCDevice device_ = nullptr;
};

struct World::Impl {
  TerrainConfig config;
  Terrain terrain;
  EmbreeDevice device;
  RTCScene scene = nullptr;
  unsigned grid_geometry = RTC_INVALID_GEOMETRY_ID;
  unsigned element_geometry = RTC_INVALID_GEOMETRY_ID;
  std::vector<float> grid_vertices;  // x, y, z per heightfield vertex (+ padding)
  std::vector<RTCGrid> grids;
  std::vector<float> element_vertices;  // padded copy of terrain.elements.vertices

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }

  // Class and linear albedo (R, G, B in [0, 1]) of a hit.
  void Material(unsigned geom_id, unsigned prim_id, float x, float y, core::SurfaceClass* surface,
                float albedo[3]) const {
    if (geom_id == element_geometry) {
      const std::uint8_t* a = &terrain.elements.albedo[3 * static_cast<std::size_t>(prim_id)];
      for (int c = 0; c < 3; ++c) albedo[c] = a[c] * (1.0f / 255.0f);
      *surface = terrain.elements.surface[prim_id];
      return;
    }
    const std::size_t k = CellIndex(x, y);
    const std::uint8_t* a = &terrain.albedo[3 * k];
    for (int c = 0; c < 3; ++c) albedo[c] = a[c] * (1.0f / 255.0f);
    *surface = terrain.surface[k];
  }

  std::size_t CellIndex(double x, double y) const {
    const Heightfield& h = terrain.height;
    const int i = std::clamp(static_cast<int>(std::lround(x / h.cell_m)), 0, h.nx - 1);
    const int j = std::clamp(static_cast<int>(std::lround((y - h.y0_m) / h.cell_m)), 0, h.ny - 1);
    return h.Index(i, j);
  }
};

}  // namespace roughscan::sim
