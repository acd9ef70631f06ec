#include "sim/heightfield_caster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace roughscan::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Cells per block side grows by this factor per level; kTopLevel levels of blocks.
constexpr int kBranch = 8;
constexpr int kTopLevel = 4;
// Margin (m) around a block's height bounds when clipping the ray to them: far above the
// rounding of f (1e-12 m) and far below any relief.
constexpr double kSlabMarginM = 1e-6;

// floor(x) as an int for |x| < 2^31, without a libm call (the baseline x86-64 target has
// no rounding instruction).
inline int FloorToInt(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}

// Clips [ta, tb] to o + t d in [lo, hi] along one axis, the height slab included (inv_d =
// 1 / d, infinite for 0); false when empty.
inline bool ClipToRange(double o, double d, double inv_d, double lo, double hi, double& ta,
                        double& tb) {
  if (d != 0.0) {
    double a = (lo - o) * inv_d, b = (hi - o) * inv_d;
    if (a > b) std::swap(a, b);
    ta = std::max(ta, a);
    tb = std::min(tb, b);
  } else if (o < lo || o > hi) {
    return false;
  }
  return ta <= tb;
}

}  // namespace

// The ray in grid units: u = x / cell, v = (y - y0) / cell (cell corners at integers),
// z in metres, t unchanged. s is the side of the surface the ray starts on (+1 above).
struct HeightfieldCaster::GridRay {
  double ou, ov, oz, du, dv, dz;
  double inv_du, inv_dv, inv_dz;  // infinite where the component is 0 (never used then)
  double gs, inv_gs;              // du + dv: rate of the diagonal function along the ray
  double s;
};

HeightfieldCaster::HeightfieldCaster(const Heightfield& height, double beyond_m)
    : h_(height), beyond_cells_(beyond_m / height.cell_m) {
  if (h_.nx < 2 || h_.ny < 2 || h_.z.size() != static_cast<std::size_t>(h_.nx) * h_.ny)
    throw std::invalid_argument("HeightfieldCaster: heightfield of " + std::to_string(h_.nx) +
                                " x " + std::to_string(h_.ny) + " vertices with " +
                                std::to_string(h_.z.size()) + " heights");
  if (!(beyond_m >= 0.0))
    throw std::invalid_argument("HeightfieldCaster: beyond_m must be >= 0, got " +
                                std::to_string(beyond_m));
  const int cells_x = h_.nx - 1, cells_y = h_.ny - 1;
  // Level 1 from the vertices: block (I, J) covers cells [8I, 8I + 8) and their corner
  // vertices [8I, 8I + 8] (shared with the neighbour block).
  int side = kBranch;
  Level first;
  first.side_cells = side;
  first.nx = (cells_x + side - 1) / side, first.ny = (cells_y + side - 1) / side;
  first.min_z.assign(static_cast<std::size_t>(first.nx) * first.ny, 0.0f);
  first.max_z.assign(first.min_z.size(), 0.0f);
  for (int bj = 0; bj < first.ny; ++bj)
    for (int bi = 0; bi < first.nx; ++bi) {
      float lo = std::numeric_limits<float>::infinity(), hi = -lo;
      for (int j = bj * side; j <= std::min((bj + 1) * side, cells_y); ++j)
        for (int i = bi * side; i <= std::min((bi + 1) * side, cells_x); ++i) {
          const float z = h_.z[h_.Index(i, j)];
          lo = std::min(lo, z), hi = std::max(hi, z);
        }
      first.min_z[static_cast<std::size_t>(bj) * first.nx + bi] = lo;
      first.max_z[static_cast<std::size_t>(bj) * first.nx + bi] = hi;
    }
  levels_.push_back(std::move(first));
  // Coarser levels from the finer one (8 x 8 children each), then the whole grid.
  for (int k = 1; k <= kTopLevel; ++k) {
    const Level& fine = levels_.back();
    Level coarse;
    const bool whole = k == kTopLevel;
    coarse.side_cells = whole ? std::max(cells_x, cells_y) : fine.side_cells * kBranch;
    const int branch_x = whole ? fine.nx : kBranch, branch_y = whole ? fine.ny : kBranch;
    coarse.nx = whole ? 1 : (fine.nx + kBranch - 1) / kBranch;
    coarse.ny = whole ? 1 : (fine.ny + kBranch - 1) / kBranch;
    coarse.min_z.assign(static_cast<std::size_t>(coarse.nx) * coarse.ny, 0.0f);
    coarse.max_z.assign(coarse.min_z.size(), 0.0f);
    for (int bj = 0; bj < coarse.ny; ++bj)
      for (int bi = 0; bi < coarse.nx; ++bi) {
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (int j = bj * branch_y; j < std::min((bj + 1) * branch_y, fine.ny); ++j)
          for (int i = bi * branch_x; i < std::min((bi + 1) * branch_x, fine.nx); ++i) {
            const std::size_t c = static_cast<std::size_t>(j) * fine.nx + i;
            lo = std::min(lo, fine.min_z[c]), hi = std::max(hi, fine.max_z[c]);
          }
        coarse.min_z[static_cast<std::size_t>(bj) * coarse.nx + bi] = lo;
        coarse.max_z[static_cast<std::size_t>(bj) * coarse.nx + bi] = hi;
      }
    levels_.push_back(std::move(coarse));
  }
  // Steepest triangle: |grad z| = |(sx, sy)| / cell over both triangles of every cell.
  double max2 = 0.0;
  for (int j = 0; j < cells_y; ++j) {
    const float* z0 = &h_.z[h_.Index(0, j)];
    const float* z1 = z0 + h_.nx;
    for (int i = 0; i < cells_x; ++i) {
      const double ax = z0[i + 1] - z0[i], ay = z1[i] - z0[i];
      const double bx = z1[i + 1] - z1[i], by = z1[i + 1] - z0[i + 1];
      max2 = std::max({max2, ax * ax + ay * ay, bx * bx + by * by});
    }
  }
  max_slope_ = std::sqrt(max2) / h_.cell_m;
}

