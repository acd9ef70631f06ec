// Exact ray casting against a heightfield's triangulated surface, without a BVH: a
// hierarchy of per-block height bounds (min/max over blocks of 8^k x 8^k cells, k = 1..4)
// walked front to back by nested 2-D DDAs, down to the exact ray/triangle roots in the
// cells the ray can touch.
//
// The surface is the one Embree's RTCGrid makes of the same vertices: each cell
// (i, j)-(i+1, j+1) is split along the diagonal from vertex (i+1, j) to vertex (i, j+1)
// into the triangles (v00, v10, v01) and (v11, v01, v10) (Embree handles a grid quad
// v0 v1 v2 v3 as the triangles v0 v1 v3 and v2 v3 v1). So images and ground truth are
// those of the Embree grid, up to float rounding (HeightfieldCasterTest checks it).
//
// Beyond the grid the ground continues: vertex indices are clamped, which extrudes the
// border outward (flat across the edge, linear along it; corners flat), the surface
// Heightfield::Sample describes there, for `beyond_m` past every edge. So a camera near
// the edge sees ground, not sky (docs/design.md §6 terrain; docs/simulator.md).
//
// Exactness: along the ray the height above the surface f(t) = z_ray(t) - z_surface is
// piecewise linear with breaks where the ray crosses a grid line or a cell diagonal; the
// walk evaluates it on every piece it cannot exclude (a block is excluded when the ray's
// height over it lies outside the block's [min, max]), so the first sign change is found
// however the ray meets the grid (along grid lines, through vertices, at grazing angles).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "sim/terrain.hpp"

namespace roughscan::sim {

class HeightfieldCaster {
 public:
  // First surface point on a ray.
  struct Hit {
    double t = 0.0;  // ray parameter (units of |direction|)
    // Up-facing normal of the triangle hit (not normalised): (-dz/dx, -dz/dy, 1).
    double normal[3] = {0.0, 0.0, 1.0};
  };

  // `height` must outlive the caster (World keeps both). beyond_m >= 0.
  explicit HeightfieldCaster(const Heightfield& height, double beyond_m = 100.0);

  // First crossing of the surface (from either side) with t in [t_min, t_max]; false when
  // there is none. `hit` may be null.
  bool Intersect(const double origin[3], const double direction[3], double t_min, double t_max,
                 Hit* hit) const;

  // The same for rays sharing `origin` whose directions (3 per ray, `count` rays) lie in
  // one plane through it in order of angle, as an image row of a pinhole camera does:
  // found[k] and hits[k] for ray k, with t in [0, t_max]. Exact like Intersect, and
  // faster: when the plane's cut through the ground is a graph over its horizontal axis
  // (the ground's slope below the plane's steepness) and the origin is above the ground,
  // a ray's hit lies no nearer, along that axis, than the hit of any steeper ray in the
  // fan, so each ray starts its walk there; otherwise each ray is cast alone.
  void IntersectFan(const double origin[3], const double* directions, int count, double t_max,
                    Hit* hits, std::uint8_t* found) const;
  // The same with a limit per ray (t_max[k] for ray k, count of them): ray k's hit with t in
  // [0, t_max[k]], as Intersect(origin, directions + 3 k, 0, t_max[k]) finds it. A ray whose
  // limit lies before the bound the steeper rays leave is answered without a walk (the
  // renderer limits each ray to the nearer element hit, so rays that see a blade or a chip
  // cost little).
  void IntersectFan(const double origin[3], const double* directions, int count,
                    const double* t_max, Hit* hits, std::uint8_t* found) const;

  // Per finest block (8 x 8 cells, levels()[0]'s order), a height above which a ray from
  // any point over the block toward `direction` (rising: direction[2] > 0) meets no ground,
  // or infinity where that would take the bounds of blocks more than kMaxClearReach blocks
  // away (or the ray does not rise). Conservative: the ray from a point over block B crosses
  // block B' no nearer (horizontally) than the distance between the two squares, so at
  // least that distance times its climb above its start; the height is the largest of
  // max_z(B') less that climb over the blocks B' such a ray can cross, plus a margin far
  // above the walk's rounding. For the sun's shadow rays (the sun does not move in a run).
  std::vector<float> ClearHeights(const double direction[3]) const;
  static constexpr int kMaxClearReach = 24;
  // True when a ray from `origin` (over the grid) toward the direction `clear` was made for
  // has no ground hit: origin above its block's clear height.
  bool AboveClearHeight(const std::vector<float>& clear, const double origin[3]) const;

  // Steepest slope |grad z| of any triangle (beyond the edge the extrusion is no steeper).
  double max_slope() const { return max_slope_; }

  // Height bounds of the whole surface (m).
  float min_z() const { return levels_.back().min_z.front(); }
  float max_z() const { return levels_.back().max_z.front(); }

  // Bounds per level, exposed for the tests: level k (0-based) holds blocks of
  // 8^(k+1) x 8^(k+1) cells; the last entry is the whole grid (one block).
  struct Level {
    int side_cells = 0;  // cells per block side
    int nx = 0, ny = 0;  // blocks along x and y
    std::vector<float> min_z, max_z;
  };
  const std::vector<Level>& levels() const { return levels_; }

  // The ray in grid units (u = x / cell, v = (y - y0) / cell) with its precomputations.
  struct GridRay;

 private:
  template <int kLevel>
  bool Walk(const GridRay& r, double ta, double tb, int i0, int i1, int j0, int j1, Hit* hit) const;
  bool CellRun(const GridRay& r, int i, int j, double ta, double tb, double fa, int max_cells,
               double* t_stop, Hit* hit) const;
  bool Root(const GridRay& r, int i, int j, double t0, double f0, double t1, double f1,
            Hit* hit) const;
  void Corners(int i, int j, double z[4]) const;
  double CellZ(int i, int j, double u, double v) const;
  // The ray in grid units, clipped to the ground's extent and bounds: [ta, tb].
  bool Prepare(const double origin[3], const double direction[3], double t_min, double t_max,
               GridRay& r, double& ta, double& tb) const;
  bool WalkFrom(const GridRay& r, double ta, double tb, Hit* hit) const;
  struct Fan;
  bool StartFan(const double origin[3], const double* directions, int count, Fan& fan) const;
  // t_max: the limit of every ray (stride 0) or of each (stride 1).
  void FanStep(const double origin[3], const double* directions, int count, const double* t_max,
               int t_stride, int m, Fan& fan, Hit* hits, std::uint8_t* found) const;
  void CastFan(const double origin[3], const double* directions, int count, const double* t_max,
               int t_stride, Hit* hits, std::uint8_t* found) const;
  // Intersect for a ray known to start above the ground near its hit: a few cells by the
  // plain DDA before the hierarchy.
  bool IntersectAbove(const double origin[3], const double direction[3], double t_min, double t_max,
                      Hit* hit) const;
  // True when the ray over [ta, tb] (within the ground's extent) lies above the finest
  // blocks' height bounds under it, so it has no hit there; false when it cannot tell
  // (more than 2 x 2 blocks under it, or not above them). A few loads instead of a walk.
  bool AboveBlocks(const double origin[3], const double direction[3], double ta, double tb) const;
  float Z(int i, int j) const;                // vertex height, indices clamped to the grid
  double SurfaceZ(double u, double v) const;  // surface height at grid coordinates

  const Heightfield& h_;
  double beyond_cells_;
  double max_slope_ = 0.0;
  std::vector<Level> levels_;  // 8, 64, 512, 4096 cells per side, then the whole grid
};

}  // namespace roughscan::sim
