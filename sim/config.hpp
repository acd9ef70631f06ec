// Scenario sections the simulator reads: terrain, sensor, lighting, platform. Keys, units
// and ranges are listed once in VisitFields (see core/config_schema.hpp); docs/design.md §7
// fixes the contract keys, the rest are ours (docs/scenarios.md is generated from this).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/base/choice.hpp"
#include "core/base/config_schema.hpp"
#include "core/base/sensor_description.hpp"
#include "core/base/surface_class.hpp"
#include "core/measure/exposure_control.hpp"
#include "sim/camera_optics.hpp"

namespace roughscan::sim {

// terrain.regions.N.type: the shape of a region.
enum class RegionShape { kStrip, kPath, kPatch };
inline constexpr core::ChoiceTable<RegionShape, 3> kRegionShapeNames{
    {{RegionShape::kStrip, "strip"}, {RegionShape::kPath, "path"}, {RegionShape::kPatch, "patch"}}};
constexpr const auto& ChoiceNames(RegionShape) { return kRegionShapeNames; }

// terrain.regions.N.centre_line: how a path's centre line is drawn.
enum class PathCentreLine { kSine, kRandom };
inline constexpr core::ChoiceTable<PathCentreLine, 2> kPathCentreLineNames{
    {{PathCentreLine::kSine, "sine"}, {PathCentreLine::kRandom, "random"}}};
constexpr const auto& ChoiceNames(PathCentreLine) { return kPathCentreLineNames; }

struct PathLayout;  // sim/path_layout.hpp

// terrain.base.type: one of the paper's surface classes (core::kMeasurableClasses, in that
// order and spelling), the fractal field (fbm), or a heightmap file.
enum class TerrainSurface {
  kSmooth,
  kDirt,
  kGrass,
  kMulch,
  kGravel,
  kCoarseGravel,
  kRoughPaper,
  kFbm,
  kHeightmap
};
// terrain.regions.N.surface: the same, without the heightmap (a file gives the base only);
// the values are those of TerrainSurface (ToTerrainSurface).
enum class RegionSurface {
  kSmooth,
  kDirt,
  kGrass,
  kMulch,
  kGravel,
  kCoarseGravel,
  kRoughPaper,
  kFbm
};

namespace detail {
// The first N entries of the terrain surface table: the classes under their core names,
// then "fbm" and "heightmap".
template <class E, std::size_t N>
constexpr core::ChoiceTable<E, N> SurfaceNames() {
  core::ChoiceTable<E, N> table{};
  constexpr std::size_t kClasses = core::kMeasurableClasses.size();
  for (std::size_t i = 0; i < N; ++i) {
    table[i].value = static_cast<E>(i);
    table[i].name = i < kClasses ? core::ChoiceName(core::kMeasurableClasses[i])
                                 : (i == kClasses ? "fbm" : "heightmap");
  }
  return table;
}
}  // namespace detail

inline constexpr auto kTerrainSurfaceNames = detail::SurfaceNames<TerrainSurface, 9>();
inline constexpr auto kRegionSurfaceNames = detail::SurfaceNames<RegionSurface, 8>();
constexpr const auto& ChoiceNames(TerrainSurface) { return kTerrainSurfaceNames; }
constexpr const auto& ChoiceNames(RegionSurface) { return kRegionSurfaceNames; }

constexpr TerrainSurface ToTerrainSurface(RegionSurface s) {
  return static_cast<TerrainSurface>(s);
}

// The base type that lays the measurable class `c` everywhere; throws for kUnknown.
constexpr TerrainSurface TerrainSurfaceOf(core::SurfaceClass c) {
  for (std::size_t i = 0; i < core::kMeasurableClasses.size(); ++i)
    if (core::kMeasurableClasses[i] == c) return static_cast<TerrainSurface>(i);
  throw std::invalid_argument("surface class 'unknown' has no terrain");
}

// A region laid over the base surface, with its own class (ground-truth class map).
struct RegionConfig {
  RegionShape type{RegionShape::kStrip};
  RegionSurface surface{RegionSurface::kDirt};
  // strip: a band perpendicular to x from x_from_m to x_to_m (the robot drives along +x).
  double x_from_m{0.5};
  double x_to_m{0.8};
  // path: a winding band of width_m along a sinusoid through the terrain (centre_line:
  // sine), or along a seeded random curve (centre_line: random, sim/path_layout.hpp) with
  // bends no tighter than min_bend_radius_m, a width within width_range_m and seeded
  // patches and rock obstacles beside it.
  double width_m{0.3};
  double amplitude_m{1.0};
  double wavelength_m{8.0};
  PathCentreLine centre_line{PathCentreLine::kSine};
  double min_bend_radius_m{2.0};
  std::array<double, 2> width_range_m{0.8, 1.2};
  std::uint64_t layout_seed{0};  // 0: the scenario's seed
  int patches{6};
  int obstacles{0};
  // patch: a disc at center_m with radius_m.
  std::array<double, 2> center_m{0.0, 0.0};
  double radius_m{0.5};
  // Not a key: the drawn layout of a random path (the scenario loader draws it).
  std::shared_ptr<const PathLayout> layout;

