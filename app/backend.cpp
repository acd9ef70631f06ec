#include "app/backend.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "app/report.hpp"
#include "app/sweep.hpp"
#include "app/sweep_store.hpp"
#include "app/verbs.hpp"
#include "core/measure/stripe_window.hpp"
#include "hw/replay.hpp"
#include "hw/sensor_head.hpp"

namespace roughscan::app {

namespace {

// Every laser plane must meet the ground inside the image, and no two may coincide or cross
// there (core::AutoStripeWindows, core::CheckPlanesApart); the message names the file or,
// for the default head, the keys that place the planes.
void CheckLaserPlanesInView(const Scenario& scenario, const core::Calibration& calibration) {
  try {
    core::AutoStripeWindows(calibration, scenario.processing.max_height_m);
  } catch (const std::invalid_argument& e) {
    if (!scenario.sensor.calibration.empty())
      throw InputError(scenario.source.Where("sensor.calibration") +
                       ": key 'sensor.calibration' (" + scenario.sensor.calibration +
                       ") cannot be used: " + e.what());
    throw InputError(scenario.source.Where("sensor.laser") +
                     ": keys 'sensor.laser.stripes' / 'sensor.laser.stripe_spacing_m' / "
                     "'sensor.laser.ahead_m' place the default head's planes where they cannot "
                     "be used (with 'sensor.camera.height_m' / 'sensor.camera.look_down_deg'): " +
                     e.what());
  }
}

}  // namespace

core::Calibration CalibrationFor(const Scenario& scenario) {
  const auto& camera = scenario.sensor.camera;
  if (scenario.sensor.calibration.empty()) {
    const core::Calibration calibration =
        core::DefaultCalibrationFor(scenario.sensor.Description());
    CheckLaserPlanesInView(scenario, calibration);
    return calibration;
  }
  // A calibration file: its camera must be the scenario's camera.
  core::Calibration calibration;
  try {
    calibration = core::LoadCalibration(scenario.sensor.calibration);
    calibration.Validate();
  } catch (const std::exception& e) {
    throw InputError(scenario.source.Where("sensor.calibration") +
                     ": key 'sensor.calibration' cannot be used: " + e.what());
  }
  if (calibration.camera.width_px != camera.width_px ||
      calibration.camera.height_px != camera.height_px)
    throw InputError(
        scenario.source.Where("sensor.calibration") + ": key 'sensor.calibration' describes a " +
        std::to_string(calibration.camera.width_px) + "x" +
        std::to_string(calibration.camera.height_px) + " px camera but sensor.camera is " +
        std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px) + " px");
  if (static_cast<int>(calibration.lasers.size()) != scenario.sensor.laser.stripes)
    throw InputError(scenario.source.Where("sensor.calibration") +
                     ": key 'sensor.calibration' has " + std::to_string(calibration.lasers.size()) +
                     " laser planes but sensor.laser.stripes is " +
                     std::to_string(scenario.sensor.laser.stripes));
  CheckLaserPlanesInView(scenario, calibration);
  return calibration;
}

namespace {

// A terrain of the cache, read from the file's mapped pages (no copy of its bytes before
// they are parsed: a character-wise read of the file was a twentieth of a short run's CPU);
// nothing when the entry is missing or is not a whole terrain.
std::optional<sim::Terrain> ReadCachedTerrain(const std::filesystem::path& entry) {
  const int fd = ::open(entry.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  void* map = MAP_FAILED;
  if (::fstat(fd, &st) == 0 && st.st_size > 0)
    map = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) return std::nullopt;
  const auto size = static_cast<std::size_t>(st.st_size);
  ::madvise(map, size, MADV_SEQUENTIAL);
  std::optional<sim::Terrain> terrain =
      sim::DeserializeTerrain(std::string_view(static_cast<const char*>(map), size));
  ::munmap(map, size);
  return terrain;
}

// The world of a simulated scenario, through the terrain cache when there is one
// (MakeBackend).
std::shared_ptr<const sim::World> BuildWorld(const Scenario& scenario,
                                             const std::filesystem::path& cache) {
  namespace fs = std::filesystem;
  if (cache.empty() || scenario.terrain.base.type == sim::TerrainSurface::kHeightmap)
    return sim::World::Build(scenario.terrain, scenario.seed);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const auto exe_size = ec ? 0 : fs::file_size(exe, ec);
  const auto exe_time = ec ? 0 : fs::last_write_time(exe, ec).time_since_epoch().count();
  const std::string identity = ScenarioToJson(scenario)["terrain"].dump() + "|seed " +
                               std::to_string(scenario.seed) + "|exe " + exe.string() + " " +
                               std::to_string(exe_size) + " " + std::to_string(exe_time);
  char key[32];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(Fnv1a64(identity)));
  const fs::path entry = cache / (std::string(key) + ".terrain");
  if (std::optional<sim::Terrain> t = ReadCachedTerrain(entry))
    return sim::World::Build(scenario.terrain, std::move(*t));
  sim::Terrain terrain = sim::GenerateTerrain(scenario.terrain, scenario.seed);
  // A cache that cannot be written costs the next run a build, nothing else.
  try {
    fs::create_directories(cache, ec);
    WriteFileAtomic(entry, sim::SerializeTerrain(terrain));
  } catch (const std::exception&) {
  }
  return sim::World::Build(scenario.terrain, std::move(terrain));
}

}  // namespace

