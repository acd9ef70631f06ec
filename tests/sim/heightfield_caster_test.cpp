// HeightfieldCaster against independent truth: Embree intersecting an RTCGrid built here
// from the same vertices (the geometry the renderer used before the caster), over many
// random rays — steep, grazing, along grid lines, from below, and rays that miss — and
// analytic planes for the ground beyond the edge.
#include "sim/heightfield_caster.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "sim/terrain.hpp"

namespace roughscan::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Embree's first hit on the heightfield as an RTCGrid (robust traversal), t or -1.
class EmbreeGrid {
 public:
  explicit EmbreeGrid(const Heightfield& h) {
    device_ = rtcNewDevice(nullptr);
    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    const std::size_t n = static_cast<std::size_t>(h.nx) * h.ny;
    vertices_.resize(3 * n + 4, 0.0f);
    for (int j = 0; j < h.ny; ++j)
      for (int i = 0; i < h.nx; ++i) {
        const std::size_t k = h.Index(i, j);
        vertices_[3 * k + 0] = static_cast<float>(h.x_m(i));
        vertices_[3 * k + 1] = static_cast<float>(h.y_m(j));
        vertices_[3 * k + 2] = h.z[k];
      }
    // Tiles of 100 cells (not a multiple of the caster's blocks).
    for (int j0 = 0; j0 < h.ny - 1; j0 += 100)
      for (int i0 = 0; i0 < h.nx - 1; i0 += 100) {
        RTCGrid g;
        g.startVertexID = static_cast<unsigned>(h.Index(i0, j0));
        g.stride = static_cast<unsigned>(h.nx);
        g.width = static_cast<unsigned short>(std::min(100, h.nx - 1 - i0) + 1);
        g.height = static_cast<unsigned short>(std::min(100, h.ny - 1 - j0) + 1);
        grids_.push_back(g);
      }
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_GRID);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices_.data(),
                               0, 3 * sizeof(float), n);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID, grids_.data(), 0,
                               sizeof(RTCGrid), grids_.size());
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene_);
  }
  ~EmbreeGrid() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  EmbreeGrid(const EmbreeGrid&) = delete;
  EmbreeGrid& operator=(const EmbreeGrid&) = delete;

  // Hit distance and the (normalised) geometric normal, or t < 0 for a miss.
  double Hit(const double o[3], const double d[3], double t_max, double n[3]) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = static_cast<float>(o[0]), rh.ray.org_y = static_cast<float>(o[1]),
    rh.ray.org_z = static_cast<float>(o[2]);
    rh.ray.dir_x = static_cast<float>(d[0]), rh.ray.dir_y = static_cast<float>(d[1]),
    rh.ray.dir_z = static_cast<float>(d[2]);
    rh.ray.tnear = 0.0f, rh.ray.tfar = static_cast<float>(t_max);
    rh.ray.mask = 0xFFFFFFFFu, rh.ray.time = 0.0f, rh.ray.flags = 0, rh.ray.id = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -1.0;
    const double len =
        std::sqrt(double(rh.hit.Ng_x) * rh.hit.Ng_x + double(rh.hit.Ng_y) * rh.hit.Ng_y +
                  double(rh.hit.Ng_z) * rh.hit.Ng_z);
    const double sign = rh.hit.Ng_z < 0 ? -1.0 : 1.0;  // up-facing, like the caster's
    n[0] = sign * rh.hit.Ng_x / len, n[1] = sign * rh.hit.Ng_y / len,
    n[2] = sign * rh.hit.Ng_z / len;
    return rh.ray.tfar;
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<float> vertices_;
  std::vector<RTCGrid> grids_;
};

// A rough test surface: smooth long waves plus independent per-vertex noise, so cells
// are far from planar (the diagonal matters) and slopes reach about 45 degrees.
Heightfield RoughField(int nx, int ny, double cell_m, double noise_m, std::uint64_t seed) {
  Heightfield h;
  h.nx = nx, h.ny = ny, h.cell_m = cell_m;
  h.y0_m = -0.5 * (ny - 1) * cell_m;
  h.z.resize(static_cast<std::size_t>(nx) * ny);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> noise(-noise_m, noise_m);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      h.z[h.Index(i, j)] = static_cast<float>(
          0.01 * std::sin(h.x_m(i) * 7.0) * std::cos(h.y_m(j) * 5.0) + noise(rng));
  return h;
}