inline float HeightfieldCaster::Z(int i, int j) const {
  i = std::clamp(i, 0, h_.nx - 1);
  j = std::clamp(j, 0, h_.ny - 1);
  return h_.z[h_.Index(i, j)];
}

// Vertex heights of cell (i, j): z00, z10, z01, z11 (indices clamped beyond the grid).
inline void HeightfieldCaster::Corners(int i, int j, double z[4]) const {
  if (i >= 0 && j >= 0 && i < h_.nx - 1 && j < h_.ny - 1) {
    const float* p = &h_.z[h_.Index(i, j)];
    z[0] = p[0], z[1] = p[1], z[2] = p[h_.nx], z[3] = p[h_.nx + 1];
  } else {
    z[0] = Z(i, j), z[1] = Z(i + 1, j), z[2] = Z(i, j + 1), z[3] = Z(i + 1, j + 1);
  }
}

// The hit between two breakpoints of cell (i, j) where f goes from f0 > 0 to f1 <= 0 (or
// f0 <= 0: the hit is t0): f is linear between them, so the root interpolates exactly.
// The normal is that of the triangle holding the piece (its midpoint's side of the
// diagonal; either is right for a piece on the diagonal or a cell edge).
bool HeightfieldCaster::Root(const GridRay& r, int i, int j, double t0, double f0, double t1,
                             double f1, Hit* hit) const {
  if (!hit) return true;
  hit->t = f0 <= 0.0 ? t0 : t0 + (t1 - t0) * (f0 / (f0 - f1));
  double z[4];
  Corners(i, j, z);
  const double tm = 0.5 * (t0 + t1);
  const bool tri_a = (r.ou + tm * r.du - i) + (r.ov + tm * r.dv - j) <= 1.0;
  // Triangle A (v00 v10 v01): slopes (z10 - z00, z01 - z00) per cell; B (v11 v01 v10):
  // (z11 - z01, z11 - z10).
  const double sx = tri_a ? z[1] - z[0] : z[3] - z[2];
  const double sy = tri_a ? z[2] - z[0] : z[3] - z[1];
  hit->normal[0] = -sx / h_.cell_m;
  hit->normal[1] = -sy / h_.cell_m;
  hit->normal[2] = 1.0;
  return true;
}

