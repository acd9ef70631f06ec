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
  return Build(config, GenerateTerrain(config, seed));
}

std::shared_ptr<const World> World::Build(const TerrainConfig& config, Terrain terrain) {
  std::shared_ptr<World> world(new World());
  Impl& w = *world->impl_;
  w.config = config;
  w.terrain = std::move(terrain);
  w.inv_cell_m = 1.0 / w.terrain.height.cell_m;
  w.ground = std::make_unique<HeightfieldCaster>(w.terrain.height);

  // Thin geometry only. Robust (watertight) traversal: truth rays run exactly along
  // grid lines and must not slip between a blade's triangles either.
  w.scene = rtcNewScene(w.device.get());
  rtcSetSceneFlags(w.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(w.scene, RTC_BUILD_QUALITY_MEDIUM);

  // Elements (blades, chips) as one triangle mesh.
  const ElementMesh& e = w.terrain.elements;
  if (e.triangle_count() > 0) {
    w.has_elements = true;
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
  w.has_elements |= !w.terrain.instances.empty();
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

bool World::Impl::FirstHit(const double o[3], const double d[3], double t_near, double t_far,
                           SurfaceHit* hit) const {
  HeightfieldCaster::Hit g;
  const bool on_ground = ground->Intersect(o, d, t_near, t_far, &g);
  if (on_ground) t_far = g.t;
  if (has_elements) {
    // Elements up to the ground hit: anything Embree finds is nearer.
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = static_cast<float>(o[0]);
    rh.ray.org_y = static_cast<float>(o[1]);
    rh.ray.org_z = static_cast<float>(o[2]);
    rh.ray.dir_x = static_cast<float>(d[0]);
    rh.ray.dir_y = static_cast<float>(d[1]);
    rh.ray.dir_z = static_cast<float>(d[2]);
    rh.ray.tnear = static_cast<float>(t_near);
    rh.ray.tfar = static_cast<float>(t_far);
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.time = 0.0f;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      if (hit) {
        hit->t = rh.ray.tfar;
        hit->ground = false;
        hit->normal[0] = rh.hit.Ng_x, hit->normal[1] = rh.hit.Ng_y, hit->normal[2] = rh.hit.Ng_z;
        NormalToWorld(rh.hit.instID[0], hit->normal);
        hit->geom_id = rh.hit.geomID, hit->prim_id = rh.hit.primID;
        hit->inst_id = rh.hit.instID[0];
      }
      return true;
    }
  }
  if (!on_ground) return false;
  if (hit) {
    hit->t = g.t;
    hit->ground = true;
    for (int c = 0; c < 3; ++c) hit->normal[c] = static_cast<float>(g.normal[c]);
    hit->geom_id = RTC_INVALID_GEOMETRY_ID, hit->inst_id = RTC_INVALID_GEOMETRY_ID;
  }
  return true;
}

bool World::Impl::Occluded(const double o[3], const double d[3], double t_near,
                           double t_far) const {
  if (ground->Intersect(o, d, t_near, t_far, nullptr)) return true;
  if (!has_elements) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = static_cast<float>(o[0]);
  ray.org_y = static_cast<float>(o[1]);
  ray.org_z = static_cast<float>(o[2]);
  ray.dir_x = static_cast<float>(d[0]);
  ray.dir_y = static_cast<float>(d[1]);
  ray.dir_z = static_cast<float>(d[2]);
  ray.tnear = static_cast<float>(t_near);
  ray.tfar = static_cast<float>(t_far);
  ray.mask = 0xFFFFFFFFu;
  ray.time = 0.0f;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(scene, &context, &ray);
  return ray.tfar < 0;
}

bool World::Intersect(const double origin[3], const double direction[3], double t_max,
                      double* t_hit, double normal[3], core::SurfaceClass* surface) const {
  Impl::SurfaceHit hit;
  if (!impl_->FirstHit(origin, direction, 0.0, t_max, &hit)) return false;
  if (t_hit) *t_hit = hit.t;
  if (normal) {
    const double n[3] = {hit.normal[0], hit.normal[1], hit.normal[2]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const double d = n[0] * direction[0] + n[1] * direction[1] + n[2] * direction[2];
    const double s = (d > 0 ? -1.0 : 1.0) / std::max(len, 1e-30);  // face the ray's origin
    for (int c = 0; c < 3; ++c) normal[c] = n[c] * s;
  }
  if (surface) {
    float albedo[3];
    if (hit.ground)
      impl_->GroundMaterial(origin[0] + hit.t * direction[0], origin[1] + hit.t * direction[1],
                            surface, albedo);
    else
      impl_->ElementMaterial(hit.prim_id, hit.inst_id, surface, albedo);
  }
  return true;
}

}  // namespace roughscan::sim