struct Stats {
  int rays = 0, hits = 0, both_miss = 0, disagree = 0;
  double worst_m = 0.0, worst_normal = 0.0;
};

// Casts a ray with both and accumulates the agreement.
void Compare(const HeightfieldCaster& caster, const EmbreeGrid& embree, const double o[3],
             const double d[3], double t_max, Stats& s) {
  ++s.rays;
  HeightfieldCaster::Hit hit;
  const bool ours = caster.Intersect(o, d, 0.0, t_max, &hit);
  double n[3];
  const double t = embree.Hit(o, d, t_max, n);
  if (!ours && t < 0) {
    ++s.both_miss;
    return;
  }
  if (ours != (t >= 0)) {
    ++s.disagree;
    ADD_FAILURE() << "hit/miss differs: caster " << ours << " (t " << hit.t << "), embree t " << t
                  << ", ray o (" << o[0] << ", " << o[1] << ", " << o[2] << ") d (" << d[0] << ", "
                  << d[1] << ", " << d[2] << ")";
    return;
  }
  ++s.hits;
  s.worst_m = std::max(s.worst_m, std::abs(hit.t - t));
  const double len = std::sqrt(hit.normal[0] * hit.normal[0] + hit.normal[1] * hit.normal[1] +
                               hit.normal[2] * hit.normal[2]);
  double dot = 0.0;
  for (int c = 0; c < 3; ++c) dot += hit.normal[c] / len * n[c];
  s.worst_normal = std::max(s.worst_normal, 1.0 - dot);
}

// Unit direction at elevation `el` (negative: downward) and azimuth `az`.
void Direction(double el, double az, double d[3]) {
  d[0] = std::cos(el) * std::cos(az), d[1] = std::cos(el) * std::sin(az), d[2] = std::sin(el);
}

TEST(HeightfieldCasterTest, AgreesWithEmbreeOnRandomRays) {
  const Heightfield h = RoughField(601, 401, 0.001, 0.0008, 7);  // 0.6 m x 0.4 m at 1 mm
  const HeightfieldCaster caster(h, 0.0);  // no ground beyond the edge: Embree has none
  const EmbreeGrid embree(h);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double x1 = h.x_m(h.nx - 1), y0 = h.y0_m, y1 = h.y_m(h.ny - 1);
  Stats steep, grazing, lines, below, outside;
  for (int k = 0; k < 4000; ++k) {
    double o[3], d[3];
    // Steep and oblique views from above (elevation 5 to 90 degrees down).
    o[0] = x1 * uni(rng), o[1] = y0 + (y1 - y0) * uni(rng), o[2] = 0.05 + 0.3 * uni(rng);
    Direction(-(5 + 85 * uni(rng)) * kPi / 180, 2 * kPi * uni(rng), d);
    Compare(caster, embree, o, d, 10.0, steep);
    // Grazing: 0.2 to 3 degrees, starting just above the relief.
    o[0] = x1 * uni(rng), o[1] = y0 + (y1 - y0) * uni(rng), o[2] = 0.012 + 0.004 * uni(rng);
    Direction(-(0.2 + 2.8 * uni(rng)) * kPi / 180, 2 * kPi * uni(rng), d);
    Compare(caster, embree, o, d, 10.0, grazing);
    // Exactly along grid lines (the stripe truth's laser rays at whole cells).
    const int i = 1 + static_cast<int>((h.nx - 2) * uni(rng));
    const int j = 1 + static_cast<int>((h.ny - 2) * uni(rng));
    o[0] = h.x_m(i), o[1] = h.y_m(j), o[2] = 0.1;
    const double el = -(10 + 70 * uni(rng)) * kPi / 180;
    Direction(el, (k % 4) * 0.5 * kPi, d);
    if (k % 4 == 1 || k % 4 == 3) d[0] = 0.0;  // exact zeros, as the truth rays have
    if (k % 4 == 0 || k % 4 == 2) d[1] = 0.0;
    Compare(caster, embree, o, d, 10.0, lines);
    // From below the surface, upward.
    o[0] = x1 * uni(rng), o[1] = y0 + (y1 - y0) * uni(rng), o[2] = -0.05;
    Direction((10 + 80 * uni(rng)) * kPi / 180, 2 * kPi * uni(rng), d);
    Compare(caster, embree, o, d, 10.0, below);
    // Rays that miss: upward from above, or passing outside the extent.
    o[0] = x1 * uni(rng), o[1] = y0 + (y1 - y0) * uni(rng), o[2] = 0.05;
    Direction((1 + 80 * uni(rng)) * kPi / 180, 2 * kPi * uni(rng), d);
    Compare(caster, embree, o, d, 10.0, outside);
    o[0] = -0.05 - 0.2 * uni(rng), o[1] = y0 + (y1 - y0) * uni(rng), o[2] = 0.1;
    Direction(-(20 + 60 * uni(rng)) * kPi / 180, kPi * (0.5 + uni(rng)), d);  // away from it
    Compare(caster, embree, o, d, 10.0, outside);
  }
  for (const Stats* s : {&steep, &grazing, &lines, &below, &outside}) {
    EXPECT_EQ(s->disagree, 0);
    EXPECT_LT(s->worst_m, 1e-4);
  }
  // Rays along grid lines hit on a cell edge, where either neighbouring triangle's
  // normal is right; elsewhere the normals agree.
  for (const Stats* s : {&steep, &grazing, &below}) EXPECT_LT(s->worst_normal, 1e-4);
  // The categories test what they claim: most steep, line and upward-from-below rays hit
  // (the others leave the extent first), the last category never does, grazing rays do
  // both.
  EXPECT_GT(steep.hits, 1500);
  EXPECT_GT(lines.hits, 2000);
  EXPECT_GT(below.hits, 2000);
  EXPECT_EQ(outside.hits, 0);
  EXPECT_GT(outside.both_miss, 7000);
  EXPECT_GT(grazing.hits, 500);
  EXPECT_GT(grazing.both_miss, 500);
  std::printf("worst |t - t_embree|: steep %.2e, grazing %.2e, lines %.2e, below %.2e m\n",
              steep.worst_m, grazing.worst_m, lines.worst_m, below.worst_m);
}