// Surface height at grid point (u, v) on cell (i, j)'s triangles (u, v within the cell
// up to rounding).
inline double HeightfieldCaster::CellZ(int i, int j, double u, double v) const {
  double z[4];
  Corners(i, j, z);
  const double fu = u - i, fv = v - j;
  if (fu + fv <= 1.0) return z[0] + (z[1] - z[0]) * fu + (z[2] - z[0]) * fv;
  return z[3] + (z[3] - z[2]) * (fu - 1.0) + (z[3] - z[1]) * (fv - 1.0);
}

// Cells along the ray from ta (in cell (i, j), with f_a = s f(ta) > 0) to tb, at most
// max_cells of them (then *t_stop = where it stopped, f > 0 there). Along the ray the
// height above the surface f(t) = z_ray(t) - z_surface is linear between breakpoints: the
// crossings of grid lines (u or v integer, where the surface is the linear interpolation
// of the edge's two vertices) and of cell diagonals (u + v integer: the surface between
// vertices (i + 1, j) and (i, j + 1)). f is evaluated at each breakpoint in order; the
// first with s f <= 0 brackets the root with the one before. Each boundary's value is
// computed once and carried into the next cell, so no ray slips between cells.
bool HeightfieldCaster::CellRun(const GridRay& r, int i, int j, double ta, double tb, double fa,
                                int max_cells, double* t_stop, Hit* hit) const {
  const int step_i = r.du > 0 ? 1 : -1, step_j = r.dv > 0 ? 1 : -1;
  const int edge_i = r.du > 0 ? 1 : 0, edge_j = r.dv > 0 ? 1 : 0;
  double tu = r.du == 0.0 ? kInf : (static_cast<double>(i + edge_i) - r.ou) * r.inv_du;
  double tv = r.dv == 0.0 ? kInf : (static_cast<double>(j + edge_j) - r.ov) * r.inv_dv;
  const double diag0 = -(r.ou + r.ov);  // u + v - (i + j + 1) = 0 at t = (i + j + 1 + diag0) / gs
  double t0 = ta, f0 = fa;
  for (int n = 0; n < max_cells; ++n) {
    const bool along_u = tu <= tv;
    const double te = along_u ? tu : tv;
    const bool last = te >= tb;
    const double t1 = std::max(t0, last ? tb : te);
    // The diagonal, if crossed inside this cell's piece (NaN for a ray parallel to it).
    const double td = (static_cast<double>(i + j + 1) + diag0) * r.inv_gs;
    if (td > t0 && td < t1) {
      double z[4];
      Corners(i, j, z);
      const double fv = r.ov + td * r.dv - j;
      const double fd = r.s * (r.oz + td * r.dz - (z[1] + (z[2] - z[1]) * fv));
      if (fd <= 0.0) return Root(r, i, j, t0, f0, td, fd, hit);
      t0 = td, f0 = fd;
    }
    // The exit: on the u-line (the edge along v), the v-line, or inside at tb.
    double z_exit;
    if (last) {
      z_exit = CellZ(i, j, r.ou + t1 * r.du, r.ov + t1 * r.dv);
    } else if (along_u) {
      const double fv = r.ov + t1 * r.dv - j;
      const double za = Z(i + edge_i, j), zb = Z(i + edge_i, j + 1);
      z_exit = za + (zb - za) * fv;
    } else {
      const double fu = r.ou + t1 * r.du - i;
      const double za = Z(i, j + edge_j), zb = Z(i + 1, j + edge_j);
      z_exit = za + (zb - za) * fu;
    }
    const double f1 = r.s * (r.oz + t1 * r.dz - z_exit);
    if (f1 <= 0.0) return Root(r, i, j, t0, f0, t1, f1, hit);
    if (last) return false;
    t0 = t1, f0 = f1;
    if (along_u) {
      i += step_i;
      tu = (static_cast<double>(i + edge_i) - r.ou) * r.inv_du;
    } else {
      j += step_j;
      tv = (static_cast<double>(j + edge_j) - r.ov) * r.inv_dv;
    }
  }
  *t_stop = t0;
  return false;
}