  template <class V>
  void VisitFields(V& v) {
    v.Field("type", type, {.doc = "region shape"});
    v.Field("surface", surface, {.doc = "surface class inside the region"});
    v.Field("x_from_m", x_from_m,
            {.doc = "strip: start along x", .unit = "m", .min = -1e4, .max = 1e4});
    v.Field("x_to_m", x_to_m, {.doc = "strip: end along x", .unit = "m", .min = -1e4, .max = 1e4});
    v.Field("width_m", width_m,
            {.doc = "path: width", .unit = "m", .min = 0, .min_exclusive = true, .max = 100});
    v.Field("amplitude_m", amplitude_m,
            {.doc = "path: lateral amplitude of the winding", .unit = "m", .min = 0, .max = 100});
    v.Field("wavelength_m", wavelength_m,
            {.doc = "path: wavelength of the winding",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 1e4});
    v.Field("centre_line", centre_line,
            {.doc = "path: sinusoid (amplitude_m, wavelength_m, width_m) or a seeded random "
                    "curve (min_bend_radius_m, width_range_m, patches, obstacles)"});
    v.Field("min_bend_radius_m", min_bend_radius_m,
            {.doc = "random path: smallest bend radius of the centre line",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 1000});
    v.Field(
        "width_range_m", width_range_m,
        {.doc = "random path: [narrowest, widest] width", .unit = "m", .min = 0.01, .max = 100});
    v.Field("layout_seed", layout_seed,
            {.doc = "random path: seed of the layout (0: the scenario's seed)"});
    v.Field("patches", patches,
            {.doc = "random path: seeded gravel, mulch, grass and rock patches beside it",
             .min = 0,
             .max = 100});
    v.Field("obstacles", obstacles,
            {.doc = "random path: seeded rocks (coarse gravel) reaching into its edges",
             .min = 0,
             .max = 100});
    v.Field("center_m", center_m,
            {.doc = "patch: centre [x, y]", .unit = "m", .min = -1e4, .max = 1e4});
    v.Field("radius_m", radius_m,
            {.doc = "patch: radius", .unit = "m", .min = 0, .min_exclusive = true, .max = 1e3});
  }
};

struct TerrainBaseConfig {
  TerrainSurface type{TerrainSurface::kFbm};
  double rms_height_m{0.005};  // fbm: RMS height of the fractal field
  double hurst{0.7};           // fbm: Hurst exponent H (PSD ~ f^-(2H+2))
  std::string file;            // heightmap: single-channel image
  double cell_m{0.001};        // heightmap: ground size of one pixel
  double height_scale{1.0};    // heightmap: metres per pixel value unit
  // fbm: correlation length xi of the spectrum C (1 + (f xi)^2)^-(H+1): self-affine
  // (PSD ~ f^-(2H+2)) at scales below xi, flat above it, so the RMS height is that of an
  // unbounded field and does not grow with the terrain size.
  double correlation_length_m{1.0};

  template <class V>
  void VisitFields(V& v) {
    v.Field("type", type, {.doc = "base surface"});
    v.Field("rms_height_m", rms_height_m,
            {.doc = "fbm: RMS height of the field", .unit = "m", .min = 0, .max = 1});
    v.Field("hurst", hurst,
            {.doc = "fbm: Hurst exponent", .min = 0, .min_exclusive = true, .max = 1});
    v.Field(
        "file", file,
        {.doc = "heightmap: single-channel image (EXR, TIFF, PFM, 16-bit PNG)", .is_path = true});
    v.Field("cell_m", cell_m,
            {.doc = "heightmap: ground size of one pixel",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 10});
    v.Field("height_scale", height_scale,
            {.doc = "heightmap: metres per stored unit",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 1e4});
    v.Field("correlation_length_m", correlation_length_m,
            {.doc = "fbm: correlation length (self-affine below it, flat spectrum above)",
             .unit = "m",
             .min = 0.001,
             .max = 1e4});
  }
};

struct TerrainConfig {
  TerrainBaseConfig base;
  std::array<double, 2> size_m{2.0, 1.0};  // [x (travel), y (lateral)]
  double resolution_m{0.001};
  std::vector<RegionConfig> regions;
  // Terrains whose estimated memory exceeds this are refused before anything is allocated.
  double max_memory_gb{8.0};
  // Above this area, grass blades and mulch chips are tiled (instances of a few element
  // tiles) instead of generated one by one; see docs/terrain.md.
  double tile_elements_above_m2{20.0};

