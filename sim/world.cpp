#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "sim/detail/world_impl.hpp"
#include "sim/simulator.hpp"

namespace roughscan::sim {

namespace {

void EmbreeError(void*, RTCError code, const char* message) {
  // Embree calls this from inside its API; an exception would cross C frames, so report
  // and let the failing call's result be checked by the caller.
  std::fprintf(stderr, "roughscan: embree error %d: %s\n", static_cast<int>(code),
               message ? message : "");
}

// Heightfield tiles of this many cells per side, one RTCGrid each (Embree splits them
// further into its own small patches).
constexpr int kGridTileCells = 256;

}  // namespace

EmbreeDevice::EmbreeDevice() {
  device_ = rtcNewDevice(nullptr);
  if (!device_)
    throw std::runtime_error("embree: cannot create device (error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(device_, EmbreeError, nullptr);
}

EmbreeDevice::~EmbreeDevice() { rtcReleaseDevice(device_); }

World::World() : impl_(std::make_unique<Impl>()) {}
World::~World() = default;

std::shared_ptr<const World> World::Build(const TerrainConfig& config, std::uint64_t seed) {
  std::shared_ptr<World> world(new World());
  Impl& w = *world->impl_;
  w.config = config;
  w.terrain = GenerateTerrain(config, seed);
  const Heightfield& h = w.terrain.height;

  w.scene = rtcNewScene(w.device.get());
  // Robust (watertight) traversal: truth rays run exactly along grid lines (a laser
  // plane at a whole number of cells) and must not slip between cells.
  rtcSetSceneFlags(w.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(w.scene, RTC_BUILD_QUALITY_MEDIUM);

  // Heightfield as Embree grids over one shared vertex buffer (16 bytes of padding for
  // Embree's vector loads of the last vertex).
  const std::size_t vertices = static_cast<std::size_t>(h.nx) * h.ny;
  w.grid_vertices.resize(3 * vertices + 4);
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i) {
      const std::size_t k = h.Index(i, j);
      w.grid_vertices[3 * k + 0] = static_cast<float>(h.x_m(i));
      w.grid_vertices[3 * k + 1] = static_cast<float>(h.y_m(j));
      w.grid_vertices[3 * k + 2] = h.z[k];
    }
  for (int j0 = 0; j0 < h.ny - 1; j0 += kGridTileCells)
    for (int i0 = 0; i0 < h.nx - 1; i0 += kGridTileCells) {
      RTCGrid g;
      g.startVertexID = static_cast<unsigned>(h.Index(i0, j0));
      g.stride = static_cast<unsigned>(h.nx);
      g.width = static_cast<unsigned short>(std::min(kGridTileCells, h.nx - 1 - i0) + 1);
      g.height = static_cast<unsigned short>(std::min(kGridTileCells, h.ny - 1 - j0) + 1);
      w.grids.push_back(g);
    }
  RTCGeometry grid = rtcNewGeometry(w.device.get(), RTC_GEOMETRY_TYPE_GRID);
  rtcSetSharedGeometryBuffer(grid, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             w.grid_vertices.data(), 0, 3 * sizeof(float), vertices);
  rtcSetSharedGeometryBuffer(grid, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID, w.grids.data(), 0,
                             sizeof(RTCGrid), w.grids.size());
  rtcCommitGeometry(grid);
  w.grid_geometry = rtcAttachGeometry(w.scene, grid);
  rtcReleaseGeometry(grid);

  // Elements (blades, chips) as one triangle mesh.
  const ElementMesh& e = w.terrain.elements;
  if (e.triangle_count() > 0) {
    RTCGeometry mesh = rtcNewGeometry(w.device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    // A padded copy of the vertices (Embree's vector loads read past the last one).
    w.element_vertices.assign(e.vertices.begin(), e.vertices.end());
    w.element_vertices.resize(e.vertices.size() + 4, 0.0f);
    rtcSetSharedGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               w.element_vertices.data(), 0, 3 * sizeof(float),
                               e.vertices.size() / 3);
    rtcSetSharedGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, e.indices.data(),
                               0, 3 * sizeof(std::uint32_t), e.triangle_count());
    rtcCommitGeometry(mesh);
    w.element_geometry = rtcAttachGeometry(w.scene, mesh);
    rtcReleaseGeometry(mesh);
  }
  // Element tiles: a scene per tile, placed by instances (translation + quarter turn).
  for (const ElementMesh& tile : w.terrain.tiles) {
    RTCScene ts = rtcNewScene(w.device.get());
    rtcSetSceneFlags(ts, RTC_SCENE_FLAG_ROBUST);
    w.tile_vertices.emplace_back(tile.vertices.begin(), tile.vertices.end());
    w.tile_vertices.back().resize(tile.vertices.size() + 4, 0.0f);
    RTCGeometry mesh = rtcNewGeometry(w.device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               w.tile_vertices.back().data(), 0, 3 * sizeof(float),
                               tile.vertices.size() / 3);
    rtcSetSharedGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                               tile.indices.data(), 0, 3 * sizeof(std::uint32_t),
                               tile.triangle_count());
    rtcCommitGeometry(mesh);
    rtcAttachGeometry(ts, mesh);
    rtcReleaseGeometry(mesh);
    rtcCommitScene(ts);
    w.tile_scenes.push_back(ts);
  }
  const double half = 0.5 * w.terrain.tile_size_m;
  for (std::size_t k = 0; k < w.terrain.instances.size(); ++k) {
    const TileInstance& in = w.terrain.instances[k];
    RTCGeometry inst = rtcNewGeometry(w.device.get(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, w.tile_scenes[in.tile]);
    // world = T(corner + half) * Rz(q * 90 deg) * T(-half): column-major 3x4.
    float c = 1, s = 0;
    for (int q = 0; q < in.quarter_turns; ++q) {
      const float c2 = -s, s2 = c;
      c = c2, s = s2;
    }
    const float h = static_cast<float>(half);
    const float xfm[12] = {
        c,     s, 0, -s, c, 0, 0, 0, 1, in.x_m + h - (c * h - s * h), in.y_m + h - (s * h + c * h),
        in.z_m};
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(inst);
    const unsigned id = rtcAttachGeometry(w.scene, inst);
    if (k == 0) w.first_instance_geometry = id;
    rtcReleaseGeometry(inst);
  }
  rtcCommitScene(w.scene);
  const RTCError err = rtcGetDeviceError(w.device.get());
  if (err != RTC_ERROR_NONE)
    throw std::runtime_error("embree: building the terrain scene failed (error " +
                             std::to_string(static_cast<int>(err)) + ")");
  return world;
}

double World::HeightAt(double x_m, double y_m) const {
  return impl_->terrain.height.Sample(x_m, y_m);
}

core::SurfaceClass World::ClassAt(double x_m, double y_m) const {
  return impl_->terrain.surface[impl_->CellIndex(x_m, y_m)];
}

const TerrainConfig& World::config() const { return impl_->config; }
const Terrain& World::terrain() const { return impl_->terrain; }

bool World::Intersect(const double origin[3], const double direction[3], double t_max,
                      double* t_hit, double normal[3], core::SurfaceClass* surface) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin[0]);
  rh.ray.org_y = static_cast<float>(origin[1]);
  rh.ray.org_z = static_cast<float>(origin[2]);
  rh.ray.dir_x = static_cast<float>(direction[0]);
  rh.ray.dir_y = static_cast<float>(direction[1]);
  rh.ray.dir_z = static_cast<float>(direction[2]);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(t_max);
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.time = 0.0f;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  if (t_hit) *t_hit = rh.ray.tfar;
  if (normal) {
    float ng[3] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
    impl_->NormalToWorld(rh.hit.instID[0], ng);
    const double n[3] = {ng[0], ng[1], ng[2]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const double d = n[0] * direction[0] + n[1] * direction[1] + n[2] * direction[2];
    const double s = (d > 0 ? -1.0 : 1.0) / std::max(len, 1e-30);  // face the ray's origin
    for (int c = 0; c < 3; ++c) normal[c] = n[c] * s;
  }
  if (surface) {
    float albedo[3];
    const float x = rh.ray.org_x + rh.ray.tfar * rh.ray.dir_x;
    const float y = rh.ray.org_y + rh.ray.tfar * rh.ray.dir_y;
    impl_->Material(rh.hit.geomID, rh.hit.primID, rh.hit.instID[0], x, y, surface, albedo);
  }
  return true;
}

}  // namespace roughscan::sim
