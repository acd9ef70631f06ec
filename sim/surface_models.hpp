// Generators of the surface classes (docs/terrain.md gives each one's physical parameters
// and why): each writes heights and albedo into the cells of its region and adds the
// elements a heightfield cannot hold.
//   smooth        painted board: fBm, RMS 0.2 mm
//   dirt          compacted path: fBm, RMS 3 mm, H 0.75
//   grass         soil fBm + thin tapered blades (triangles), bent, dense enough to occlude
//   mulch         soil fBm + overlapping wood chips (thin boxes) in several layers
//   gravel        packed rocks 6-20 mm with smooth ellipsoidal tops
//   coarse_gravel packed rocks 25-60 mm, smooth faces (roughness falls fast at small scales)
//   rough_paper   crumpled sheet: random finite creases (tent folds), mm-scale relief
//   fbm           the scenario's rms_height_m / hurst / correlation_length_m
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/base/surface_class.hpp"
#include "sim/config.hpp"
#include "sim/terrain.hpp"

namespace roughscan::sim {

// The documented parameters of one class (all lengths in metres).
struct SurfaceModel {
  // Ground (fBm) under or instead of the elements.
  double ground_rms_m = 0.0;
  double ground_hurst = 0.7;
  double ground_correlation_m = 0.3;
  // Linear reflectance (R ~ 650 nm, G ~ 550 nm, B ~ 450 nm) and its variation.
  std::array<double, 3> albedo_rgb{0.3, 0.3, 0.3};
  double texture_contrast = 0.1;  // relative RMS of the large-scale colour texture
  double speckle = 0.05;          // relative RMS of per-cell colour noise
  // Elements per square metre and their expected bytes (for the memory estimate).
  double elements_per_m2 = 0.0;
  double bytes_per_element = 0.0;
};

const SurfaceModel& ModelOf(core::SurfaceClass surface);

// Everything a generator needs about the terrain being built.
struct SurfaceContext {
  const TerrainBaseConfig* base = nullptr;  // for `fbm`
  std::uint64_t seed = 0;
  const std::vector<float>* texture = nullptr;  // unit-RMS colour texture field
  double tile_elements_above_m2 = 20.0;         // TerrainConfig::tile_elements_above_m2
  // The class's ground fBm over the whole grid (SynthesizeGround), when the caller made it
  // beforehand; null: GenerateSurface synthesises it.
  const std::vector<float>* ground = nullptr;
};

// The ground fBm class `surface` lays under its elements or colour (row-major over the
// whole grid `grid`; empty when the class has none): GenerateSurface's first step, which a
// terrain may run beforehand, beside its colour texture, and hand in as
// SurfaceContext::ground. Deterministic in context.seed.
std::vector<float> SynthesizeGround(core::SurfaceClass surface, const SurfaceContext& context,
                                    const Heightfield& grid);

// Writes class `surface` into the cells where mask != 0: heights (terrain.height.z),
// albedo and class, and appends its elements to terrain.elements.
void GenerateSurface(core::SurfaceClass surface, const SurfaceContext& context,
                     const std::vector<std::uint8_t>& mask, Terrain& terrain);

}  // namespace roughscan::sim
