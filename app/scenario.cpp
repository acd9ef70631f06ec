#include "app/scenario.hpp"

namespace roughscan::app {

std::string ScenarioSource::Where(const std::string& dotted_key) const {
  // Walk up the dotted path ("a.b.c" -> "a.b" -> "a") to the nearest recorded key.
  std::string key = dotted_key;
  while (true) {
    const auto it = locations.find(key);
    if (it != locations.end()) {
      const Location& loc = it->second;
      if (loc.line <= 0) return loc.origin;
      return loc.origin + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column);
    }
    const auto dot = key.rfind('.');
    if (dot == std::string::npos) break;
    key.resize(dot);
  }
  return file.empty() ? std::string("scenario") : file.string();
}

void Scenario::Validate() const {
  // The name is the default output folder (out/<name>): a path in it would write elsewhere.
  if (name.empty() || name == "." || name == ".." ||
      name.find_first_of(std::string("/\\\0\n\r", 5)) != std::string::npos)
    throw core::ConfigError("name", "must be a plain name without '/', '\\' or line breaks, "
                                    "not '.' or '..' (it names the output folder out/<name>), "
                                    "got '" + name + "'");
  // replay:DIR needs a folder.
  if (backend.rfind("replay:", 0) == 0 && backend.size() == 7)
    throw core::ConfigError("backend", "must name the recording folder: 'replay:DIR'");
  // A heightmap terrain needs its image.
  if (terrain.base.type == sim::TerrainSurface::kHeightmap && terrain.base.file.empty())
    throw core::ConfigError("terrain.base.file",
                            "must name an image when terrain.base.type is 'heightmap'");
  // Regions must have a positive extent along travel.
  for (std::size_t i = 0; i < terrain.regions.size(); ++i) {
    const auto& r = terrain.regions[i];
    if (r.type == sim::RegionShape::kStrip && !(r.x_to_m > r.x_from_m))
      throw core::ConfigError("terrain.regions." + std::to_string(i) + ".x_to_m",
                              "must be greater than x_from_m (" + std::to_string(r.x_from_m) +
                                  "), got " + std::to_string(r.x_to_m));
  }
}

sim::SimConfig Scenario::ToSimConfig() const {
  sim::SimConfig config;
  config.terrain = terrain;
  config.sensor = sensor;
  config.lighting = lighting;
  config.platform = platform;
  return config;
}

}  // namespace roughscan::app