TEST(HeightfieldCasterTest, AgreesWithEmbreeOnGeneratedDirt) {
  TerrainConfig c;
  c.base.type = TerrainSurface::kDirt;
  c.size_m = {0.5, 0.3};
  c.resolution_m = 0.001;
  const Terrain t = GenerateTerrain(c, 5);
  const HeightfieldCaster caster(t.height, 0.0);
  const EmbreeGrid embree(t.height);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Stats s;
  // A camera 0.27 m up looking 25 to 65 degrees down, as the default head does.
  for (int k = 0; k < 5000; ++k) {
    const double o[3] = {0.5 * uni(rng), -0.15 + 0.3 * uni(rng), 0.27};
    double d[3];
    Direction(-(25 + 40 * uni(rng)) * kPi / 180, 2 * kPi * uni(rng), d);
    Compare(caster, embree, o, d, 10.0, s);
  }
  EXPECT_EQ(s.disagree, 0);
  EXPECT_LT(s.worst_m, 1e-4);
  EXPECT_GT(s.hits, 1000);
}

// Rows of pinhole cameras (320 x 240, f = 450 px) at random poses as fans: every ray
// agrees with its own Intersect and with Embree — rows that the sweep takes and rows it
// must refuse (looking straight down through the nadir, a shuffled row, a row bent out
// of its plane).
TEST(HeightfieldCasterTest, FanAgreesWithSingleRaysAndEmbree) {
  const Heightfield h = RoughField(801, 601, 0.001, 0.0005, 9);  // 0.8 m x 0.6 m at 1 mm
  const HeightfieldCaster caster(h, 0.0);
  const EmbreeGrid embree(h);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  constexpr int kWidth = 320, kHeight = 240;
  int rays = 0, hits = 0, disagree = 0;
  double worst_single = 0.0, worst_embree = 0.0;
  for (int camera = 0; camera < 12; ++camera) {
    // Pitch down 20-70 degrees (the last camera straight down), any yaw and roll.
    const double pitch = camera == 11 ? kPi / 2 : (20 + 50 * uni(rng)) * kPi / 180;
    const double yaw = 2 * kPi * uni(rng), roll = (uni(rng) - 0.5) * kPi / 3;
    const double o[3] = {0.2 + 0.4 * uni(rng), -0.1 + 0.2 * uni(rng), 0.2 + 0.1 * uni(rng)};
    // Camera axes: forward f, right r, down b (image v); rolled about f.
    const double f[3] = {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                         -std::sin(pitch)};
    double r0[3] = {std::sin(yaw), -std::cos(yaw), 0.0};
    double b0[3] = {f[1] * r0[2] - f[2] * r0[1], f[2] * r0[0] - f[0] * r0[2],
                    f[0] * r0[1] - f[1] * r0[0]};
    double r[3], b[3];
    for (int c = 0; c < 3; ++c) {
      r[c] = std::cos(roll) * r0[c] + std::sin(roll) * b0[c];
      b[c] = -std::sin(roll) * r0[c] + std::cos(roll) * b0[c];
    }
    for (int v = 0; v < kHeight; v += 7) {
      std::vector<double> dirs(3 * kWidth);
      for (int u = 0; u < kWidth; ++u)
        for (int c = 0; c < 3; ++c)
          dirs[3 * u + c] = f[c] + (u - 159.5) / 450.0 * r[c] + (v - 119.5) / 450.0 * b[c];
      if (camera == 9 && v == 119) std::shuffle(dirs.begin(), dirs.end(), rng);  // not a fan
      if (camera == 10) dirs[3 * 100 + 2] += 0.01;  // one ray out of the plane
      std::vector<HeightfieldCaster::Hit> fan(kWidth);
      std::vector<std::uint8_t> found(kWidth);
      caster.IntersectFan(o, dirs.data(), kWidth, 10.0, fan.data(), found.data());
      for (int u = 0; u < kWidth; ++u) {
        const double* d = &dirs[3 * u];
        HeightfieldCaster::Hit single;
        const bool one = caster.Intersect(o, d, 0.0, 10.0, &single);
        double n[3];
        const double t = embree.Hit(o, d, 10.0, n);
        ++rays;
        if (one != static_cast<bool>(found[u]) || one != (t >= 0)) {
          ++disagree;
          continue;
        }
        if (!one) continue;
        ++hits;
        worst_single = std::max(worst_single, std::abs(fan[u].t - single.t));
        worst_embree = std::max(worst_embree, std::abs(fan[u].t - t));
      }
    }
  }
  EXPECT_EQ(disagree, 0);
  EXPECT_LT(worst_single, 1e-9);
  EXPECT_LT(worst_embree, 1e-4);
  EXPECT_GT(hits, rays / 2);
}

