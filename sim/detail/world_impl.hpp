// World internals shared by world.cpp and simulator.cpp: the ground caster, the Embree
// device and the scene of thin geometry. Not installed (sim/detail is excluded), so no
// Embree type reaches a public header.
#pragma once

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/config.hpp"
#include "sim/heightfield_caster.hpp"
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
  double inv_cell_m = 1.0;  // 1 / terrain.height.cell_m
  // The heightfield (and the ground beyond its edge) is ray cast by HeightfieldCaster;
  // Embree holds only the thin geometry a heightfield cannot (blades, chips, rocks).
  std::unique_ptr<HeightfieldCaster> ground;
  EmbreeDevice device;
  RTCScene scene = nullptr;  // elements and element-tile instances only
  bool has_elements = false;
  unsigned element_geometry = RTC_INVALID_GEOMETRY_ID;
  std::vector<float> element_vertices;  // padded copy of terrain.elements.vertices
  // Element tiles: one scene each, instanced; instance k has geometry id
  // first_instance_geometry + k in `scene`.
  std::vector<RTCScene> tile_scenes;
  std::vector<std::vector<float>> tile_vertices;
  unsigned first_instance_geometry = RTC_INVALID_GEOMETRY_ID;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    for (RTCScene s : tile_scenes) rtcReleaseScene(s);
  }

  // A first hit: on the ground (normal up-facing) or on an element (Embree's ids, normal
  // in the world, either orientation); neither normal is normalised.
  struct SurfaceHit {
    double t = 0.0;
    bool ground = false;
    float normal[3] = {0.0f, 0.0f, 1.0f};
    unsigned geom_id = RTC_INVALID_GEOMETRY_ID, prim_id = 0, inst_id = RTC_INVALID_GEOMETRY_ID;
  };

  // Nearest hit of ground and elements with t in [t_near, t_far] (units of |d|).
  bool FirstHit(const double o[3], const double d[3], double t_near, double t_far,
                SurfaceHit* hit) const;
  // Whether anything lies on the ray with t in [t_near, t_far].
  bool Occluded(const double o[3], const double d[3], double t_near, double t_far) const;

  // Whether (x, y) lies over the heightfield's grid (not the ground beyond its edge).
  bool OverGrid(double x, double y) const {
    const Heightfield& h = terrain.height;
    return x >= 0.0 && x <= h.x_m(h.nx - 1) && y >= h.y0_m && y <= h.y_m(h.ny - 1);
  }

  // Instance index of a hit's instance id, or -1 for a hit on the top-level scene.
  long InstanceOf(unsigned inst_id) const {
    if (inst_id == RTC_INVALID_GEOMETRY_ID) return -1;
    return static_cast<long>(inst_id) - static_cast<long>(first_instance_geometry);
  }

  // Turns an instance hit's object-space normal into the world (quarter turns about z).
  void NormalToWorld(unsigned inst_id, float n[3]) const {
    const long k = InstanceOf(inst_id);
    if (k < 0) return;
    for (int q = 0; q < terrain.instances[k].quarter_turns; ++q) {
      const float x = n[0];
      n[0] = -n[1], n[1] = x;
    }
  }

  // Class and linear albedo (R, G, B in [0, 1]) of an element hit.
  void ElementMaterial(unsigned prim_id, unsigned inst_id, core::SurfaceClass* surface,
                       float albedo[3]) const {
    const long k = InstanceOf(inst_id);
    const ElementMesh& mesh = k >= 0 ? terrain.tiles[terrain.instances[k].tile] : terrain.elements;
    const std::uint8_t* a = &mesh.albedo[3 * static_cast<std::size_t>(prim_id)];
    for (int c = 0; c < 3; ++c) albedo[c] = a[c] * (1.0f / 255.0f);
    *surface = mesh.surface[prim_id];
  }

  // Class and linear albedo of the ground at (x, y): the nearest cell's (beyond the edge,
  // the nearest border cell's).
  void GroundMaterial(double x, double y, core::SurfaceClass* surface, float albedo[3]) const {
    GroundMaterialOfCell(CellIndex(x, y), surface, albedo);
  }
  void GroundMaterialOfCell(std::size_t cell, core::SurfaceClass* surface, float albedo[3]) const {
    const std::uint8_t* a = &terrain.albedo[3 * cell];
    for (int c = 0; c < 3; ++c) albedo[c] = a[c] * (1.0f / 255.0f);
    *surface = terrain.surface[cell];
  }

  // Nearest cell (vertex) of a point, clamped to the terrain. Rounds half up after the
  // clamp (the same cells as std::lround there), inline: it runs twice per pixel.
  std::size_t CellIndex(double x, double y) const {
    const Heightfield& h = terrain.height;
    const double u = std::clamp(x * inv_cell_m, 0.0, h.nx - 1.0);
    const double v = std::clamp((y - h.y0_m) * inv_cell_m, 0.0, h.ny - 1.0);
    return h.Index(static_cast<int>(u + 0.5), static_cast<int>(v + 0.5));
  }
};

}  // namespace roughscan::sim