// Front-to-back DDA over the blocks of one level (kLevel >= 1) that the ray crosses
// within [ta, tb], restricted to block indices [i0, i1] x [j0, j1] (the parent block).
// A block is entered only over the part of its interval where the ray's height lies
// within the block's bounds; elsewhere f keeps its sign.
template <int kLevel>
bool HeightfieldCaster::Walk(const GridRay& r, double ta, double tb, int i0, int i1, int j0, int j1,
                             Hit* hit) const {
  constexpr int kSide = 1 << (3 * kLevel);  // cells per block side (kBranch^kLevel)
  const double u = r.ou + ta * r.du, v = r.ov + ta * r.dv;
  int bi = std::clamp(FloorToInt(u * (1.0 / kSide)), i0, i1);
  int bj = std::clamp(FloorToInt(v * (1.0 / kSide)), j0, j1);
  const int step_i = r.du > 0 ? 1 : -1, step_j = r.dv > 0 ? 1 : -1;
  // Ray parameter at the block's exit line along u (v): the same formula for a line at
  // every level, so nested walks agree on where a line is crossed.
  const auto exit_u = [&](int b) {
    return r.du == 0.0 ? kInf : (static_cast<double>(b + (r.du > 0)) * kSide - r.ou) * r.inv_du;
  };
  const auto exit_v = [&](int b) {
    return r.dv == 0.0 ? kInf : (static_cast<double>(b + (r.dv > 0)) * kSide - r.ov) * r.inv_dv;
  };
  double tu = exit_u(bi), tv = exit_v(bj);
  double t0 = ta;
  for (;;) {
    const double t1 = std::max(t0, std::min({tu, tv, tb}));
    {
      // Blocks outside the grid take the bounds of the nearest border block: clamped
      // vertices repeat the border there, which that block's bounds contain.
      const Level& level = levels_[kLevel - 1];
      const std::size_t b = static_cast<std::size_t>(std::clamp(bj, 0, level.ny - 1)) * level.nx +
                            std::clamp(bi, 0, level.nx - 1);
      double a = t0, e = t1;
      if (ClipToRange(r.oz, r.dz, r.inv_dz, level.min_z[b] - kSlabMarginM,
                      level.max_z[b] + kSlabMarginM, a, e)) {
        if constexpr (kLevel == 1) {
          // The block's cells over [a, e], from the cell holding the ray at a (clamped to
          // the block) and f evaluated there.
          const double ua = r.ou + a * r.du, va = r.ov + a * r.dv;
          const int ci = std::clamp(FloorToInt(ua), bi * kBranch, bi * kBranch + kBranch - 1);
          const int cj = std::clamp(FloorToInt(va), bj * kBranch, bj * kBranch + kBranch - 1);
          const double fa = r.s * (r.oz + a * r.dz - CellZ(ci, cj, ua, va));
          double t_stop;
          if (fa <= 0.0) return Root(r, ci, cj, a, fa, a, fa, hit);
          if (CellRun(r, ci, cj, a, e, fa, 4 * kBranch, &t_stop, hit)) return true;
        } else if (Walk<kLevel - 1>(r, a, e, bi * kBranch, bi * kBranch + kBranch - 1, bj * kBranch,
                                    bj * kBranch + kBranch - 1, hit)) {
          return true;
        }
      }
    }
    if (t1 >= tb) return false;
    if (tu <= tv) {
      bi += step_i;
      if (bi < i0 || bi > i1) return false;
      tu = exit_u(bi);
    } else {
      bj += step_j;
      if (bj < j0 || bj > j1) return false;
      tv = exit_v(bj);
    }
    t0 = t1;
  }
}