// The renderer's fans end each ray at its element hit (a blade or chip in front of the
// ground): with a limit per ray, every ray agrees with its own Intersect up to that limit —
// limits before the ray's hit (no hit, and most rays then walk nothing), just past it, and
// none — on the same cameras' rows.
TEST(HeightfieldCasterTest, FanWithALimitPerRayAgreesWithSingleRays) {
  const Heightfield h = RoughField(801, 601, 0.001, 0.0005, 9);
  const HeightfieldCaster caster(h, 0.0);
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  constexpr int kWidth = 320, kHeight = 240;
  int rays = 0, hits = 0, cut = 0, disagree = 0;
  double worst = 0.0;
  for (int camera = 0; camera < 8; ++camera) {
    const double pitch = (20 + 50 * uni(rng)) * kPi / 180;
    const double yaw = 2 * kPi * uni(rng), roll = (uni(rng) - 0.5) * kPi / 3;
    const double o[3] = {0.2 + 0.4 * uni(rng), -0.1 + 0.2 * uni(rng), 0.2 + 0.1 * uni(rng)};
    const double f[3] = {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                         -std::sin(pitch)};
    double r0[3] = {std::sin(yaw), -std::cos(yaw), 0.0};
    double b0[3] = {f[1] * r0[2] - f[2] * r0[1], f[2] * r0[0] - f[0] * r0[2],
                    f[0] * r0[1] - f[1] * r0[0]};
    double r[3], b[3];
    for (int c = 0; c < 3; ++c) {
      r[c] = std::cos(roll) * r0[c] + std::sin(roll) * b0[c];
      b[c] = -std::sin(roll) * r0[c] + std::cos(roll) * b0[c];
    }
    for (int v = 0; v < kHeight; v += 7) {
      std::vector<double> dirs(3 * kWidth), limits(kWidth);
      for (int u = 0; u < kWidth; ++u) {
        for (int c = 0; c < 3; ++c)
          dirs[3 * u + c] = f[c] + (u - 159.5) / 450.0 * b[c] + (v - 119.5) / 450.0 * r[c];
        // The limit: none, or where the unlimited ray hits times 0.3-1.1 (an element up to
        // 70 % of the way in front, or just behind the ground).
        HeightfieldCaster::Hit full;
        const double pick = uni(rng);
        limits[u] = caster.Intersect(o, &dirs[3 * u], 0.0, 10.0, &full) && pick < 0.8
                        ? full.t * (0.3 + 0.8 * uni(rng))
                        : 10.0;
      }
      std::vector<HeightfieldCaster::Hit> fan(kWidth);
      std::vector<std::uint8_t> found(kWidth);
      caster.IntersectFan(o, dirs.data(), kWidth, limits.data(), fan.data(), found.data());
      for (int u = 0; u < kWidth; ++u) {
        HeightfieldCaster::Hit single;
        const bool one = caster.Intersect(o, &dirs[3 * u], 0.0, limits[u], &single);
        ++rays;
        cut += limits[u] < 10.0 && !one;
        if (one != static_cast<bool>(found[u])) {
          ++disagree;
          continue;
        }
        if (!one) continue;
        ++hits;
        worst = std::max(worst, std::abs(fan[u].t - single.t));
      }
    }
  }
  EXPECT_EQ(disagree, 0);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(hits, rays / 5);
  EXPECT_GT(cut, rays / 5);
}

