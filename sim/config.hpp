// Scenario sections the simulator reads: terrain, sensor, lighting, platform. Keys, units
// and ranges are listed once in VisitFields (see core/config_schema.hpp); DESIGN.md §7
// fixes the contract keys, the rest are ours (docs/scenarios.md is generated from this).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/config_schema.hpp"

namespace roughscan::sim {

// A region laid over the base surface, with its own class (ground-truth class map).
struct RegionConfig {
  std::string type{"strip"};      // strip | path | patch
  std::string surface{"dirt"};    // a surface class name
  // strip: a band perpendicular to x from x_from_m to x_to_m (the robot drives along +x).
  double x_from_m{0.5};
  double x_to_m{0.8};
  // path: a winding band of width_m along a sinusoid through the terrain.
  double width_m{0.3};
  double amplitude_m{1.0};
  double wavelength_m{8.0};
  // patch: a disc at center_m with radius_m.
  std::array<double, 2> center_m{0.0, 0.0};
  double radius_m{0.5};

  template <class V>
  void VisitFields(V& v) {
    v.Field("type", type, {.doc = "region shape", .choices = "strip|path|patch"});
    v.Field("surface", surface,
            {.doc = "surface class inside the region",
             .choices = "smooth|dirt|grass|mulch|gravel|coarse_gravel|rough_paper|fbm"});
    v.Field("x_from_m", x_from_m, {.doc = "strip: start along x", .unit = "m", .min = -1e4, .max = 1e4});
    v.Field("x_to_m", x_to_m, {.doc = "strip: end along x", .unit = "m", .min = -1e4, .max = 1e4});
    v.Field("width_m", width_m, {.doc = "path: width", .unit = "m", .min = 0, .min_exclusive = true, .max = 100});
    v.Field("amplitude_m", amplitude_m, {.doc = "path: lateral amplitude of the winding", .unit = "m", .min = 0, .max = 100});
    v.Field("wavelength_m", wavelength_m, {.doc = "path: wavelength of the winding", .unit = "m", .min = 0, .min_exclusive = true, .max = 1e4});
    v.Field("center_m", center_m, {.doc = "patch: centre [x, y]", .unit = "m", .min = -1e4, .max = 1e4});
    v.Field("radius_m", radius_m, {.doc = "patch: radius", .unit = "m", .min = 0, .min_exclusive = true, .max = 1e3});
  }
};

struct TerrainBaseConfig {
  std::string type{"fbm"};  // smooth|dirt|grass|mulch|gravel|coarse_gravel|rough_paper|fbm|heightmap
  double rms_height_m{0.005};  // fbm: RMS height of the fractal field
  double hurst{0.7};           // fbm: Hurst exponent H (PSD ~ f^-(2H+2))
  std::string file;            // heightmap: single-channel image
  double cell_m{0.001};        // heightmap: ground size of one pixel
  double height_scale{1.0};    // heightmap: metres per pixel value unit

  template <class V>
  void VisitFields(V& v) {
    v.Field("type", type,
            {.doc = "base surface",
             .choices = "smooth|dirt|grass|mulch|gravel|coarse_gravel|rough_paper|fbm|heightmap"});
    v.Field("rms_height_m", rms_height_m,
            {.doc = "fbm: RMS height of the field", .unit = "m", .min = 0, .max = 1});
    v.Field("hurst", hurst,
            {.doc = "fbm: Hurst exponent", .min = 0, .min_exclusive = true, .max = 1});
    v.Field("file", file,
            {.doc = "heightmap: single-channel image (EXR, TIFF, PFM, 16-bit PNG)",
             .is_path = true});
    v.Field("cell_m", cell_m,
            {.doc = "heightmap: ground size of one pixel", .unit = "m", .min = 0, .min_exclusive = true, .max = 10});
    v.Field("height_scale", height_scale,
            {.doc = "heightmap: metres per stored unit", .unit = "m", .min = 0, .min_exclusive = true, .max = 1e4});
  }
};

struct TerrainConfig {
  TerrainBaseConfig base;
  std::array<double, 2> size_m{2.0, 1.0};  // [x (travel), y (lateral)]
  double resolution_m{0.001};
  std::vector<RegionConfig> regions;