bool HeightfieldCaster::Prepare(const double origin[3], const double direction[3], double t_min,
                                double t_max, GridRay& r, double& ta, double& tb) const {
  const double inv_cell = 1.0 / h_.cell_m;
  r.ou = origin[0] * inv_cell, r.ov = (origin[1] - h_.y0_m) * inv_cell, r.oz = origin[2];
  r.du = direction[0] * inv_cell, r.dv = direction[1] * inv_cell, r.dz = direction[2];
  r.inv_du = 1.0 / r.du, r.inv_dv = 1.0 / r.dv, r.inv_dz = 1.0 / r.dz;
  r.gs = r.du + r.dv;
  r.inv_gs = 1.0 / r.gs;
  r.s = 1.0;
  // The ray's interval over the ground's extent and height range (NaN input: none).
  ta = t_min, tb = t_max;
  const double cells_x = h_.nx - 1, cells_y = h_.ny - 1;
  return ta <= tb &&
         ClipToRange(r.ou, r.du, r.inv_du, -beyond_cells_, cells_x + beyond_cells_, ta, tb) &&
         ClipToRange(r.ov, r.dv, r.inv_dv, -beyond_cells_, cells_y + beyond_cells_, ta, tb) &&
         ClipToRange(r.oz, r.dz, r.inv_dz, min_z() - kSlabMarginM, max_z() + kSlabMarginM, ta, tb);
}

double HeightfieldCaster::SurfaceZ(double u, double v) const {
  const int i = FloorToInt(u), j = FloorToInt(v);
  const double fu = u - i, fv = v - j;
  if (fu + fv <= 1.0) return Z(i, j) + (Z(i + 1, j) - Z(i, j)) * fu + (Z(i, j + 1) - Z(i, j)) * fv;
  return Z(i + 1, j + 1) + (Z(i + 1, j + 1) - Z(i, j + 1)) * (fu - 1.0) +
         (Z(i + 1, j + 1) - Z(i + 1, j)) * (fv - 1.0);
}

bool HeightfieldCaster::WalkFrom(const GridRay& r, double ta, double tb, Hit* hit) const {
  // Start at the finest level whose blocks are no shorter than the interval's ground
  // extent (camera rays cross the height bounds within a few blocks), over the blocks
  // its two ends lie in.
  const double ua = r.ou + ta * r.du, ub = r.ou + tb * r.du;
  const double va = r.ov + ta * r.dv, vb = r.ov + tb * r.dv;
  const double extent = std::max(std::abs(ub - ua), std::abs(vb - va));
  const auto walk = [&](auto level) {
    constexpr int kLevel = decltype(level)::value;
    constexpr double kInvSide = 1.0 / (1 << (3 * kLevel));
    return Walk<kLevel>(
        r, ta, tb, FloorToInt(std::min(ua, ub) * kInvSide), FloorToInt(std::max(ua, ub) * kInvSide),
        FloorToInt(std::min(va, vb) * kInvSide), FloorToInt(std::max(va, vb) * kInvSide), hit);
  };
  if (extent < 8.0) return walk(std::integral_constant<int, 1>());
  if (extent < 64.0) return walk(std::integral_constant<int, 2>());
  if (extent < 512.0) return walk(std::integral_constant<int, 3>());
  return walk(std::integral_constant<int, kTopLevel>());
}

bool HeightfieldCaster::Intersect(const double origin[3], const double direction[3], double t_min,
                                  double t_max, Hit* hit) const {
  GridRay r;
  double ta, tb;
  if (!Prepare(origin, direction, t_min, t_max, r, ta, tb)) return false;
  // Side of the surface at the interval's start: above when the start is above every
  // vertex (the usual case: the interval starts on the bounds' top), else f there.
  const double z_start = r.oz + ta * r.dz;
  if (z_start < max_z())
    r.s = z_start - SurfaceZ(r.ou + ta * r.du, r.ov + ta * r.dv) >= 0.0 ? 1.0 : -1.0;
  return WalkFrom(r, ta, tb, hit);
}