// The sun's clear heights are conservative: from every point above its block's clear
// height the caster finds no ground toward the sun; they are not trivially high: over
// rolling ground most points a few millimetres above it pass, while many points just
// above the ground do meet it (the test could fail); and a point below the clear height
// that Intersect finds clear is allowed (the bound is conservative).
TEST(HeightfieldCasterTest, ClearHeightsTowardTheSunAreConservative) {
  // Bumps 1 cm high every 10 cm (slopes up to 30 degrees), so a low sun puts points beside
  // them in shadow that lie above their own block, plus 0.5 mm noise.
  Heightfield h = RoughField(601, 401, 0.001, 0.0005, 5);
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i)
      h.z[h.Index(i, j)] += static_cast<float>(0.01 * std::sin(h.x_m(i) * 60.0) *
                                               std::cos(h.y_m(j) * 40.0));
  const HeightfieldCaster caster(h);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (const double elevation_deg : {15.0, 40.0, 75.0, 90.0}) {
    for (int a = 0; a < 3; ++a) {
      const double el = elevation_deg * kPi / 180, az = 2 * kPi * uni(rng);
      const double sun[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                             std::sin(el)};
      const std::vector<float> clear = caster.ClearHeights(sun);
      ASSERT_EQ(clear.size(), caster.levels().front().max_z.size());
      int above = 0, passed = 0, shadowed = 0, wrong = 0;
      for (int n = 0; n < 20000; ++n) {
        const double x = h.x_m(h.nx - 1) * uni(rng), y = h.y_m(0) + h.y_m(h.ny - 1) * 2 * uni(rng);
        const double o[3] = {x, y, h.Sample(x, y) + 0.02 * uni(rng) * uni(rng) + 1e-5};
        const bool hit = caster.Intersect(o, sun, 2e-5, 1e9, nullptr);
        shadowed += hit;
        if (o[2] > h.Sample(x, y) + 0.003) ++above, passed += caster.AboveClearHeight(clear, o);
        if (caster.AboveClearHeight(clear, o) && hit) ++wrong;
      }
      EXPECT_EQ(wrong, 0) << elevation_deg << " deg";
      if (elevation_deg >= 40) {
        EXPECT_GT(passed, above / 2) << elevation_deg << " deg";
      }
      if (elevation_deg <= 40) {
        EXPECT_GT(shadowed, 20) << elevation_deg << " deg";
      }
    }
  }
  // A sun at or below the horizon: no height is clear.
  const double low[3] = {1.0, 0.0, 0.0};
  const std::vector<float> none = caster.ClearHeights(low);
  const double high[3] = {0.1, 0.0, 1.0};
  EXPECT_FALSE(caster.AboveClearHeight(none, high));
}

