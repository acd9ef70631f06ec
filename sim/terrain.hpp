// The terrain as plain data, before any ray-tracing structure exists: a heightfield with a
// ground-truth class map and an albedo per cell, plus the elements a heightfield cannot
// hold (grass blades, mulch chips) as a triangle mesh with a colour and class per
// triangle. World (sim/simulator.hpp) builds the Embree scene from it.
//
// World frame: x along the terrain (the robot drives +x) from 0 to size_x, y across it
// from -size_y/2 to +size_y/2, z up; heights are zero-mean over each class.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/surface_class.hpp"
#include "sim/config.hpp"

namespace roughscan::sim {

struct Heightfield {
  int nx = 0;  // vertices along x
  int ny = 0;  // vertices along y
  double cell_m = 0.001;
  double y0_m = 0.0;     // y of vertex row 0 (x of column 0 is 0)
  std::vector<float> z;  // heights, index j * nx + i

  double x_m(int i) const { return i * cell_m; }
  double y_m(int j) const { return y0_m + j * cell_m; }
  std::size_t Index(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
  // Bilinear height, clamped to the border outside the grid.
  double Sample(double x_m, double y_m) const;
};

// Triangles with a linear albedo (R, G, B reflectance x 255) and class per triangle.
struct ElementMesh {
  std::vector<float> vertices;              // x, y, z per vertex
  std::vector<std::uint32_t> indices;       // 3 per triangle
  std::vector<std::uint8_t> albedo;         // 3 per triangle: R, G, B reflectance x 255
  std::vector<core::SurfaceClass> surface;  // per triangle
  std::size_t triangle_count() const { return indices.size() / 3; }
};

// A placed copy of an element tile: tile corner at (x_m, y_m), ground level z_m, turned
// by quarter_turns * 90 degrees about the tile's centre.
struct TileInstance {
  std::uint32_t tile = 0;
  float x_m = 0, y_m = 0, z_m = 0;
  std::uint8_t quarter_turns = 0;
};

struct Terrain {
  Heightfield height;
  std::vector<core::SurfaceClass> surface;  // class per vertex cell (same index as z)
  std::vector<std::uint8_t> albedo;         // 3 per cell: R, G, B reflectance x 255
  ElementMesh elements;                     // explicit elements, world coordinates
  // Large terrains: element tiles (tile frame: corner at the origin, ground z = 0, side
  // tile_size_m) placed by instances.
  double tile_size_m = 0.25;
  std::vector<ElementMesh> tiles;
  std::vector<TileInstance> instances;
};

// Class of a scenario's surface type (`fbm` and `heightmap` have no class: kUnknown).
core::SurfaceClass SurfaceOfType(TerrainSurface type);
inline core::SurfaceClass SurfaceOfType(RegionSurface type) {
  return SurfaceOfType(ToTerrainSurface(type));
}

// Bytes the terrain and its ray-tracing structures will need at peak, estimated from the
// configuration alone (cells, element densities of the classes in use).
std::size_t EstimateTerrainBytes(const TerrainConfig& config);

// Synthesizes the terrain. Throws std::runtime_error when the estimate exceeds
// config.max_memory_gb or the machine's memory (the message names the estimate), or when a
// heightmap file cannot be read (naming the file).
Terrain GenerateTerrain(const TerrainConfig& config, std::uint64_t seed);

// A terrain as bytes and back, for a cache of built terrains shared by the runs of a sweep
// (app/backend.cpp): a tag with the format's version, every field, and the byte count at
// the end. DeserializeTerrain returns nothing for bytes that are not such a terrain
// (another version, truncated, trailing bytes); a terrain read back equals the one
// written, bit for bit.
std::string SerializeTerrain(const Terrain& terrain);
std::optional<Terrain> DeserializeTerrain(std::string_view bytes);

// The region layout alone: class at a world position (base type outside all regions).
core::SurfaceClass LayoutClassAt(const TerrainConfig& config, double x_m, double y_m);

}  // namespace roughscan::sim
