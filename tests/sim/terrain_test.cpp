// Terrain synthesis: refusal with the estimate, the class map of regions, heightmaps
// through OpenImageIO in stored units, the classes' relief (coarse gravel smooth at small
// scales), grass blades as real geometry.
#include "sim/terrain.hpp"

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "sim/simulator.hpp"
#include "tests/core/base/choice_round_trip.hpp"

namespace roughscan::sim {
namespace {

using core::SurfaceClass;

TEST(TerrainTest, RefusesTooLargeTerrainWithTheEstimate) {
  TerrainConfig c;
  c.size_m = {100.0, 100.0};
  c.resolution_m = 0.001;
  try {
    GenerateTerrain(c, 1);
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("needs about"), std::string::npos) << what;
    EXPECT_NE(what.find("GB"), std::string::npos) << what;
  }
}

TEST(TerrainTest, RegionsMakeTheClassMap) {
  TerrainConfig c;
  c.base.type = TerrainSurface::kGrass;
  c.size_m = {1.2, 0.6};
  c.resolution_m = 0.004;
  RegionConfig strip;
  strip.type = RegionShape::kStrip, strip.surface = RegionSurface::kDirt, strip.x_from_m = 0.5,
  strip.x_to_m = 0.8;
  RegionConfig patch;
  patch.type = RegionShape::kPatch, patch.surface = RegionSurface::kGravel,
  patch.center_m = {1.0, 0.1}, patch.radius_m = 0.08;
  c.regions = {strip, patch};
  auto world = World::Build(c, 3);
  EXPECT_EQ(world->ClassAt(0.2, 0.0), SurfaceClass::kGrass);
  EXPECT_EQ(world->ClassAt(0.6, 0.2), SurfaceClass::kDirt);
  EXPECT_EQ(world->ClassAt(1.0, 0.1), SurfaceClass::kGravel);
  EXPECT_EQ(world->ClassAt(1.0, -0.2), SurfaceClass::kGrass);
  // No blades on the dirt strip, many on the lawn.
  const ElementMesh& e = world->terrain().elements;
  int on_strip = 0, on_lawn = 0;
  for (std::size_t k = 0; k < e.vertices.size() / 3; ++k) {
    const double x = e.vertices[3 * k];
    (x > 0.52 && x < 0.78 ? on_strip : on_lawn) += 1;
  }
  EXPECT_EQ(on_strip, 0);
  EXPECT_GT(on_lawn, 10000);
}

TEST(TerrainTest, HeightmapIn16BitPngKeepsStoredUnits) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "roughscan_ramp_test.png").string();
  const int w = 50, h = 20;
  std::vector<std::uint16_t> px(w * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) px[j * w + i] = static_cast<std::uint16_t>(1000 + 100 * i);
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(w, h, 1, OIIO::TypeDesc::UINT16)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT16, px.data()));
  out->close();
  TerrainConfig c;
  c.base.type = TerrainSurface::kHeightmap;
  c.base.file = path;
  c.base.cell_m = 0.01;        // 50 px = 0.49 m
  c.base.height_scale = 1e-5;  // 10 um per stored unit
  c.size_m = {0.4, 0.15};
  c.resolution_m = 0.002;
  const Terrain t = GenerateTerrain(c, 1);
  // x = 0.25 m is pixel 25: 1000 + 2500 units = 35 mm.
  EXPECT_NEAR(t.height.Sample(0.25, 0.0), 0.035, 1e-6);
  EXPECT_NEAR(t.height.Sample(0.101, 0.0) - t.height.Sample(0.1, 0.0), 0.001 * 0.1, 1e-7);
  c.base.file = "/nonexistent/dem.tif";
  try {
    GenerateTerrain(c, 1);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dem.tif"), std::string::npos) << e.what();
  }
}

TEST(TerrainTest, TruncatedTiffHeightmapIsRefused) {
  // A TIFF cut short reads "successfully" with the missing strips blank unless the reader's
  // recorded error is checked: it must be refused, naming the file.
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string full = (dir / "roughscan_dem_full.tif").string();
  const std::string cut = (dir / "roughscan_dem_cut.tif").string();
  const int w = 64, h = 64;
  std::vector<std::uint16_t> px(w * h);
  for (int k = 0; k < w * h; ++k) px[k] = static_cast<std::uint16_t>(37 * k);
  auto out = OIIO::ImageOutput::create(full);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(full, OIIO::ImageSpec(w, h, 1, OIIO::TypeDesc::UINT16)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT16, px.data()));
  out->close();
  std::filesystem::copy_file(full, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, std::filesystem::file_size(full) / 3);
  TerrainConfig c;
  c.base.type = TerrainSurface::kHeightmap;
  c.base.cell_m = 0.01;
  c.size_m = {0.5, 0.5};
  c.resolution_m = 0.005;
  c.base.file = full;
  EXPECT_NO_THROW(GenerateTerrain(c, 1));
  c.base.file = cut;
  try {
    GenerateTerrain(c, 1);
    FAIL() << "a truncated TIFF was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
  }
  std::filesystem::remove(full);
  std::filesystem::remove(cut);
}