  template <class V>
  void VisitFields(V& v) {
    v.Section("base", base, "the surface everywhere outside the regions");
    v.Field("size_m", size_m,
            {.doc = "terrain extent [x (travel), y (lateral)]", .unit = "m", .min = 0.05, .max = 1000});
    v.Field("resolution_m", resolution_m,
            {.doc = "heightfield cell size", .unit = "m", .min = 0.0001, .max = 0.1});
    v.List("regions", regions, "regions with another surface class laid over the base");
  }
};

struct CameraConfig {
  int width_px{320};
  int height_px{240};
  double focal_px{450.0};
  double fps{10.0};

  template <class V>
  void VisitFields(V& v) {
    v.Field("width_px", width_px, {.doc = "image width", .unit = "px", .min = 16, .max = 8192});
    v.Field("height_px", height_px, {.doc = "image height", .unit = "px", .min = 16, .max = 8192});
    v.Field("focal_px", focal_px,
            {.doc = "focal length (used when no calibration file is given)", .unit = "px",
             .min = 0, .min_exclusive = true, .max = 1e5});
    v.Field("fps", fps, {.doc = "frame rate", .unit = "1/s", .min = 0, .min_exclusive = true, .max = 1000});
  }
};

struct LaserConfig {
  double power_mw{1.0};
  double wavelength_nm{650.0};
  int stripes{1};

  template <class V>
  void VisitFields(V& v) {
    v.Field("power_mw", power_mw,
            {.doc = "optical power of each stripe", .unit = "mW", .min = 0, .min_exclusive = true, .max = 10000});
    v.Field("wavelength_nm", wavelength_nm,
            {.doc = "laser wavelength", .unit = "nm", .min = 380, .max = 1100});
    v.Field("stripes", stripes, {.doc = "parallel stripes", .min = 1, .max = 8});
  }
};

struct SensorConfig {
  CameraConfig camera;
  LaserConfig laser;
  std::string calibration;  // empty: the default head (core::DefaultCalibration)

  template <class V>
  void VisitFields(V& v) {
    v.Section("camera", camera, "the colour camera");
    v.Section("laser", laser, "the laser stripe generator");
    v.Field("calibration", calibration,
            {.doc = "calibration YAML (path relative to the scenario file); empty: the default head",
             .is_path = true});
  }
};

struct SunConfig {
  double irradiance_w_m2{0.0};
  double elevation_deg{45.0};
  double azimuth_deg{0.0};

  template <class V>
  void VisitFields(V& v) {
    v.Field("irradiance_w_m2", irradiance_w_m2,
            {.doc = "direct solar irradiance on a surface facing the sun (broadband)", .unit = "W/m^2", .min = 0, .max = 1500});
    v.Field("elevation_deg", elevation_deg, {.doc = "sun elevation above the horizon", .unit = "deg", .min = 0, .max = 90});
    v.Field("azimuth_deg", azimuth_deg, {.doc = "sun azimuth from the world +x axis, counter-clockwise", .unit = "deg", .min = -360, .max = 360});
  }
};

struct LightingConfig {
  SunConfig sun;
  template <class V>
  void VisitFields(V& v) {
    v.Section("sun", sun, "direct sunlight");
  }
};

struct JitterConfig {
  double vertical_std_m{0.0};
  double roll_std_deg{0.0};
  template <class V>
  void VisitFields(V& v) {
    v.Field("vertical_std_m", vertical_std_m, {.doc = "vertical bounce of the head (std)", .unit = "m", .min = 0, .max = 0.2});
    v.Field("roll_std_deg", roll_std_deg, {.doc = "roll of the head (std)", .unit = "deg", .min = 0, .max = 30});
  }
};

struct PlatformConfig {
  double speed_m_s{0.1};
  JitterConfig jitter;
  template <class V>
  void VisitFields(V& v) {
    v.Field("speed_m_s", speed_m_s, {.doc = "forward speed", .unit = "m/s", .min = 0, .max = 10});
    v.Section("jitter", jitter, "mechanical jitter of the sensor head");
  }
};

}  // namespace roughscan::sim
