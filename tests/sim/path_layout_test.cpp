// Seeded path layouts (sim/path_layout.hpp): determinism, the geometry the generator
// promises (bend radius, heading, width, lateral room) checked on the sampled line from
// first principles, the class map of the band, the surroundings' placement, and the bad
// input messages.
#include "sim/path_layout.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sim/terrain.hpp"

namespace roughscan::sim {
namespace {

RegionConfig RandomPath(double radius_m, double w_min = 0.8, double w_max = 1.2) {
  RegionConfig r;
  r.type = RegionShape::kPath;
  r.centre_line = PathCentreLine::kRandom;
  r.min_bend_radius_m = radius_m;
  r.width_range_m = {w_min, w_max};
  r.patches = 6;
  r.obstacles = 3;
  return r;
}

PathLayoutSpec Spec(const RegionConfig& r, std::uint64_t seed) {
  return {.region = &r,
          .region_key = "terrain.regions.0",
          .terrain_size_m = {20.0, 10.0},
          .base = TerrainSurface::kGrass,
          .start_x_m = 2.5,
          .seed = seed};
}

TEST(PathLayoutTest, SameSeedSameLayoutOtherSeedOtherLayout) {
  const RegionConfig r = RandomPath(1.0);
  const PathLayout a = DrawPathLayout(Spec(r, 7)), b = DrawPathLayout(Spec(r, 7));
  const PathLayout c = DrawPathLayout(Spec(r, 8));
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.y_m, b.y_m);
  EXPECT_EQ(a.half_width_m, b.half_width_m);
  EXPECT_NE(a.y_m, c.y_m);
  const auto pa = DrawPathSurroundings(a, Spec(r, 7)), pb = DrawPathSurroundings(b, Spec(r, 7));
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(pa[i].center_m, pb[i].center_m);
}

TEST(PathLayoutTest, BendsNoTighterThanTheRadiusAndTheTightestReachesIt) {
  // The radius from the sampled line's positions (three-point circle), not from the
  // stored headings: 1 / R = |cross(b - a, c - b)| * 2 / (|b - a| |c - b| |c - a|).
  for (double radius : {1.0, 2.5, 5.0}) {
    const RegionConfig r = RandomPath(radius);
    double tightest = 1e9;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const PathLayout p = DrawPathLayout(Spec(r, seed));
      double min_r = 1e9;
      for (std::size_t i = 2; i < p.x_m.size(); i += 1) {
        const double ax = p.x_m[i - 2], ay = p.y_m[i - 2], bx = p.x_m[i - 1], by = p.y_m[i - 1];
        const double cx = p.x_m[i], cy = p.y_m[i];
        const double cross = (bx - ax) * (cy - by) - (by - ay) * (cx - bx);
        const double k = 2 * std::abs(cross) /
                         (std::hypot(bx - ax, by - ay) * std::hypot(cx - bx, cy - by) *
                          std::hypot(cx - ax, cy - ay));
        if (k > 0) min_r = std::min(min_r, 1 / k);
      }
      EXPECT_GE(min_r, 0.99 * radius) << "seed " << seed;
      tightest = std::min(tightest, min_r);
      EXPECT_NEAR(p.MinBendRadiusM(), min_r, 0.02 * radius) << "seed " << seed;
      // Monotone along x, heading within the limit, inside the lateral room, covering the
      // terrain's length.
      for (std::size_t i = 1; i < p.x_m.size(); ++i) ASSERT_GT(p.x_m[i], p.x_m[i - 1]);
      for (double h : p.heading_rad) EXPECT_LE(std::abs(h), kMaxPathHeadingRad + 1e-9);
      for (double y : p.y_m) EXPECT_LE(std::abs(y), 5.0 - kPathSideRoomM - 0.6 + 1e-9);
      EXPECT_LT(p.x_m.front(), 0.0);
      EXPECT_GT(p.x_m.back(), 20.0);
    }
    EXPECT_LT(tightest, 1.02 * radius) << "radius " << radius;
  }
}

