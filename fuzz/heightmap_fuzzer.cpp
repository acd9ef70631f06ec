// libFuzzer target: heightmap files through the simulator's reader (sim::GenerateTerrain
// with terrain.base.type heightmap, which reads the file with OpenImageIO after the
// silent PNG check of io/png_check.hpp). The first input byte picks the file name's
// extension (png, tif, exr, pfm: OpenImageIO picks its reader by it first), the rest is
// the file. The reader must either build a terrain whose heights are all finite or throw
// core::ConfigError for key terrain.base.file naming the file; nothing else may escape.
// The seed corpus (fuzz/corpus/heightmap_fuzzer/) is written by the project itself:
// tests/reliability/heightmap_corpus_test.cpp, from hw::WriteImage files.
#include <cmath>
#include <cstdint>
#include <exception>
#include <string>

#include "core/base/config_schema.hpp"
#include "fuzz/fuzz_support.hpp"
#include "sim/terrain.hpp"

namespace {

using roughscan::fuzz::Fail;

constexpr const char* kExtensions[] = {"png", "tif", "exr", "pfm"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const roughscan::fuzz::ScratchDir dir;
  if (size == 0) return 0;
  const std::string name = std::string("hm.") + kExtensions[data[0] % 4];
  const std::string file = dir.Write(name, roughscan::fuzz::AsText(data + 1, size - 1)).string();

  // A small terrain (10 x 10 cells), and a memory cap that refuses a header claiming a
  // huge image before its pixels are allocated.
  roughscan::sim::TerrainConfig config;
  config.base.type = roughscan::sim::TerrainSurface::kHeightmap;
  config.base.file = file;
  config.size_m = {0.05, 0.05};
  config.resolution_m = 0.005;
  config.max_memory_gb = 0.25;
  try {
    const roughscan::sim::Terrain terrain = roughscan::sim::GenerateTerrain(config, 1);
    for (float h : terrain.height.z)
      if (!std::isfinite(h)) Fail("heightmap gave a non-finite terrain height");
  } catch (const roughscan::core::ConfigError& e) {
    if (e.key() != "terrain.base.file") Fail("refused under key " + e.key() + ": " + e.what());
    if (std::string(e.what()).find(file) == std::string::npos)
      Fail(std::string("refusal does not name the file: ") + e.what());
  } catch (const std::exception& e) {
    Fail(std::string("unexpected exception: ") + e.what());
  }
  return 0;
}
