#include "app/scenario_layout.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>

#include "core/base/math.hpp"
#include "core/base/surface_class.hpp"
#include "sim/path_layout.hpp"

namespace roughscan::app {

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The class a region surface lays (sim::SurfaceOfType without the simulator library).
core::SurfaceClass ClassOf(sim::RegionSurface s) {
  const auto i = static_cast<std::size_t>(s);
  return i < core::kMeasurableClasses.size() ? core::kMeasurableClasses[i]
                                             : core::SurfaceClass::kUnknown;
}

std::string RegionKey(std::size_t i) { return "terrain.regions." + std::to_string(i); }

// Centre y and heading of a path region's centre line at x.
void PathPoseAt(const sim::RegionConfig& r, double x, double& y, double& heading_rad) {
  if (r.centre_line == sim::PathCentreLine::kRandom) {
    y = r.layout->CentreYAt(x);
    heading_rad = r.layout->HeadingAt(x);
    return;
  }
  // y = A sin(k x), dy/dx = A k cos(k x) with k = 2 pi / lambda.
  const double k = 2 * core::kPi / r.wavelength_m;
  y = r.amplitude_m * std::sin(k * x);
  heading_rad = std::atan(r.amplitude_m * k * std::cos(k * x));
}

// The start pose must lie on the terrain (the simulator renders no ground elsewhere).
void CheckStartOnTerrain(const Scenario& s) {
  const sim::PlatformConfig& p = s.platform;
  const auto& size = s.terrain.size_m;
  if (!(p.start_x_m >= 0 && p.start_x_m <= size[0]))
    throw core::ConfigError("platform.start_x_m", "start pose is off the terrain (x from 0 to " +
                                                      Num(size[0]) + " m), got " +
                                                      Num(p.start_x_m));
  if (!(std::abs(p.start_y_m) <= 0.5 * size[1]))
    throw core::ConfigError("platform.start_y_m",
                            "start pose is off the terrain (y from " + Num(-0.5 * size[1]) +
                                " to " + Num(0.5 * size[1]) + " m), got " + Num(p.start_y_m) +
                                (p.start_on_path ? " (derived from the path)" : ""));
}

// No patch of an untraversable class may cover the start pose of a navigation run.
void CheckStartClear(const Scenario& s) {
  std::set<core::SurfaceClass> traversable;
  for (const std::string& name : s.navigation.traversable_classes)
    traversable.insert(core::ParseSurfaceClass(name).value_or(core::SurfaceClass::kUnknown));
  const double x = s.platform.start_x_m, y = s.platform.start_y_m;
  for (std::size_t i = s.terrain.regions.size(); i-- > 0;) {
    const sim::RegionConfig& r = s.terrain.regions[i];
    if (r.type != sim::RegionShape::kPatch) continue;
    const double dx = x - r.center_m[0], dy = y - r.center_m[1];
    if (dx * dx + dy * dy >= r.radius_m * r.radius_m) continue;
    if (traversable.count(ClassOf(r.surface))) return;  // the top one is passable
    throw core::ConfigError(RegionKey(i) + ".center_m",
                            "a " + std::string(core::ChoiceName(r.surface)) + " patch (radius " +
                                Num(r.radius_m) + " m at [" + Num(r.center_m[0]) + ", " +
                                Num(r.center_m[1]) + "]) covers the start pose (" + Num(x) + ", " +
                                Num(y) + ")");
  }
}

}  // namespace

void ResolveLayouts(Scenario& s) {
  // Draw each random path and collect its surroundings (appended after the typed regions,
  // so the typed regions keep their keys).
  std::vector<sim::RegionConfig> generated;
  const std::size_t typed = s.terrain.regions.size();
  for (std::size_t i = 0; i < typed; ++i) {
    sim::RegionConfig& r = s.terrain.regions[i];
    if (r.type != sim::RegionShape::kPath || r.centre_line != sim::PathCentreLine::kRandom)
      continue;
    const sim::PathLayoutSpec spec{.region = &r,
                                   .region_key = RegionKey(i),
                                   .terrain_size_m = s.terrain.size_m,
                                   .base = s.terrain.base.type,
                                   .start_x_m = s.platform.start_x_m,
                                   .seed = r.layout_seed ? r.layout_seed : s.seed};
    auto layout = std::make_shared<sim::PathLayout>(sim::DrawPathLayout(spec));
    for (sim::RegionConfig& g : sim::DrawPathSurroundings(*layout, spec)) generated.push_back(g);
    r.layout = std::move(layout);
  }
  for (sim::RegionConfig& g : generated) s.terrain.regions.push_back(std::move(g));
  // The start pose from the first path: on its centre line at start_x_m, along it.
  if (s.platform.start_on_path) {
    const sim::RegionConfig* path = nullptr;
    for (const sim::RegionConfig& r : s.terrain.regions)
      if (!path && r.type == sim::RegionShape::kPath) path = &r;
    if (!path)
      throw core::ConfigError("platform.start_on_path",
                              "needs a path region in terrain.regions, got none");
    double heading_rad = 0.0;
    PathPoseAt(*path, s.platform.start_x_m, s.platform.start_y_m, heading_rad);
    s.platform.start_heading_deg = heading_rad * core::kRadToDeg;
  }
  // Checks on the drawn layout (the simulator's terrain only).
  if (s.backend != "sim") return;
  CheckStartOnTerrain(s);
  if (s.navigation.enabled) CheckStartClear(s);
}

}  // namespace roughscan::app