std::vector<float> HeightfieldCaster::ClearHeights(const double direction[3]) const {
  const Level& level = levels_.front();
  std::vector<float> clear(level.min_z.size(), std::numeric_limits<float>::infinity());
  const double horizontal = std::hypot(direction[0], direction[1]);
  if (!(direction[2] > 0.0)) return clear;
  const double side_m = kBranch * h_.cell_m;
  // Climb per block of horizontal distance; the horizontal unit direction (in blocks).
  const double climb = horizontal > 0.0 ? direction[2] / horizontal * side_m : kInf;
  const double sx = horizontal > 0.0 ? direction[0] / horizontal : 0.0;
  const double sy = horizontal > 0.0 ? direction[1] / horizontal : 0.0;
  const double top = max_z();
  // Any point of a ray from over B inside B' puts the centres within sqrt(2) blocks across
  // the direction and no more than sqrt(2) blocks behind (both squares' half diagonals).
  constexpr double kReachSlack = 1.4142135623730951 + 1e-9;
  const auto bounds = [&](int i, int j) {
    return level.max_z[static_cast<std::size_t>(std::clamp(j, 0, level.ny - 1)) * level.nx +
                       std::clamp(i, 0, level.nx - 1)];
  };
  for (int bj = 0; bj < level.ny; ++bj)
    for (int bi = 0; bi < level.nx; ++bi) {
      const double own = bounds(bi, bj);
      double z = own;
      // Blocks farther than `reach` are below the ray however high they are.
      const double reach = climb == kInf ? 0.0 : (top - own) / climb;
      if (reach > kMaxClearReach) continue;
      const int r = static_cast<int>(std::ceil(reach)) + 2;
      const int i_lo = sx >= 0 ? -2 : -r, i_hi = sx >= 0 ? r : 2;
      const int j_lo = sy >= 0 ? -2 : -r, j_hi = sy >= 0 ? r : 2;
      for (int dj = j_lo; dj <= j_hi; ++dj)
        for (int di = i_lo; di <= i_hi; ++di) {
          const double along = di * sx + dj * sy, across = dj * sx - di * sy;
          if (along < -kReachSlack || std::abs(across) > kReachSlack) continue;
          const double gx = std::max(0, std::abs(di) - 1), gy = std::max(0, std::abs(dj) - 1);
          const double dist = std::sqrt(gx * gx + gy * gy);
          if (dist > reach) continue;
          z = std::max(z, bounds(bi + di, bj + dj) - dist * climb);
        }
      clear[static_cast<std::size_t>(bj) * level.nx + bi] = static_cast<float>(z + 10 * kSlabMarginM);
    }
  return clear;
}

bool HeightfieldCaster::AboveClearHeight(const std::vector<float>& clear,
                                         const double origin[3]) const {
  const Level& level = levels_.front();
  if (clear.size() != level.max_z.size()) return false;
  const double inv_side = 1.0 / (kBranch * h_.cell_m);
  const double u = origin[0] * inv_side, v = (origin[1] - h_.y0_m) * inv_side;
  if (!(u >= 0.0 && v >= 0.0 && u < level.nx && v < level.ny)) return false;
  return origin[2] > clear[static_cast<std::size_t>(v) * level.nx + static_cast<std::size_t>(u)];
}

