// Renderer budget (docs/design.md §8): a 320 x 240 frame with the laser, sun and sun shadows
// on this 2-core machine >= 100 frames/s; with 4 motion-blur samples >= 25 frames/s.
// Arguments: motion-blur samples, render threads (tbb::global_control; the image does
// not depend on it). Reported per wall-clock second (UseRealTime), plus the process CPU
// time per frame (all threads), which tells a loaded machine from a slow renderer: with
// one thread it is what the frame costs on an idle core.
#include <ctime>
#include <map>
#include <memory>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "bench/dry_run.hpp"
#include "sim/simulator.hpp"

namespace roughscan::sim {
namespace {

// A 3 m x 1 m terrain at 1 mm (0.8 m in a dry run, bench/dry_run.hpp) of one surface class,
// built once per class and shared by its cases (a World is immutable; each case has its own
// Simulator). The robot starts at x = 0.2 m and drives 10 mm per frame (0.1 m/s, 10
// frames/s); the camera sees 0.13-0.57 m ahead, so the iteration counts keep every frame on
// the terrain (200 frames: 2.0 m).
SimConfig Scene(TerrainSurface surface = TerrainSurface::kDirt) {
  SimConfig c;
  c.terrain.base.type = surface;
  c.terrain.size_m = {bench::Extent(3.0, 0.8), 1.0};
  c.terrain.resolution_m = 0.001;
  return c;
}

std::shared_ptr<const World> SharedWorld(TerrainSurface surface = TerrainSurface::kDirt) {
  static std::map<TerrainSurface, std::shared_ptr<const World>> worlds;
  std::shared_ptr<const World>& world = worlds[surface];
  if (!world) world = World::Build(Scene(surface).terrain, 1);
  return world;
}

// One frame's capture (render, exposure, truth) of `surface` with the laser, the sun and
// its shadows, `blur` motion-blur samples and `threads` TBB threads.
void RenderFrames(benchmark::State& state, TerrainSurface surface, int blur, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  SimConfig c = Scene(surface);
  c.lighting.sun.irradiance_w_m2 = 800.0;
  c.lighting.sun.elevation_deg = 40.0;
  c.lighting.sun.azimuth_deg = 60.0;
  c.sensor.laser.power_mw = 1.0;
  c.sensor.camera.motion_blur_samples = blur;
  Simulator sim(SharedWorld(surface), c, DefaultCalibrationFor(c.sensor), 1);
  core::Frame frame;
  sim.Capture(frame);  // warm-up (settles the exposure controller)
  const std::clock_t cpu0 = std::clock();
  for (auto _ : state) {
    sim.Capture(frame);
    benchmark::DoNotOptimize(frame.bgr.data);
  }
  const double cpu_s = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_frame"] = 1e3 * cpu_s / static_cast<double>(state.iterations());
  state.counters["threads"] = threads;
}

void BM_RenderFrame(benchmark::State& state) {
  RenderFrames(state, TerrainSurface::kDirt, static_cast<int>(state.range(0)),
               static_cast<int>(state.range(1)));
}
BENCHMARK(BM_RenderFrame)
    ->ArgNames({"blur", "threads"})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Iterations(bench::Iterations(200))
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderFrame)
    ->ArgNames({"blur", "threads"})
    ->Args({4, 1})
    ->Args({4, 2})
    ->Iterations(bench::Iterations(100))
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Every surface class the renderer draws differently: dirt and fBm (heightfield only),
// gravel (stones in the heightfield), grass blades and mulch chips (Embree triangles over
// the heightfield). Argument `class` is sim::TerrainSurface (1 dirt, 2 grass, 3 mulch,
// 4 gravel, 7 fbm).
void BM_RenderSurface(benchmark::State& state) {
  RenderFrames(state, static_cast<TerrainSurface>(state.range(0)), static_cast<int>(state.range(1)),
               static_cast<int>(state.range(2)));
}
BENCHMARK(BM_RenderSurface)
    ->ArgNames({"class", "blur", "threads"})
    ->ArgsProduct(
        {{static_cast<int>(TerrainSurface::kDirt), static_cast<int>(TerrainSurface::kGrass),
          static_cast<int>(TerrainSurface::kMulch), static_cast<int>(TerrainSurface::kGravel),
          static_cast<int>(TerrainSurface::kFbm)},
         {1},
         {1, 2}})
    ->Iterations(bench::Iterations(200))
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderSurface)
    ->ArgNames({"class", "blur", "threads"})
    ->ArgsProduct(
        {{static_cast<int>(TerrainSurface::kDirt), static_cast<int>(TerrainSurface::kGrass),
          static_cast<int>(TerrainSurface::kMulch), static_cast<int>(TerrainSurface::kGravel),
          static_cast<int>(TerrainSurface::kFbm)},
         {4},
         {2}})
    ->Iterations(bench::Iterations(100))
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roughscan::sim