TEST(HeightfieldCasterTest, GroundContinuesBeyondTheEdgeAsTheBorderExtruded) {
  // A tilted plane z = 0.01 x + 0.02 y on [0, 0.2] x [-0.1, 0.1]: beyond x = 0.2 the
  // ground is z = 0.002 + 0.02 y (flat across the edge, the border's slope along it).
  Heightfield h;
  h.nx = 201, h.ny = 201, h.cell_m = 0.001, h.y0_m = -0.1;
  h.z.resize(static_cast<std::size_t>(h.nx) * h.ny);
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i)
      h.z[h.Index(i, j)] = static_cast<float>(0.01 * h.x_m(i) + 0.02 * h.y_m(j));
  const HeightfieldCaster caster(h, 5.0);
  const HeightfieldCaster no_ground(h, 0.0);
  // Straight down at x = 1.5 m, y = 0.05 m, from z = 1 m.
  const double o[3] = {1.5, 0.05, 1.0}, down[3] = {0, 0, -1};
  HeightfieldCaster::Hit hit;
  ASSERT_TRUE(caster.Intersect(o, down, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.t, 1.0 - (0.002 + 0.02 * 0.05), 1e-9);
  EXPECT_NEAR(hit.normal[0], 0.0, 1e-6);
  EXPECT_NEAR(hit.normal[1], -0.02, 1e-5);
  EXPECT_FALSE(no_ground.Intersect(o, down, 0.0, 10.0, nullptr));
  // Beyond a corner the ground is flat at the corner's height.
  const double oc[3] = {-2.0, -3.0, 1.0};
  ASSERT_TRUE(caster.Intersect(oc, down, 0.0, 10.0, &hit));
  EXPECT_NEAR(hit.t, 1.0 - (0.0 + 0.02 * -0.1), 1e-9);
  // An oblique ray from inside the terrain out over the edge: analytic plane beyond it.
  const double oo[3] = {0.1, 0.0, 0.3};
  double d[3];
  Direction(-10.0 * kPi / 180, 0.0, d);  // +x, 10 degrees down: meets z = 0.002 at x ≈ 1.79
  ASSERT_TRUE(caster.Intersect(oo, d, 0.0, 10.0, &hit));
  const double expected = (0.3 - 0.002) / std::sin(10.0 * kPi / 180);
  EXPECT_NEAR(hit.t, expected, 1e-9);
  // And past `beyond_m` there is none.
  const HeightfieldCaster short_ground(h, 1.0);
  EXPECT_FALSE(short_ground.Intersect(oo, d, 0.0, 10.0, nullptr));
}

TEST(HeightfieldCasterTest, BoundsHoldEveryVertex) {
  const Heightfield h = RoughField(300, 130, 0.002, 0.003, 2);
  const HeightfieldCaster caster(h);
  const auto [lo, hi] = std::minmax_element(h.z.begin(), h.z.end());
  EXPECT_EQ(caster.min_z(), *lo);
  EXPECT_EQ(caster.max_z(), *hi);
  const HeightfieldCaster::Level& l1 = caster.levels().front();
  ASSERT_EQ(l1.side_cells, 8);
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i) {
      // Every block whose cells touch the vertex bounds it.
      const int bi = std::min(i / 8, l1.nx - 1), bj = std::min(j / 8, l1.ny - 1);
      const std::size_t b = static_cast<std::size_t>(bj) * l1.nx + bi;
      ASSERT_LE(l1.min_z[b], h.z[h.Index(i, j)]);
      ASSERT_GE(l1.max_z[b], h.z[h.Index(i, j)]);
    }
}

TEST(HeightfieldCasterTest, RejectsBadInputWithTheValues) {
  Heightfield h;
  h.nx = 1, h.ny = 5;
  h.z.resize(5);
  try {
    HeightfieldCaster caster(h);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1 x 5"), std::string::npos) << e.what();
  }
  const Heightfield ok = RoughField(10, 10, 0.001, 0.001, 1);
  try {
    HeightfieldCaster caster(ok, -1.0);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roughscan::sim
