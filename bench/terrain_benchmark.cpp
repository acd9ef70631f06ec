// Terrain build budgets (docs/design.md §8): a 2 m x 4 m grass terrain at 1 mm in < 10 s and
// < 4 GB; a 10 m x 20 m navigation terrain (lawn with a winding dirt path) in < 30 s and
// < 8 GB; the quickstart's 2 m x 1 m fBm at 1 mm, the set-up of one short run, in < 0.3 s
// on 2 cores (docs/performance.md). Each build runs in a child process so its peak memory
// (ru_maxrss) is its own; the child reports wall time, CPU time and peak memory through a pipe.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include <benchmark/benchmark.h>

#include "bench/dry_run.hpp"
#include "sim/simulator.hpp"

namespace roughscan::sim {
namespace {

struct BuildFigures {
  double wall_s = 0, cpu_s = 0, peak_rss_gb = 0;
  double triangles = 0, instances = 0;
};

BuildFigures BuildInChild(const TerrainConfig& config) {
  int fd[2];
  BuildFigures f;
  if (pipe(fd) != 0) return f;
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const auto t0 = std::chrono::steady_clock::now();
    auto world = World::Build(config, 1);
    BuildFigures out;
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    out.cpu_s = ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec +
                ru.ru_stime.tv_usec * 1e-6;
    out.peak_rss_gb = ru.ru_maxrss / 1e6;  // kB -> GB
    out.triangles = static_cast<double>(world->terrain().elements.triangle_count());
    out.instances = static_cast<double>(world->terrain().instances.size());
    const ssize_t n = write(fd[1], &out, sizeof out);
    _exit(n == sizeof out ? 0 : 1);
  }
  close(fd[1]);
  const ssize_t n = read(fd[0], &f, sizeof f);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (n != sizeof f) f = BuildFigures{};
  return f;
}

void Report(benchmark::State& state, const TerrainConfig& c) {
  BuildFigures f;
  for (auto _ : state) {
    f = BuildInChild(c);
    state.SetIterationTime(f.wall_s);
  }
  state.counters["cpu_s"] = f.cpu_s;
  state.counters["peak_rss_gb"] = f.peak_rss_gb;
  state.counters["estimate_gb"] = EstimateTerrainBytes(c) / 1e9;
  state.counters["explicit_triangles"] = f.triangles;
  state.counters["tile_instances"] = f.instances;
  if (f.wall_s <= 0) state.SkipWithError("terrain build failed in the child process");
}

void BM_BuildGrass2x4At1mm(benchmark::State& state) {
  TerrainConfig c;
  c.base.type = TerrainSurface::kGrass;
  c.size_m = {bench::Extent(2.0, 0.5), bench::Extent(4.0, 0.5)};
  c.resolution_m = 0.001;
  Report(state, c);
}
BENCHMARK(BM_BuildGrass2x4At1mm)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

void BM_BuildNavigation10x20At5mm(benchmark::State& state) {
  TerrainConfig c;
  c.base.type = TerrainSurface::kGrass;
  c.size_m = {bench::Extent(10.0, 2.0), bench::Extent(20.0, 2.0)};
  c.resolution_m = 0.005;
  RegionConfig path;
  path.type = RegionShape::kPath, path.surface = RegionSurface::kDirt, path.width_m = 0.4,
  path.amplitude_m = 1.5, path.wavelength_m = 8.0;
  c.regions = {path};
  Report(state, c);
}
BENCHMARK(BM_BuildNavigation10x20At5mm)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// scenarios/quickstart.yaml's terrain: 2 m x 1 m of fBm (RMS 5 mm, H 0.7) at 1 mm, 2 M cells.
void BM_BuildQuickstart2x1At1mm(benchmark::State& state) {
  TerrainConfig c;
  c.base.type = TerrainSurface::kFbm;
  c.base.rms_height_m = 0.005;
  c.base.hurst = 0.7;
  c.size_m = {bench::Extent(2.0, 0.5), bench::Extent(1.0, 0.5)};
  c.resolution_m = 0.001;
  Report(state, c);
}
BENCHMARK(BM_BuildQuickstart2x1At1mm)
    ->Iterations(bench::Iterations(5))
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roughscan::sim