Backend MakeBackend(const Scenario& scenario, const core::Calibration& calibration,
                    const std::filesystem::path& terrain_cache) {
  Backend backend;
  backend.name = scenario.backend;
  // The simulator: an immutable world from the terrain, and one run's simulator on it.
  if (scenario.backend == "sim") {
    // A terrain the scenario describes but that cannot be built (too large for memory,
    // a corrupt heightmap) is bad input: the key's file:line:column and the reason.
    try {
      backend.world = BuildWorld(scenario, terrain_cache);
    } catch (const core::ConfigError& e) {
      throw InputError(scenario.source.Where(e.key()) + ": " + e.what());
    }
    auto simulator = std::make_shared<sim::Simulator>(backend.world, scenario.ToSimConfig(),
                                                      calibration, scenario.seed);
    backend.simulator = simulator.get();
    backend.platform = simulator.get();
    backend.head = std::move(simulator);
    return backend;
  }
  // The real head: camera, pan/tilt, laser switch of the `hardware:` section. A device
  // that is absent or busy is bad input (exit 2), named in one line.
  if (scenario.backend == "hw") {
    try {
      // The core description of the head and its exposure loop, as the simulator gets
      // them (zero size/rate in `hardware.camera` mean the scenario's camera).
      backend.head = std::make_shared<hw::HardwareSensorHead>(
          scenario.hardware, scenario.sensor.Description(), scenario.sensor.camera.exposure_control,
          calibration);
    } catch (const hw::DeviceUnavailable& e) {
      throw InputError(std::string("backend 'hw': ") + e.what());
    }
    return backend;
  }
  // A recording: its frames, with the recorded pan/tilt, exposure and laser state.
  if (scenario.backend.rfind("replay:", 0) == 0) {
    std::shared_ptr<hw::Replay> replay;
    try {
      replay = std::make_shared<hw::Replay>(scenario.backend.substr(7));
    } catch (const std::runtime_error& e) {
      throw InputError(scenario.source.Where("backend") + ": " + e.what());
    }
    const core::CameraIntrinsics& recorded = replay->calibration().camera;
    if (recorded.width_px != calibration.camera.width_px ||
        recorded.height_px != calibration.camera.height_px)
      throw InputError(scenario.source.Where("backend") + ": recording " +
                       scenario.backend.substr(7) + " is " + std::to_string(recorded.width_px) +
                       "x" + std::to_string(recorded.height_px) + " px but sensor.camera is " +
                       std::to_string(calibration.camera.width_px) + "x" +
                       std::to_string(calibration.camera.height_px) + " px");
    backend.recording_notes = replay->recording().warnings;
    backend.head = std::move(replay);
    // A simulator recording keeps its truth (app/recorded_truth.hpp): the replay is scored.
    if (const std::string dir = scenario.backend.substr(7); HasRecordedTruth(dir))
      backend.recorded_truth = std::make_shared<RecordedTruth>(dir);
    return backend;
  }
  throw InputError(scenario.source.Where("backend") + ": key 'backend' value '" + scenario.backend +
                   "' is not available in this build (available: sim, hw, replay:DIR)");
}

core::Calibration PipelineCalibration(const Scenario& scenario, const Backend& backend,
                                      const core::Calibration& scenario_calibration) {
  if (!scenario.sensor.calibration.empty() || !backend.head) return scenario_calibration;
  return backend.head->calibration();
}

core::RoughnessPipeline& BuildPipeline(std::optional<core::RoughnessPipeline>& slot,
                                       const Scenario& scenario,
                                       const core::Calibration& calibration,
                                       const core::PipelineOptions& options) {
  try {
    slot.emplace(calibration, scenario.processing, options);
  } catch (const core::ConfigError& e) {
    throw InputError(scenario.source.Where(e.key()) + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    // The motion patch is planned beside the stripe windows (core/measure/pipeline.hpp).
    const std::string& window = scenario.processing.stripe_window;
    throw InputError(scenario.source.Where("processing.stripe_window") +
                     ": key 'processing.stripe_window' (" + window +
                     ") leaves no room for the motion search (" + e.what() + "). Fix: " +
                     (window == "auto" ? std::string("a smaller processing.max_height_m")
                                       : std::string("a narrower window, or 'auto'")));
  }
  return *slot;
}

}  // namespace roughscan::app