// RMS of heights after removing the best line, over windows of n cells along x.
double DetrendedStd(const Heightfield& h, int n) {
  double sum = 0, count = 0;
  for (int j = 0; j < h.ny; j += 7)
    for (int i0 = 0; i0 + n <= h.nx; i0 += n) {
      double sx = 0, sz = 0, sxx = 0, sxz = 0;
      for (int i = 0; i < n; ++i) {
        const double z = h.z[h.Index(i0 + i, j)];
        sx += i, sz += z, sxx += double(i) * i, sxz += i * z;
      }
      const double b = (n * sxz - sx * sz) / (n * sxx - sx * sx), a = (sz - b * sx) / n;
      double r2 = 0;
      for (int i = 0; i < n; ++i) {
        const double r = h.z[h.Index(i0 + i, j)] - a - b * i;
        r2 += r * r;
      }
      sum += r2 / n, count += 1;
    }
  return std::sqrt(sum / count);
}

TEST(TerrainTest, CoarseGravelRoughnessFallsFastAtSmallScales) {
  // Smooth rock faces: from 100 mm down to 5 mm windows coarse gravel loses far more of
  // its roughness than the self-affine dirt (paper, Fig. 3 remark).
  TerrainConfig c;
  c.size_m = {0.8, 0.4};
  c.resolution_m = 0.001;
  c.base.type = TerrainSurface::kCoarseGravel;
  const Terrain gravel = GenerateTerrain(c, 8);
  c.base.type = TerrainSurface::kDirt;
  const Terrain dirt = GenerateTerrain(c, 8);
  const double g_ratio = DetrendedStd(gravel.height, 5) / DetrendedStd(gravel.height, 100);
  const double d_ratio = DetrendedStd(dirt.height, 5) / DetrendedStd(dirt.height, 100);
  EXPECT_LT(g_ratio, 0.5 * d_ratio) << g_ratio << " vs " << d_ratio;
}

TEST(TerrainTest, EveryClassBuildsWithItsClassAndColour) {
  for (std::size_t i = 0; i < core::kMeasurableClasses.size(); ++i) {
    const auto type = static_cast<TerrainSurface>(i);
    TerrainConfig c;
    c.base.type = type;
    c.size_m = {0.3, 0.2};
    c.resolution_m = 0.001;
    const Terrain t = GenerateTerrain(c, 2);
    EXPECT_EQ(t.surface[t.height.Index(100, 100)], core::kMeasurableClasses[i])
        << core::ChoiceName(type);
    double rms = 0;
    for (float z : t.height.z) rms += double(z) * z;
    rms = std::sqrt(rms / t.height.z.size());
    EXPECT_GT(rms, 5e-5) << core::ChoiceName(type);
    EXPECT_LT(rms, 0.03) << core::ChoiceName(type);
  }
}

// The terrain's choice tables: the surface types spell the core classes as core does, in
// core::kMeasurableClasses order, then fbm (and heightmap for the base only).
TEST(TerrainTest, SurfaceAndShapeTablesRoundTripWithTheCoreClassNames) {
  testing::ExpectChoiceTableRoundTrips<RegionShape>();
  testing::ExpectChoiceTableRoundTrips<TerrainSurface>();
  testing::ExpectChoiceTableRoundTrips<RegionSurface>();
  EXPECT_EQ(core::ChoiceList<RegionShape>(), "strip|path|patch");
  EXPECT_EQ(core::ChoiceList<TerrainSurface>(),
            "smooth|dirt|grass|mulch|gravel|coarse_gravel|rough_paper|fbm|heightmap");
  EXPECT_EQ(core::ChoiceList<RegionSurface>(),
            "smooth|dirt|grass|mulch|gravel|coarse_gravel|rough_paper|fbm");
  for (const auto& entry : kRegionSurfaceNames)
    EXPECT_EQ(core::ChoiceName(ToTerrainSurface(entry.value)), entry.name);
  for (const core::SurfaceClass c : core::kMeasurableClasses) {
    EXPECT_EQ(core::ChoiceName(TerrainSurfaceOf(c)), core::SurfaceClassName(c));
    EXPECT_EQ(SurfaceOfType(TerrainSurfaceOf(c)), c);
  }
  EXPECT_EQ(SurfaceOfType(TerrainSurface::kFbm), core::SurfaceClass::kUnknown);
  EXPECT_EQ(SurfaceOfType(TerrainSurface::kHeightmap), core::SurfaceClass::kUnknown);
  EXPECT_EQ(SurfaceOfType(RegionSurface::kFbm), core::SurfaceClass::kUnknown);
  EXPECT_THROW(TerrainSurfaceOf(core::SurfaceClass::kUnknown), std::invalid_argument);
}