bool HeightfieldCaster::AboveBlocks(const double origin[3], const double direction[3], double ta,
                                    double tb) const {
  const double inv_cell = 1.0 / h_.cell_m;
  const double ua = (origin[0] + ta * direction[0]) * inv_cell;
  const double ub = (origin[0] + tb * direction[0]) * inv_cell;
  const double va = (origin[1] - h_.y0_m + ta * direction[1]) * inv_cell;
  const double vb = (origin[1] - h_.y0_m + tb * direction[1]) * inv_cell;
  // The segment's lowest point is one of its ends.
  const double z = std::min(origin[2] + ta * direction[2], origin[2] + tb * direction[2]);
  const Level& level = levels_.front();
  constexpr double kInvSide = 1.0 / kBranch;
  // Blocks outside the grid take the bounds of the nearest border block (as in Walk).
  const int i0 = std::clamp(FloorToInt(std::min(ua, ub) * kInvSide), 0, level.nx - 1);
  const int i1 = std::clamp(FloorToInt(std::max(ua, ub) * kInvSide), 0, level.nx - 1);
  const int j0 = std::clamp(FloorToInt(std::min(va, vb) * kInvSide), 0, level.ny - 1);
  const int j1 = std::clamp(FloorToInt(std::max(va, vb) * kInvSide), 0, level.ny - 1);
  if ((i1 - i0 + 1) * (j1 - j0 + 1) > 4) return false;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      if (!(z > level.max_z[static_cast<std::size_t>(j) * level.nx + i] + kSlabMarginM))
        return false;
  return true;
}

bool HeightfieldCaster::IntersectAbove(const double origin[3], const double direction[3],
                                       double t_min, double t_max, Hit* hit) const {
  GridRay r;
  double ta, tb;
  if (!Prepare(origin, direction, t_min, t_max, r, ta, tb)) return false;
  // A few cells from the start (the hit is usually there), then the hierarchy from where
  // that stopped.
  constexpr int kNearCells = 12;
  const double u = r.ou + ta * r.du, v = r.ov + ta * r.dv;
  const int i = FloorToInt(u), j = FloorToInt(v);
  const double fa = r.oz + ta * r.dz - CellZ(i, j, u, v);
  if (fa <= 0.0) return Root(r, i, j, ta, fa, ta, fa, hit);
  double t_stop;
  if (CellRun(r, i, j, ta, tb, fa, kNearCells, &t_stop, hit)) return true;
  if (t_stop >= tb) return false;
  return WalkFrom(r, t_stop, tb, hit);
}

// One fan's sweep state (see IntersectFan).
struct HeightfieldCaster::Fan {
  std::array<double, 3> n, h, w;  // plane normal; in the plane, the horizontal and up axes
  bool reverse = false;           // sweep from the last ray to the first
  // The chain's last ray: climb and along (along = 0: no chain yet), and the lower bound
  // on a = (X - origin) . h it leaves for shallower rays.
  double a_lower = 0.0, chain_climb = 0.0, chain_along = 0.0;
};

