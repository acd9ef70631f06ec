// Seeded path layouts (terrain.regions.N.centre_line: random, docs/terrain.md): a smooth
// random centre line with a minimum bend radius and a width that varies within a range,
// plus seeded patches (gravel, mulch, grass tussocks, rocks) beside it and rock obstacles
// at its edges. The layout is drawn once from the seed (DrawPathLayout) and is then plain
// data that the class map (sim/terrain.cpp) and the start pose (app/scenario_layout.cpp)
// read.
//
// Centre line. Integrated in arc length s at kPathStepM from x = -1 m past the far edge:
//   x' = cos(theta), y' = sin(theta), theta' = kappa(s)
// kappa(s) alternates straights (kappa = 0, 0.5-2.5 m) and bends. A bend turns the heading
// to a random target |theta_t| <= kMaxPathHeadingRad (so x grows monotonically and the path
// never turns back) with curvature ramps of kBendRampM (a clothoid: kappa continuous) and
// a hold at |kappa| = 1/R, R = min_bend_radius_m (half the bends) or up to 3 R. A ramp
// turns by kappa L / 2, so a bend of change D holds for (|D| - |kappa| L) / |kappa|; a
// change below |kappa| L is made with a smaller kappa (a wider bend). Targets that would
// carry the path past the lateral limit are mirrored toward the centre.
//
// Width. w(s) = w_min + (w_max - w_min) (1 + sin(2 pi s / lambda + phi)) / 2 with a random
// lambda in 4-8 m and phase phi.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "sim/config.hpp"

namespace roughscan::sim {

// Arc-length spacing of the sampled centre line.
inline constexpr double kPathStepM = 0.01;
// Largest heading of the centre line from +x.
inline constexpr double kMaxPathHeadingRad = 55.0 * 3.14159265358979323846 / 180.0;
// Length of a curvature ramp at each end of a bend.
inline constexpr double kBendRampM = 0.4;
// The centre line keeps this much ground beside its edges before the terrain's side edge
// (the scorer's 0.5 m edge margin plus room for patches).
inline constexpr double kPathSideRoomM = 1.5;
// Generated patches and obstacles keep this far (along x) from the start.
inline constexpr double kStartClearM = 2.0;

struct PathLayout {
  // Centre line samples every kPathStepM of arc length, x increasing.
  std::vector<double> x_m, y_m, heading_rad, half_width_m;
  double max_half_width_m = 0.0;
  // Per x bin of kEnvelopeBinM: the smallest and largest centre y within max_half_width_m
  // of the bin (a quick test that a point is far from the path).
  static constexpr double kEnvelopeBinM = 0.05;
  double envelope_x0_m = 0.0;
  std::vector<float> envelope_lo_m, envelope_hi_m;

  // Inside the band: nearer to the centre line than its half width at the nearest sample.
  bool Contains(double x_m, double y_m) const;
  // Distance to the centre line (nearest sample) and the half width there.
  double DistanceToCentre(double x_m, double y_m, double* half_width_m = nullptr) const;
  // Centre y, heading and half width at x (linear between the samples around x).
  double CentreYAt(double x_m) const;
  double HeadingAt(double x_m) const;
  double HalfWidthAt(double x_m) const;
  // The smallest bend radius of the sampled line, from the heading change per step of
  // arc length: 1 / max |d theta / ds|.
  double MinBendRadiusM() const;
};

// What DrawPathLayout needs. `region` gives min_bend_radius_m, width_range_m, patches,
// obstacles; `region_key` ("terrain.regions.N") names it in errors.
struct PathLayoutSpec {
  const RegionConfig* region = nullptr;
  std::string region_key;
  std::array<double, 2> terrain_size_m{0, 0};
  TerrainSurface base = TerrainSurface::kGrass;
  double start_x_m = 0.0;  // generated patches keep kStartClearM away from it
  std::uint64_t seed = 1;  // the region's layout_seed, else the scenario's
};

// The smallest min_bend_radius_m the generator draws for a widest width w: the inner edge
// must keep a positive radius with room for the robot's turning, R >= w / 2 + 0.2 m.
double MinDrawableBendRadiusM(double max_width_m);

// Draws the centre line and the width. Throws core::ConfigError naming the key and value
// for a bend radius below MinDrawableBendRadiusM, a width range outside (0, terrain size y
// - 2 kPathSideRoomM] or reversed.
PathLayout DrawPathLayout(const PathLayoutSpec& spec);

// The seeded patches (radius 0.3-0.6 m, clear of the path) and rock obstacles (coarse
// gravel, radius 0.08-0.15 m, reaching up to about one radius into the path), as patch
// regions to lay after the path. Deterministic per spec.seed.
std::vector<RegionConfig> DrawPathSurroundings(const PathLayout& layout,
                                               const PathLayoutSpec& spec);

}  // namespace roughscan::sim