  template <class V>
  void VisitFields(V& v) {
    v.Section("base", base, "the surface everywhere outside the regions");
    v.Field(
        "size_m", size_m,
        {.doc = "terrain extent [x (travel), y (lateral)]", .unit = "m", .min = 0.05, .max = 1000});
    v.Field("resolution_m", resolution_m,
            {.doc = "heightfield cell size", .unit = "m", .min = 0.0001, .max = 0.1});
    v.List("regions", regions, "regions with another surface class laid over the base");
    v.Field("tile_elements_above_m2", tile_elements_above_m2,
            {.doc = "terrains larger than this tile their grass blades and mulch chips",
             .unit = "m^2",
             .min = 0,
             .max = 1e7});
    v.Field("max_memory_gb", max_memory_gb,
            {.doc = "refuse terrains whose estimated memory exceeds this",
             .unit = "GB",
             .min = 0.01,
             .max = 4096});
  }
};

// The simulated camera: the core description (size, focal length, rate, start exposure)
// and the exposure loop every backend runs (core/measure/exposure_control.hpp), plus the
// simulator's radiometric model (EMVA 1288, sim/camera_model.hpp).
struct CameraConfig : core::CameraDescription {
  core::ExposureControlConfig exposure_control;
  // Optics and sensor (EMVA 1288 model).
  double f_number{2.0};
  double pixel_pitch_m{5.6e-6};
  double full_well_e{10000.0};
  double read_noise_e{12.0};
  double dark_current_e_s{50.0};
  double ir_cut_nm{660.0};         // 50 % point of the IR-cut filter edge
  double bandpass_nm{0.0};         // FWHM of a narrow band-pass filter at the laser; 0: none
  bool bandpass_in_surveys{true};  // false: the filter swings out while the laser is off
  bool white_balance{true};        // daylight white balance for the scene's sun and sky
  bool bayer{false};               // RGGB mosaic + OpenCV demosaicing instead of 3 values/pixel
  int motion_blur_samples{1};      // time samples inside the exposure
  // What a real camera adds (sim/camera_optics.hpp, docs/simulator.md); all off by default.
  bool speckle{false};           // laser speckle, grain 2.44 lambda N on the sensor
  double focus_distance_m{0.0};  // thin-lens focus distance; 0: every depth in focus
  double blooming{0.0};          // fraction of the charge above full well that spills over
  PixelFormat pixel_format{PixelFormat::kRgb};
  int jpeg_quality{80};           // MJPEG quality (pixel_format mjpeg)
  double rolling_shutter_s{0.0};  // readout time from the first row to the last; 0: global

  template <class V>
  void VisitFields(V& v) {
    core::CameraDescription::VisitFields(v);
    v.Section("exposure_control", exposure_control,
              "the automatic exposure/gain loop (the same in sim and hw)");
    v.Field("f_number", f_number, {.doc = "lens f-number", .min = 0.5, .max = 64});
    v.Field("pixel_pitch_m", pixel_pitch_m,
            {.doc = "pixel pitch", .unit = "m", .min = 1e-7, .max = 1e-4});
    v.Field("full_well_e", full_well_e,
            {.doc = "full-well capacity", .unit = "e-", .min = 100, .max = 1e7});
    v.Field("read_noise_e", read_noise_e,
            {.doc = "read noise (std)", .unit = "e-", .min = 0, .max = 1000});
    v.Field("dark_current_e_s", dark_current_e_s,
            {.doc = "dark current", .unit = "e-/s", .min = 0, .max = 1e6});
    v.Field("ir_cut_nm", ir_cut_nm,
            {.doc = "IR-cut filter edge (50 %)", .unit = "nm", .min = 550, .max = 1100});
    v.Field("bandpass_nm", bandpass_nm,
            {.doc = "FWHM of a band-pass filter centred on the laser; 0: no filter",
             .unit = "nm",
             .min = 0,
             .max = 400});
    v.Field("bandpass_in_surveys", bandpass_in_surveys,
            {.doc = "the band-pass filter stays in front of the lens while the laser is off "
                    "(false: a flip mount swings it out with the laser, so the laser-off "
                    "survey views keep their colour)"});
    v.Field("white_balance", white_balance,
            {.doc = "white balance for the scenario's sun and sky"});
    v.Field("bayer", bayer, {.doc = "RGGB Bayer mosaic with OpenCV demosaicing"});
    v.Field("motion_blur_samples", motion_blur_samples,
            {.doc = "time samples inside the exposure (motion blur)", .min = 1, .max = 64});
    v.Field("speckle", speckle,
            {.doc = "laser speckle (grain 2.44 wavelength x f-number on the sensor)"});
    v.Field("focus_distance_m", focus_distance_m,
            {.doc = "thin-lens focus distance (defocus blur from f-number and depth); 0: all "
                    "depths in focus",
             .unit = "m",
             .min = 0,
             .max = 1000});
    v.Field("blooming", blooming,
            {.doc = "fraction of the charge above full well that spills into the 4 neighbours",
             .min = 0,
             .max = 1});
    v.Field("pixel_format", pixel_format, {.doc = "how frames are delivered"});
    v.Field("jpeg_quality", jpeg_quality,
            {.doc = "JPEG quality of pixel_format mjpeg", .min = 1, .max = 100});
    v.Field("rolling_shutter_s", rolling_shutter_s,
            {.doc = "rolling shutter: time from the first row's exposure to the last's; 0: "
                    "global shutter",
             .unit = "s",
             .min = 0,
             .max = 1});
  }