// The terrain cache's format (app/backend.cpp): a terrain read back equals the one written,
// field for field and bit for bit, on a tiled terrain (explicit blades, element tiles and
// instances) as on a plain one; bytes that are not a whole terrain are refused.
bool SameMesh(const ElementMesh& a, const ElementMesh& b) {
  return a.vertices == b.vertices && a.indices == b.indices && a.albedo == b.albedo &&
         a.surface == b.surface;
}

TEST(TerrainTest, SerializedTerrainReadsBackBitForBit) {
  TerrainConfig c;
  c.base.type = TerrainSurface::kGrass;
  c.size_m = {1.0, 0.5};
  c.resolution_m = 0.004;
  c.tile_elements_above_m2 = 0.2;  // tiled: element tiles and instances, explicit blades
  RegionConfig strip;
  strip.type = RegionShape::kStrip, strip.surface = RegionSurface::kDirt, strip.x_from_m = 0.3,
  strip.x_to_m = 0.43;
  c.regions = {strip};
  const Terrain t = GenerateTerrain(c, 7);
  ASSERT_GT(t.elements.triangle_count(), 0u);
  ASSERT_FALSE(t.tiles.empty());
  ASSERT_FALSE(t.instances.empty());
  const std::string bytes = SerializeTerrain(t);
  const std::optional<Terrain> back = DeserializeTerrain(bytes);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->height.nx, t.height.nx);
  EXPECT_EQ(back->height.ny, t.height.ny);
  EXPECT_EQ(back->height.cell_m, t.height.cell_m);
  EXPECT_EQ(back->height.y0_m, t.height.y0_m);
  EXPECT_EQ(back->height.z, t.height.z);
  EXPECT_EQ(back->surface, t.surface);
  EXPECT_EQ(back->albedo, t.albedo);
  EXPECT_TRUE(SameMesh(back->elements, t.elements));
  EXPECT_EQ(back->tile_size_m, t.tile_size_m);
  ASSERT_EQ(back->tiles.size(), t.tiles.size());
  for (std::size_t k = 0; k < t.tiles.size(); ++k)
    EXPECT_TRUE(SameMesh(back->tiles[k], t.tiles[k]));
  ASSERT_EQ(back->instances.size(), t.instances.size());
  for (std::size_t k = 0; k < t.instances.size(); ++k) {
    EXPECT_EQ(back->instances[k].tile, t.instances[k].tile);
    EXPECT_EQ(back->instances[k].x_m, t.instances[k].x_m);
    EXPECT_EQ(back->instances[k].y_m, t.instances[k].y_m);
    EXPECT_EQ(back->instances[k].z_m, t.instances[k].z_m);
    EXPECT_EQ(back->instances[k].quarter_turns, t.instances[k].quarter_turns);
  }
  // Written again, the same bytes.
  EXPECT_EQ(SerializeTerrain(*back), bytes);
}

TEST(TerrainTest, BytesThatAreNotAWholeTerrainAreRefused) {
  TerrainConfig c;
  c.base.type = TerrainSurface::kMulch;
  c.size_m = {0.3, 0.2};
  c.resolution_m = 0.005;
  const std::string bytes = SerializeTerrain(GenerateTerrain(c, 3));
  ASSERT_TRUE(DeserializeTerrain(bytes).has_value());
  EXPECT_FALSE(DeserializeTerrain("").has_value());
  EXPECT_FALSE(DeserializeTerrain(bytes.substr(0, bytes.size() / 2)).has_value());  // truncated
  EXPECT_FALSE(DeserializeTerrain(bytes.substr(0, bytes.size() - 1)).has_value());
  EXPECT_FALSE(DeserializeTerrain(bytes + "x").has_value());  // trailing bytes
  std::string other_version = bytes;
  other_version[19] = '9';  // "roughscan terrain v9"
  EXPECT_FALSE(DeserializeTerrain(other_version).has_value());
}

}  // namespace
}  // namespace roughscan::sim