TEST(PathLayoutTest, TheBandHasTheWidthAcrossTheCentreLine) {
  const RegionConfig r = RandomPath(1.0);
  const PathLayout p = DrawPathLayout(Spec(r, 3));
  for (std::size_t i = 100; i + 100 < p.x_m.size(); i += 97) {
    const double hw = p.half_width_m[i];
    EXPECT_GE(2 * hw, 0.8 - 1e-9);
    EXPECT_LE(2 * hw, 1.2 + 1e-9);
    // Across the line: inside 1 cm short of the edge, outside 1 cm past it.
    const double nx = -std::sin(p.heading_rad[i]), ny = std::cos(p.heading_rad[i]);
    for (double side : {-1.0, 1.0}) {
      EXPECT_TRUE(
          p.Contains(p.x_m[i] + side * (hw - 0.01) * nx, p.y_m[i] + side * (hw - 0.01) * ny))
          << i;
      // Past the edge the nearest sample may be another one (on the outside of a bend
      // it is this one); the point is outside the band either way.
      EXPECT_FALSE(
          p.Contains(p.x_m[i] + side * (hw + 0.02) * nx, p.y_m[i] + side * (hw + 0.02) * ny))
          << i;
    }
  }
}

TEST(PathLayoutTest, PatchesStayClearObstaclesReachInAndNeitherNearTheStart) {
  const RegionConfig r = RandomPath(1.5);
  const PathLayoutSpec spec = Spec(r, 5);
  const PathLayout p = DrawPathLayout(spec);
  const auto regions = DrawPathSurroundings(p, spec);
  int patches = 0, rocks = 0;
  for (const RegionConfig& d : regions) {
    ASSERT_EQ(d.type, RegionShape::kPatch);
    EXPECT_NE(d.surface, RegionSurface::kGrass);  // the base surface would not show
    EXPECT_GE(d.center_m[0] - d.radius_m, spec.start_x_m + kStartClearM);
    EXPECT_LE(std::abs(d.center_m[1]) + d.radius_m, 4.5);
    // Points of the disc inside the band, on a ring of 64 points and the centre.
    int inside = 0;
    for (int k = 0; k < 64; ++k) {
      const double a = 2 * 3.14159265358979 * k / 64;
      inside += p.Contains(d.center_m[0] + 0.999 * d.radius_m * std::cos(a),
                           d.center_m[1] + 0.999 * d.radius_m * std::sin(a));
    }
    if (d.radius_m >= 0.3) {
      ++patches;
      EXPECT_EQ(inside, 0);
    } else {
      ++rocks;
      EXPECT_EQ(d.surface, RegionSurface::kCoarseGravel);
      EXPECT_GT(inside, 0);
      EXPECT_FALSE(p.Contains(d.center_m[0], d.center_m[1]) &&
                   p.DistanceToCentre(d.center_m[0], d.center_m[1]) < 0.3);
    }
  }
  EXPECT_EQ(patches, 6);
  EXPECT_EQ(rocks, 3);
}

TEST(PathLayoutTest, TheClassMapFollowsTheDrawnBand) {
  TerrainConfig t;
  t.size_m = {20.0, 10.0};
  t.base.type = TerrainSurface::kGrass;
  RegionConfig r = RandomPath(1.0);
  r.surface = RegionSurface::kDirt;
  const PathLayout layout = DrawPathLayout(Spec(r, 2));
  r.layout = std::make_shared<PathLayout>(layout);
  t.regions = {r};
  for (double x = 0.5; x < 19.5; x += 0.37) {
    const double y = layout.CentreYAt(x);
    EXPECT_EQ(LayoutClassAt(t, x, y), core::SurfaceClass::kDirt) << x;
    EXPECT_EQ(LayoutClassAt(t, x, y + 1.5), core::SurfaceClass::kGrass) << x;
  }
  // Without a drawn layout the class map refuses (the loader draws it).
  t.regions[0].layout.reset();
  EXPECT_THROW(LayoutClassAt(t, 1.0, 0.0), std::logic_error);
}

TEST(PathLayoutTest, RefusesWhatItCannotDrawNamingTheKeyAndValue) {
  const auto message = [](const RegionConfig& r, double size_y = 10.0) {
    PathLayoutSpec spec = Spec(r, 1);
    spec.terrain_size_m[1] = size_y;
    try {
      DrawPathLayout(spec);
    } catch (const core::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(RandomPath(0.5)),
            "key 'terrain.regions.0.min_bend_radius_m' must be at least 0.8 m for a path up to "
            "1.2 m wide (half the width plus 0.2 m), got 0.5");
  EXPECT_EQ(message(RandomPath(2.0, 0.8, 8.0)),
            "key 'terrain.regions.0.width_range_m' widest width 8 m does not fit the terrain "
            "(size_m y 10 m leaves at most 7 m with 1.5 m each side)");
  EXPECT_EQ(message(RandomPath(2.0, 1.2, 0.8)),
            "key 'terrain.regions.0.width_range_m' must be [narrowest, widest], got [1.2, 0.8]");
}

}  // namespace
}  // namespace roughscan::sim