  // Cross-field rules; throws core::ConfigError naming the key.
  void Validate() const {
    if (focus_distance_m > 0 && focus_distance_m <= focal_px * pixel_pitch_m)
      throw core::ConfigError("sensor.camera.focus_distance_m",
                              "must exceed the focal length focal_px x pixel_pitch_m (" +
                                  std::to_string(focal_px * pixel_pitch_m) + " m), got " +
                                  std::to_string(focus_distance_m));
    if (rolling_shutter_s > 1.0 / fps)
      throw core::ConfigError("sensor.camera.rolling_shutter_s",
                              "must not exceed one frame period (" + std::to_string(1.0 / fps) +
                                  " s), got " + std::to_string(rolling_shutter_s));
    if (!exposure_control.enabled && exposure_s > 1.0 / fps)
      throw core::ConfigError("sensor.camera.exposure_s",
                              "must not exceed one frame period (" + std::to_string(1.0 / fps) +
                                  " s), got " + std::to_string(exposure_s));
  }
};

// The simulated laser: the core description (wavelength, planes of the default head) and
// the simulator's model of the light sheet.
struct LaserConfig : core::LaserDescription {
  double power_mw{1.0};
  double fan_deg{60.0};       // full fan angle of the cylindrical lens
  double thickness_m{0.001};  // FWHM of the Gaussian line profile

  template <class V>
  void VisitFields(V& v) {
    v.Field("power_mw", power_mw,
            {.doc = "optical power of each stripe; 0 renders laser-off frames (a dark laser)",
             .unit = "mW",
             .min = 0,
             .max = 10000});
    core::LaserDescription::VisitFields(v);
    v.Field("fan_deg", fan_deg,
            {.doc = "full fan angle of the stripe", .unit = "deg", .min = 1, .max = 170});
    v.Field("thickness_m", thickness_m,
            {.doc = "FWHM of the Gaussian line profile", .unit = "m", .min = 1e-5, .max = 0.05});
  }
};

struct SensorConfig {
  CameraConfig camera;
  LaserConfig laser;
  std::string calibration;  // empty: the default head (core::DefaultCalibration)

  // What the other backends (hardware head, replay) and the core see of it.
  core::SensorDescription Description() const { return {camera, laser, calibration}; }