bool HeightfieldCaster::StartFan(const double origin[3], const double* directions, int count,
                                 Fan& fan) const {
  if (count < 3) return false;
  // The fan's plane P (normal n) and, in P, the horizontal axis h and the up axis w.
  using V = std::array<double, 3>;
  const auto cross = [](const V& a, const V& b) {
    return V{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const auto dot = [](const V& a, const double* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  const auto unit = [](V a) {
    const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (double& c : a) c /= len;
    return a;
  };
  const double* d_first = directions;
  const double* d_last = directions + 3 * (count - 1);
  const V n0 = cross(V{d_first[0], d_first[1], d_first[2]}, V{d_last[0], d_last[1], d_last[2]});
  const double n_len = std::sqrt(n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2]);
  if (!(n_len > 1e-9)) return false;
  fan.n = unit(n0);
  const V& n = fan.n;
  if (std::hypot(n[0], n[1]) < 1e-6) return false;  // a horizontal plane
  V h = unit(cross(n, V{0.0, 0.0, 1.0}));
  V w = cross(n, h);
  if (w[2] < 0) w = V{-w[0], -w[1], -w[2]};
  // The cut of P with the ground is a graph over h when the ground's steepest slope along
  // w's horizontal part stays below w's climb: dF/db = w_z - grad(z) . w_xy > 0.
  if (!(w[2] > 1.01 * max_slope_ * std::hypot(w[0], w[1]))) return false;
  // All rays forward along h (flip h if they all point back); the origin above the ground.
  int forward = 0;
  for (int k = 0; k < count; ++k) forward += dot(h, directions + 3 * k) > 0.0;
  if (forward == 0)
    h = V{-h[0], -h[1], -h[2]};
  else if (forward != count)
    return false;
  const double inv_cell = 1.0 / h_.cell_m;
  if (!(origin[2] > SurfaceZ(origin[0] * inv_cell, (origin[1] - h_.y0_m) * inv_cell))) return false;
  fan.h = h, fan.w = w;
  fan.reverse = dot(w, d_first) * dot(h, d_last) > dot(w, d_last) * dot(h, d_first);
  fan.a_lower = fan.chain_climb = fan.chain_along = 0.0;
  return true;
}

// Ray m of the sweep (from the steepest ray, smallest tan phi = climb / along with
// climb = d . w, along = d . h, to the shallowest). A shallower ray lies above a steeper
// one at every a = (X - origin) . h > 0, and that one lies above the ground before its
// hit, so the shallower has no hit at a smaller a than the steeper's hit. A ray out of
// the plane or out of order (not what the caller promised) is cast alone and restarts
// the chain.
inline void HeightfieldCaster::FanStep(const double origin[3], const double* directions, int count,
                                       const double* t_max, int t_stride, int m, Fan& fan,
                                       Hit* hits, std::uint8_t* found) const {
  const int k = fan.reverse ? count - 1 - m : m;
  const double* d = directions + 3 * k;
  const double t_lim = t_max[t_stride * k];
  const auto dot = [d](const std::array<double, 3>& a) {
    return a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
  };
  const double along = dot(fan.h), climb = dot(fan.w), off = dot(fan.n);
  const double norm2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  if (!(off * off <= 1e-18 * norm2)) {
    found[k] = Intersect(origin, d, 0.0, t_lim, hits + k);
    fan.a_lower = 0.0, fan.chain_along = 0.0;
    return;
  }
  if (climb * fan.chain_along < fan.chain_climb * along) fan.a_lower = 0.0;  // out of order
  double t_start = 0.0;
  if (fan.a_lower > 0.0) {
    // Back off by a micrometre (rounding of the previous hit and of the directions). A
    // start past the ray's limit leaves no interval: no hit.
    t_start = std::max(0.0, (fan.a_lower - 1e-6) / along);
    found[k] = t_start <= t_lim && !(t_lim < kInf && AboveBlocks(origin, d, t_start, t_lim)) &&
               IntersectAbove(origin, d, t_start, t_lim, hits + k);
  } else {
    found[k] = Intersect(origin, d, 0.0, t_lim, hits + k);
  }
  fan.chain_climb = climb, fan.chain_along = along;
  if (found[k]) {
    fan.a_lower = std::max(fan.a_lower, hits[k].t * along);
  } else if (t_stride != 0 && t_start <= t_lim && t_lim < kInf) {
    // No hit up to a finite limit of its own: the ray lies above the ground up to there
    // (its limit is a point over the grid, inside the ground's extent), so the shallower
    // rays do too, as behind a hit.
    fan.a_lower = std::max(fan.a_lower, t_lim * along);
  }
}

void HeightfieldCaster::CastFan(const double origin[3], const double* directions, int count,
                                const double* t_max, int t_stride, Hit* hits,
                                std::uint8_t* found) const {
  Fan fan;
  if (!StartFan(origin, directions, count, fan)) {
    for (int k = 0; k < count; ++k)
      found[k] = Intersect(origin, directions + 3 * k, 0.0, t_max[t_stride * k], hits + k);
    return;
  }
  for (int m = 0; m < count; ++m)
    FanStep(origin, directions, count, t_max, t_stride, m, fan, hits, found);
}

void HeightfieldCaster::IntersectFan(const double origin[3], const double* directions, int count,
                                     double t_max, Hit* hits, std::uint8_t* found) const {
  CastFan(origin, directions, count, &t_max, 0, hits, found);
}

void HeightfieldCaster::IntersectFan(const double origin[3], const double* directions, int count,
                                     const double* t_max, Hit* hits, std::uint8_t* found) const {
  CastFan(origin, directions, count, t_max, 1, hits, found);
}

}  // namespace roughscan::sim