  template <class V>
  void VisitFields(V& v) {
    v.Section("camera", camera, "the colour camera");
    v.Section("laser", laser, "the laser stripe generator");
    v.Field(
        "calibration", calibration,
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
            {.doc = "direct solar irradiance on a surface facing the sun (broadband)",
             .unit = "W/m^2",
             .min = 0,
             .max = 1500});
    v.Field("elevation_deg", elevation_deg,
            {.doc = "sun elevation above the horizon", .unit = "deg", .min = 0, .max = 90});
    v.Field("azimuth_deg", azimuth_deg,
            {.doc = "sun azimuth from the world +x axis, counter-clockwise",
             .unit = "deg",
             .min = -360,
             .max = 360});
  }
};

struct SkyConfig {
  double irradiance_w_m2{20.0};
  template <class V>
  void VisitFields(V& v) {
    v.Field("irradiance_w_m2", irradiance_w_m2,
            {.doc = "diffuse sky irradiance on a horizontal surface (broadband); 20: deep shade",
             .unit = "W/m^2",
             .min = 0,
             .max = 1000});
  }
};

struct LightingConfig {
  SunConfig sun;
  SkyConfig sky;
  template <class V>
  void VisitFields(V& v) {
    v.Section("sun", sun, "direct sunlight");
    v.Section("sky", sky, "diffuse skylight (ambient)");
  }
};

struct JitterConfig {
  double vertical_std_m{0.0};
  double roll_std_deg{0.0};
  double pitch_std_deg{0.0};
  template <class V>
  void VisitFields(V& v) {
    v.Field("vertical_std_m", vertical_std_m,
            {.doc = "vertical bounce of the head (std)", .unit = "m", .min = 0, .max = 0.2});
    v.Field("roll_std_deg", roll_std_deg,
            {.doc = "roll of the head (std)", .unit = "deg", .min = 0, .max = 30});
    v.Field("pitch_std_deg", pitch_std_deg,
            {.doc = "pitch of the head (std)", .unit = "deg", .min = 0, .max = 30});
  }
};

// Sinusoidal vibration of the head (motor, chassis): z += a sin(2 pi f t + phi), roll too.
struct VibrationConfig {
  double amplitude_m{0.0};
  double roll_amplitude_deg{0.0};
  double frequency_hz{15.0};
  template <class V>
  void VisitFields(V& v) {
    v.Field("amplitude_m", amplitude_m,
            {.doc = "vertical vibration amplitude", .unit = "m", .min = 0, .max = 0.1});
    v.Field("roll_amplitude_deg", roll_amplitude_deg,
            {.doc = "roll vibration amplitude", .unit = "deg", .min = 0, .max = 30});
    v.Field("frequency_hz", frequency_hz,
            {.doc = "vibration frequency", .unit = "Hz", .min = 0, .max = 1000});
  }
};

struct PlatformConfig {
  double speed_m_s{0.1};
  // Start pose in the world (terrain x from 0 to size_x, y from -size_y/2 to size_y/2).
  double start_x_m{0.2};
  double start_y_m{0.0};
  double start_heading_deg{0.0};
  // Derive start_y_m and start_heading_deg from the first path region at start_x_m (its
  // centre line and tangent); the scenario loader does it.
  bool start_on_path{false};
  // Wheels: rigid chassis on four wheels; bounce, roll and pitch follow the terrain under
  // them. Axles at x = front_axle_x_m and front_axle_x_m - wheelbase_m (robot frame).
  bool follow_terrain{true};
  double wheelbase_m{0.3};
  double track_m{0.3};
  double front_axle_x_m{0.0};
  double wheel_radius_m{0.05};
  JitterConfig jitter;
  VibrationConfig vibration;
  template <class V>
  void VisitFields(V& v) {
    v.Field("speed_m_s", speed_m_s, {.doc = "forward speed", .unit = "m/s", .min = 0, .max = 10});
    v.Field("start_x_m", start_x_m,
            {.doc = "start position along the terrain", .unit = "m", .min = -1e4, .max = 1e4});
    v.Field(
        "start_y_m", start_y_m,
        {.doc = "start lateral position (0: centre line)", .unit = "m", .min = -1e4, .max = 1e4});
    v.Field("start_heading_deg", start_heading_deg,
            {.doc = "start heading from +x, counter-clockwise",
             .unit = "deg",
             .min = -360,
             .max = 360});
    v.Field("start_on_path", start_on_path,
            {.doc = "start on the first path region's centre line at start_x_m, along it "
                    "(start_y_m and start_heading_deg are derived)"});
    v.Field("follow_terrain", follow_terrain,
            {.doc = "bounce, roll and pitch from the wheels on the terrain"});
    v.Field("wheelbase_m", wheelbase_m,
            {.doc = "distance between the axles", .unit = "m", .min = 0.01, .max = 10});
    v.Field("track_m", track_m,
            {.doc = "distance between left and right wheels", .unit = "m", .min = 0.01, .max = 10});
    v.Field("front_axle_x_m", front_axle_x_m,
            {.doc = "front axle position in the robot frame", .unit = "m", .min = -10, .max = 10});
    v.Field("wheel_radius_m", wheel_radius_m,
            {.doc = "wheel radius (smooths the terrain under it)",
             .unit = "m",
             .min = 0.005,
             .max = 2});
    v.Section("jitter", jitter, "mechanical jitter of the sensor head");
    v.Section("vibration", vibration, "periodic vibration of the sensor head");
  }
};

}  // namespace roughscan::sim
