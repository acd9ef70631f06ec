// The render pass of the simulator: one time sample of the exposure ray traced into the
// world. Per 4 x 4 pixel block: primary rays (the ground by the heightfield caster, the
// thin geometry by Embree packets), then shading: sky, laser stripes, sun with shadow rays
// (cached per heightfield cell). Bands of four rows run in parallel; each pixel is written
// by one band only, so the image does not depend on the thread count.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/math.hpp"
#include "sim/detail/simulator_impl.hpp"

namespace roughscan::sim {

namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr double kInfD = std::numeric_limits<double>::infinity();
// Ray offset against self-intersection (m).
constexpr float kRayEpsilon = 2e-5f;
// Largest pixel footprint across a laser plane the line profile is filtered over (m):
// grazing views are clamped to it.
constexpr double kMaxFootprintM = 0.02;

// Widest spread (m, along any axis) of a block's sun-shadow origins traced as one coherent
// packet (Embree's packet traversal; the rays are parallel), in a scene without element
// instances. A block seeing the ground near the camera spans millimetres (at 320 x 240 and
// 450 px focal a pixel is about 1 mm at 0.4 m, more along an oblique view), and its packet
// traverses the BVH nodes its rays share once: 13 % less CPU per mulch frame in
// bench/render_benchmark, grass unchanged. A block of a far view spans metres and its rays
// share no nodes. On the navigation layouts' instanced lawn (terrain tiles placed by
// instances, TerrainConfig::tile_elements_above_m2) coherent packets made a run over 3x slower
// even within this spread, and 20x slower without the limit (docs/performance.md), so
// there every packet stays incoherent (Embree's single-ray traversal of each lane). Either
// answers the same occlusion test, so the image does not depend on the choice.
constexpr float kCoherentSunSpanM = 0.02f;

// Margin (m) below the ground's lowest vertex at which a primary ray's element packet ends
// (PassContext::bound_elements): far above the float rounding of the ray's height.
constexpr float kGroundBoundMarginM = 1e-3f;

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// True when the valid lanes' origins of `rays` lie within kCoherentSunSpanM on each axis.
bool CompactSunPacket(const int* valid, const RTCRay16& rays) {
  float lo[3] = {kInfF, kInfF, kInfF}, hi[3] = {-kInfF, -kInfF, -kInfF};
  for (int lane = 0; lane < 16; ++lane) {
    if (!valid[lane]) continue;
    const float o[3] = {rays.org_x[lane], rays.org_y[lane], rays.org_z[lane]};
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], o[c]), hi[c] = std::max(hi[c], o[c]);
  }
  for (int c = 0; c < 3; ++c)
    if (!(hi[c] - lo[c] <= kCoherentSunSpanM)) return false;
  return true;
}

}  // namespace

// The constants of one render pass, shared by its bands.
struct Simulator::Impl::PassContext {
  PassSetup ps;
  const ChannelRates* cr = nullptr;
  Eigen::Vector3f du, dv;  // image-plane steps of one column and one row, world frame
  Vector3d centre_d;
  Eigen::Matrix3d r_d;  // world_from_camera rotation, in double for the ground fans
  double cal_fx = 0, cal_fy = 0, cal_cx = 0, cal_cy = 0;
  Vector3d sun_d;  // toward the sun, in double for the caster
  float weight = 0.0f;
  std::vector<float>* out = nullptr;
  std::vector<float>* laser_out = nullptr;  // the laser's share (speckle), or none
  bool maps = false;
  bool flat_scene = false;  // no element instances: compact sun packets go coherent
  // The primary rays' element packets end where a ray is below the lowest ground, so at or
  // past its ground hit (when the camera is above the highest ground, else they do not end).
  bool bound_elements = false;
  float ground_floor_z = 0.0f;
};

// One thread's working storage for its bands: Embree contexts and ray packets, and the
// band's ground hits.
struct Simulator::Impl::BandScratch {
  explicit BandScratch(int width)
      : row_dirs(3 * static_cast<std::size_t>(width)),
        row_limits(static_cast<std::size_t>(width)),
        band_hits(4 * static_cast<std::size_t>(width)),
        band_found(4 * static_cast<std::size_t>(width)),
        band_elements(4 * static_cast<std::size_t>(width)) {
    rtcInitIntersectContext(&coherent);
    coherent.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcInitIntersectContext(&incoherent);
  }
  RTCIntersectContext coherent;
  RTCIntersectContext incoherent;
  alignas(64) RTCRayHit16 rh;
  alignas(64) RTCRay16 shadow;
  alignas(64) int valid[16];
  alignas(64) int shadow_valid[16];
  // The band's ground hits, row by row: each image row is a fan of rays in one plane
  // through the camera centre (HeightfieldCaster::IntersectFan).
  std::vector<double> row_dirs;
  std::vector<double> row_limits;  // each ray's limit: its element hit, or infinity
  std::vector<HeightfieldCaster::Hit> band_hits;
  std::vector<std::uint8_t> band_found;
  // The band's element hits (Embree), traced before the ground.
  struct ElementHit {
    float t = kInfF;  // infinity: none
    float normal[3];  // world frame
    float albedo[3];
    core::SurfaceClass surface;
  };
  std::vector<ElementHit> band_elements;
};

// The primary hits of a 4 x 4 block.
struct Simulator::Impl::BlockHits {
  Eigen::Vector3f dir[16];
  float t_hit[16];
  float normal[16][3];
  const BandScratch::ElementHit* element[16];  // the element hit (on_element)
  bool on_ground[16], on_element[16];
};

// The shading of a 4 x 4 block: radiance so far, material, and the sun's shadow rays.
struct Simulator::Impl::BlockShade {
  float rgb[16][3];
  float albedo[16][3];
  float cos_sun[16];
  long sun_cell[16];
  bool sun_lit[16];
  bool any_shadow_packet = false;
};

// The pass constants for the camera at `world_from_camera`.
PassSetup Simulator::Impl::Setup(const Isometry3d& world_from_camera) const {
  PassSetup ps;
  ps.r = world_from_camera.linear().cast<float>();
  ps.centre = world_from_camera.translation().cast<float>();
  const core::CameraIntrinsics& k = calibration.camera;
  ps.fx = static_cast<float>(k.fx_px), ps.fy = static_cast<float>(k.fy_px);
  ps.cx = static_cast<float>(k.cx_px), ps.cy = static_cast<float>(k.cy_px);
  ps.width = k.width_px, ps.height = k.height_px;
  const SunConfig& sun = config.lighting.sun;
  ps.sun = sun.irradiance_w_m2 > 0;
  const double el = sun.elevation_deg * core::kDegToRad, az = sun.azimuth_deg * core::kDegToRad;
  ps.sun_dir = Eigen::Vector3f(static_cast<float>(std::cos(el) * std::cos(az)),
                               static_cast<float>(std::cos(el) * std::sin(az)),
                               static_cast<float>(std::sin(el)));
  ps.sun_w_m2 = static_cast<float>(sun.irradiance_w_m2);
  ps.sky_w_m2 = static_cast<float>(config.lighting.sky.irradiance_w_m2);
  if (laser_on)
    for (const core::LaserPlane& l : calibration.lasers)
      ps.lasers.push_back(ToWorld(l, world_from_camera));
  ps.laser_reach_m = static_cast<float>(kMaxFootprintM + 4 * LaserSigma() + 1e-4);
  return ps;
}

// Standard deviation of the Gaussian line profile: FWHM / (2 sqrt(2 ln 2)).
double Simulator::Impl::LaserSigma() const {
  return config.sensor.laser.thickness_m / (2.0 * std::sqrt(2.0 * std::numbers::ln2));
}

// Laser irradiance (W/m^2) at a surface point P (normal ns, pixel footprint rays) or 0.
double Simulator::Impl::LaserIrradiance(const LaserWorld& l, const Vector3d& p, const Vector3d& ns,
                                        const Vector3d& centre, const Vector3d& dir_u,
                                        const Vector3d& dir_v, const Vector3d& dir) const {
  const double d = l.n.dot(p) - l.c;
  const double sigma = LaserSigma();
  if (std::abs(d) > kMaxFootprintM + 4 * sigma) return 0.0;
  // Pixel footprint across the plane: where the next column's / row's ray meets the
  // tangent plane at P, and how far that is across the laser plane.
  const double num = ns.dot(p - centre);
  const auto across = [&](const Vector3d& step) {
    const double den = ns.dot(dir + step);
    if (std::abs(den) < 1e-9) return kMaxFootprintM;
    const Vector3d q = centre + (num / den) * (dir + step);
    return std::min(kMaxFootprintM, std::abs(l.n.dot(q - p)));
  };
  const double wu = across(dir_u), wv = across(dir_v);
  // Gaussian line profile box-filtered over the footprint (erf along the wider
  // direction, the other added as variance w^2 / 12).
  const double w_box = std::max(wu, wv), w_var = std::min(wu, wv);
  const double s_eff = std::sqrt(sigma * sigma + w_var * w_var / 12.0);
  if (std::abs(d) > 4 * s_eff + 0.5 * w_box) return 0.0;
  double profile;
  if (w_box < 1e-3 * s_eff) {
    profile = std::exp(-0.5 * d * d / (s_eff * s_eff)) / (s_eff * std::sqrt(2 * core::kPi));
  } else {
    profile = (NormalCdf((d + 0.5 * w_box) / s_eff) - NormalCdf((d - 0.5 * w_box) / s_eff)) / w_box;
  }
  // Inside the fan?
  const Vector3d v = p - l.source;
  const double along = v.dot(l.central), side = v.dot(l.across);
  if (along <= 0 ||
      std::abs(std::atan2(side, along)) > 0.5 * config.sensor.laser.fan_deg * core::kDegToRad)
    return 0.0;
  const double r = v.norm();
  const Vector3d omega = v / r;
  const double cos_in = std::abs(ns.dot(omega));
  // Laser shadow: a ray from the point back to the source.
  const Vector3d o = p + ns * kRayEpsilon;
  const Vector3d back = -omega;
  if (world.Occluded(o.data(), back.data(), kRayEpsilon, (l.source - o).norm() - kRayEpsilon))
    return 0.0;
  // Flux density P / (fan angle * r) * profile through the plane, onto the surface.
  const double fan = config.sensor.laser.fan_deg * core::kDegToRad;
  return config.sensor.laser.power_mw * laser_power * 1e-3 / (fan * r) * profile * cos_in;
}

// Renders one time sample: adds weight * electron rate (R, G, B per pixel) to `out`,
// and the depth and label maps when requested.
void Simulator::Impl::RenderPass(const Isometry3d& world_from_camera, float weight,
                                 std::vector<float>& out, bool maps, int band_begin, int band_end) {
  // The pass's constants, shared by its bands.
  PassContext pass;
  pass.ps = Setup(world_from_camera);
  const PassSetup& ps = pass.ps;
  pass.cr = &ActiveCamera().rates();
  if (maps) {
    truth.depth_m.create(ps.height, ps.width, CV_32F);
    truth.labels.create(ps.height, ps.width, CV_8U);
  }
  const int bands = (ps.height + 3) / 4;
  if (band_end < 0 || band_end > bands) band_end = bands;
  pass.du = ps.r * Eigen::Vector3f(1.0f / ps.fx, 0, 0);
  pass.dv = ps.r * Eigen::Vector3f(0, 1.0f / ps.fy, 0);
  pass.centre_d = world_from_camera.translation();
  pass.r_d = world_from_camera.linear();
  const core::CameraIntrinsics& intrinsics = calibration.camera;
  pass.cal_fx = intrinsics.fx_px, pass.cal_fy = intrinsics.fy_px;
  pass.cal_cx = intrinsics.cx_px, pass.cal_cy = intrinsics.cy_px;
  pass.sun_d = ps.sun_dir.cast<double>();
  pass.weight = weight;
  pass.out = &out;
  pass.laser_out = config.sensor.camera.speckle ? &laser_rate : nullptr;
  pass.maps = maps;
  pass.flat_scene = world.terrain.instances.empty();
  pass.bound_elements = ps.centre.z() > world.ground->max_z() + kGroundBoundMarginM;
  pass.ground_floor_z = world.ground->min_z() - kGroundBoundMarginM;
  // Bands of four rows in parallel, each thread with its own scratch.
  tbb::parallel_for(tbb::blocked_range<int>(band_begin, band_end),
                    [&](const tbb::blocked_range<int>& range) {
                      BandScratch s(ps.width);
                      for (int band = range.begin(); band < range.end(); ++band)
                        RenderBand(pass, band, s);
                    });
}

// One band of four image rows: the elements' hits of its blocks (Embree packets), then the
// ground hits of its rows, each ray only up to its element hit, then its 4 x 4 blocks.
void Simulator::Impl::RenderBand(const PassContext& pass, int band, BandScratch& s) {
  const PassSetup& ps = pass.ps;
  const HeightfieldCaster& ground = *world.ground;
  const Vector3d& centre_d = pass.centre_d;
  const Eigen::Matrix3d& r_d = pass.r_d;
  const double cal_fx = pass.cal_fx, cal_fy = pass.cal_fy;
  const double cal_cx = pass.cal_cx, cal_cy = pass.cal_cy;
  std::vector<double>& row_dirs = s.row_dirs;
  std::vector<HeightfieldCaster::Hit>& band_hits = s.band_hits;
  std::vector<std::uint8_t>& band_found = s.band_found;
  const int v0 = 4 * band;
  if (world.has_elements)
    for (int u0 = 0; u0 < ps.width; u0 += 4) ElementHits(pass, v0, u0, s);
  for (int row = 0; row < 4 && v0 + row < ps.height; ++row) {
    const double y = (v0 + row - cal_cy) / cal_fy;
    for (int u = 0; u < ps.width; ++u) {
      const Vector3d d = r_d * Vector3d((u - cal_cx) / cal_fx, y, 1.0);
      for (int c = 0; c < 3; ++c) row_dirs[3 * u + c] = d[c];
    }
    const std::size_t row0 = static_cast<std::size_t>(row) * ps.width;
    if (world.has_elements) {
      // A ground hit counts only in front of the element hit; a ray that sees an element
      // nearer than the bound its fan leaves costs no walk.
      for (int u = 0; u < ps.width; ++u) {
        const float t_e = s.band_elements[row0 + u].t;
        s.row_limits[u] = t_e < kInfF ? static_cast<double>(t_e) : kInfD;
      }
      ground.IntersectFan(centre_d.data(), row_dirs.data(), ps.width, s.row_limits.data(),
                          &band_hits[row0], &band_found[row0]);
    } else {
      ground.IntersectFan(centre_d.data(), row_dirs.data(), ps.width, kInfD, &band_hits[row0],
                          &band_found[row0]);
    }
  }
  for (int u0 = 0; u0 < ps.width; u0 += 4) {
    BlockHits hits;
    PrimaryHits(pass, v0, u0, s, hits);
    ShadeBlock(pass, v0, u0, s, hits);
  }
}

// The elements' hits of a 4 x 4 block's primary rays (direction z_c = 1, so t is the depth),
// one Embree packet, into the band's element hits. Each ray ends below the lowest ground
// (PassContext::bound_elements), past its ground hit, so the hit is the nearest element in
// front of the ground whenever there is one.
void Simulator::Impl::ElementHits(const PassContext& pass, int v0, int u0, BandScratch& s) const {
  const PassSetup& ps = pass.ps;
  int* valid = s.valid;
  RTCRayHit16& rh = s.rh;
  for (int lane = 0; lane < 16; ++lane) {
    const int u = u0 + (lane & 3), v = v0 + (lane >> 2);
    valid[lane] = (u < ps.width && v < ps.height) ? -1 : 0;
    const Eigen::Vector3f dir =
        ps.r * Eigen::Vector3f((u - ps.cx) / ps.fx, (v - ps.cy) / ps.fy, 1.0f);
    float t_far = kInfF;
    if (pass.bound_elements && dir.z() < 0)
      t_far = (pass.ground_floor_z - ps.centre.z()) / dir.z();
    rh.ray.org_x[lane] = ps.centre.x(), rh.ray.org_y[lane] = ps.centre.y(),
    rh.ray.org_z[lane] = ps.centre.z();
    rh.ray.dir_x[lane] = dir.x(), rh.ray.dir_y[lane] = dir.y(), rh.ray.dir_z[lane] = dir.z();
    rh.ray.tnear[lane] = 0.0f, rh.ray.tfar[lane] = t_far;
    rh.ray.mask[lane] = 0xFFFFFFFFu, rh.ray.time[lane] = 0.0f, rh.ray.flags[lane] = 0,
    rh.ray.id[lane] = lane;
    rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID,
    rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, world.scene, &s.coherent, &rh);
  for (int lane = 0; lane < 16; ++lane) {
    if (!valid[lane]) continue;
    const int u = u0 + (lane & 3), row = lane >> 2;
    BandScratch::ElementHit& e = s.band_elements[static_cast<std::size_t>(row) * ps.width + u];
    if (rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) {
      e.t = kInfF;
      continue;
    }
    e.t = rh.ray.tfar[lane];
    e.normal[0] = rh.hit.Ng_x[lane], e.normal[1] = rh.hit.Ng_y[lane],
    e.normal[2] = rh.hit.Ng_z[lane];
    world.NormalToWorld(rh.hit.instID[0][lane], e.normal);
    // The material here, in a loop of loads only (the triangles' materials are scattered
    // in memory: the loads of the sixteen lanes overlap).
    world.ElementMaterial(rh.hit.primID[lane], rh.hit.instID[0][lane], &e.surface, e.albedo);
  }
}

// The primary hits of a 4 x 4 block: the ground's from the band's fans where it lies in
// front of the element hit (the fans were limited to it), else the element's.
void Simulator::Impl::PrimaryHits(const PassContext& pass, int v0, int u0, BandScratch& s,
                                  BlockHits& hits) const {
  const PassSetup& ps = pass.ps;
  int* valid = s.valid;
  const std::vector<HeightfieldCaster::Hit>& band_hits = s.band_hits;
  const std::vector<std::uint8_t>& band_found = s.band_found;
  for (int lane = 0; lane < 16; ++lane) {
    const int u = u0 + (lane & 3), v = v0 + (lane >> 2);
    valid[lane] = (u < ps.width && v < ps.height) ? -1 : 0;
    hits.dir[lane] = ps.r * Eigen::Vector3f((u - ps.cx) / ps.fx, (v - ps.cy) / ps.fy, 1.0f);
    hits.on_ground[lane] = hits.on_element[lane] = false;
    hits.t_hit[lane] = kInfF;
    if (!valid[lane]) continue;
    const std::size_t k = static_cast<std::size_t>(lane >> 2) * ps.width + u;
    if (band_found[k]) {
      hits.on_ground[lane] = true;
      hits.t_hit[lane] = static_cast<float>(band_hits[k].t);
      for (int c = 0; c < 3; ++c)
        hits.normal[lane][c] = static_cast<float>(band_hits[k].normal[c]);
    } else if (world.has_elements && s.band_elements[k].t < kInfF) {
      const BandScratch::ElementHit& e = s.band_elements[k];
      hits.on_element[lane] = true;
      hits.t_hit[lane] = e.t;
      for (int c = 0; c < 3; ++c) hits.normal[lane][c] = e.normal[c];
      hits.element[lane] = &e;
    }
  }
}

// Shade a block: sky, sun (shadow rays: the ground's by the caster, the elements' as a
// packet), laser (per point near a plane); adds weight * rate to the pass's image.
void Simulator::Impl::ShadeBlock(const PassContext& pass, int v0, int u0, BandScratch& s,
                                 BlockHits& hits) {
  const PassSetup& ps = pass.ps;
  const ChannelRates& cr = *pass.cr;
  const Eigen::Vector3f& du = pass.du;
  const Eigen::Vector3f& dv = pass.dv;
  const float weight = pass.weight;
  std::vector<float>& out = *pass.out;
  const bool maps = pass.maps;
  int* valid = s.valid;
  int* shadow_valid = s.shadow_valid;
  RTCRay16& shadow = s.shadow;
  RTCIntersectContext& incoherent = s.incoherent;
  const auto& dir = hits.dir;
  const auto& t_hit = hits.t_hit;
  const auto& normal = hits.normal;
  const auto& on_ground = hits.on_ground;
  const auto& on_element = hits.on_element;
  BlockShade sh;
  auto& rgb = sh.rgb;
  auto& albedo = sh.albedo;
  auto& cos_sun = sh.cos_sun;
  auto& sun_cell = sh.sun_cell;
  auto& sun_lit = sh.sun_lit;
  bool& any_shadow_packet = sh.any_shadow_packet;
  for (int lane = 0; lane < 16; ++lane) {
    shadow_valid[lane] = 0;
    if (!valid[lane]) continue;
    const int u = u0 + (lane & 3), v = v0 + (lane >> 2);
    const std::size_t px = static_cast<std::size_t>(v) * ps.width + u;
    if (!on_ground[lane] && !on_element[lane]) {
      // Sky: uniform radiance E_sky / pi, as a white surface under the sky.
      for (int c = 0; c < 3; ++c)
        rgb[lane][c] = ps.sky_w_m2 * static_cast<float>(cr.sky[c][0] + cr.sky[c][1] + cr.sky[c][2]);
      if (maps) {
        truth.depth_m.at<float>(v, u) = kInfF;
        truth.labels.at<std::uint8_t>(v, u) = 0;
      }
      for (int c = 0; c < 3; ++c) out[3 * px + c] += weight * rgb[lane][c];
      valid[lane] = 0;
      continue;
    }
    const float t = t_hit[lane];
    const Eigen::Vector3f& d = dir[lane];
    const Eigen::Vector3f p = ps.centre + t * d;
    Eigen::Vector3f n(normal[lane][0], normal[lane][1], normal[lane][2]);
    n.normalize();
    if (n.dot(d) > 0) n = -n;  // two-sided: face the camera
    core::SurfaceClass surface;
    const std::size_t cell = on_ground[lane] ? world.CellIndex(p.x(), p.y()) : 0;
    if (on_ground[lane]) {
      world.GroundMaterialOfCell(cell, &surface, albedo[lane]);
    } else {
      surface = hits.element[lane]->surface;
      for (int c = 0; c < 3; ++c) albedo[lane][c] = hits.element[lane]->albedo[c];
    }
    if (maps) {
      truth.depth_m.at<float>(v, u) = t;
      truth.labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(surface);
    }
    // Sky: irradiance E_sky scaled by the visible sky fraction (1 + n_z) / 2.
    const float sky = ps.sky_w_m2 * 0.5f * (1.0f + n.z());
    for (int c = 0; c < 3; ++c)
      rgb[lane][c] =
          sky * static_cast<float>(cr.sky[c][0] * albedo[lane][0] + cr.sky[c][1] * albedo[lane][1] +
                                   cr.sky[c][2] * albedo[lane][2]);
    // Laser stripes: the exact irradiance only for points that can be lit (a float
    // test of the distance to each plane skips the rest of the image cheaply).
    bool near_laser = false;
    for (const LaserWorld& l : ps.lasers)
      near_laser |= std::abs(l.n_f.dot(p) - l.c_f) <= ps.laser_reach_m;
    if (near_laser) {
      const Vector3d pd = p.cast<double>(), nd = n.cast<double>(), cd = ps.centre.cast<double>();
      const Vector3d dd = d.cast<double>(), dud = du.cast<double>(), dvd = dv.cast<double>();
      double e_laser = 0.0;
      for (const LaserWorld& l : ps.lasers) e_laser += LaserIrradiance(l, pd, nd, cd, dud, dvd, dd);
      if (e_laser > 0) {
        const double rho = cr.laser_basis[0] * albedo[lane][0] +
                           cr.laser_basis[1] * albedo[lane][1] +
                           cr.laser_basis[2] * albedo[lane][2];
        for (int c = 0; c < 3; ++c) rgb[lane][c] += static_cast<float>(e_laser * rho * cr.laser[c]);
        if (pass.laser_out) (*pass.laser_out)[px] += weight * static_cast<float>(e_laser * rho);
      }
    }
    QueueSunRay(pass, lane, p, n, cell, on_ground[lane], s, sh);
  }
  if (any_shadow_packet) {
    const bool coherent = pass.flat_scene && CompactSunPacket(shadow_valid, shadow);
    rtcOccluded16(shadow_valid, world.scene, coherent ? &s.coherent : &incoherent, &shadow);
  }
  for (int lane = 0; lane < 16; ++lane) {
    if (!valid[lane]) continue;
    if (shadow_valid[lane]) {
      sun_lit[lane] = shadow.tfar[lane] >= 0;
      if (sun_cell[lane] >= 0)
        sun_cache[sun_cell[lane]].store(sun_lit[lane] ? 1 : 2, std::memory_order_relaxed);
    }
    if (sun_lit[lane]) {
      const float e = ps.sun_w_m2 * cos_sun[lane];
      for (int c = 0; c < 3; ++c)
        rgb[lane][c] +=
            e * static_cast<float>(cr.sun[c][0] * albedo[lane][0] + cr.sun[c][1] * albedo[lane][1] +
                                   cr.sun[c][2] * albedo[lane][2]);
    }
    const int u = u0 + (lane & 3), v = v0 + (lane >> 2);
    const std::size_t px = static_cast<std::size_t>(v) * ps.width + u;
    for (int c = 0; c < 3; ++c) out[3 * px + c] += weight * rgb[lane][c];
  }
}

// Sun on one lane's surface point: a shadow ray toward the sun when the surface faces it,
// answered from the cell's cache, by the ground caster, or queued in the block's packet.
void Simulator::Impl::QueueSunRay(const PassContext& pass, int lane, const Eigen::Vector3f& p,
                                  const Eigen::Vector3f& n, std::size_t cell, bool on_ground,
                                  BandScratch& s, BlockShade& sh) const {
  const PassSetup& ps = pass.ps;
  const HeightfieldCaster& ground = *world.ground;
  const Heightfield& hf = world.terrain.height;
  const Vector3d& sun_d = pass.sun_d;
  int* shadow_valid = s.shadow_valid;
  RTCRay16& shadow = s.shadow;
  auto& cos_sun = sh.cos_sun;
  auto& sun_cell = sh.sun_cell;
  auto& sun_lit = sh.sun_lit;
  bool& any_shadow_packet = sh.any_shadow_packet;
  // Sun: a shadow ray toward it when the surface faces it.
  cos_sun[lane] = ps.sun ? n.dot(ps.sun_dir) : 0.0f;
  sun_cell[lane] = -1;
  sun_lit[lane] = false;
  if (cos_sun[lane] > 0) {
    // Ground hits over the grid use the cell's cached sun visibility (a ray from
    // the cell's vertex, cast once per run: the world and the sun do not move).
    Vector3d o = (p + n * kRayEpsilon).cast<double>();
    if (on_ground && world.OverGrid(p.x(), p.y())) {
      const std::uint8_t state = sun_cache[cell].load(std::memory_order_relaxed);
      if (state != 0) {
        sun_lit[lane] = state == 1;
        return;
      }
      sun_cell[lane] = static_cast<long>(cell);
      const int i = static_cast<int>(cell % hf.nx), j = static_cast<int>(cell / hf.nx);
      o = Vector3d(static_cast<float>(hf.x_m(i)), static_cast<float>(hf.y_m(j)),
                   hf.z[cell] + 1e-4f);
    }
    // The ground by the caster (not needed above the ground's clear height for the sun);
    // what it leaves lit, the elements by Embree.
    if (!ground.AboveClearHeight(sun_clear, o.data()) &&
        ground.Intersect(o.data(), sun_d.data(), kRayEpsilon, kInfD, nullptr)) {
      sun_lit[lane] = false;
    } else if (world.has_elements) {
      shadow_valid[lane] = -1;
      any_shadow_packet = true;
      shadow.org_x[lane] = static_cast<float>(o.x()),
      shadow.org_y[lane] = static_cast<float>(o.y()),
      shadow.org_z[lane] = static_cast<float>(o.z());
      shadow.dir_x[lane] = ps.sun_dir.x(), shadow.dir_y[lane] = ps.sun_dir.y(),
      shadow.dir_z[lane] = ps.sun_dir.z();
      shadow.tnear[lane] = kRayEpsilon, shadow.tfar[lane] = kInfF;
      shadow.mask[lane] = 0xFFFFFFFFu, shadow.time[lane] = 0.0f, shadow.flags[lane] = 0,
      shadow.id[lane] = lane;
    } else {
      sun_lit[lane] = true;
    }
    if (!shadow_valid[lane] && sun_cell[lane] >= 0)
      sun_cache[sun_cell[lane]].store(sun_lit[lane] ? 1 : 2, std::memory_order_relaxed);
  }
}

// The frame's image: the exposure's motion-blur time samples, each a render pass at the
// body pose of its time, and the frame's body and camera poses at the frame time.
void Simulator::Impl::RenderExposure(double t, const Vector3d& jitter) {
  const CameraConfig& cc = config.sensor.camera;
  const int n = cc.motion_blur_samples;
  if (sun_clear.empty() && config.lighting.sun.irradiance_w_m2 > 0) {
    // The heights above which the sun's rays meet no ground (the world and the sun do not
    // move), for the same direction the shadow rays take (PassContext::sun_d).
    const Eigen::Vector3d sun_d = Setup(Isometry3d::Identity()).sun_dir.cast<double>();
    sun_clear = world.ground->ClearHeights(sun_d.data());
  }
  rate.assign(3 * static_cast<std::size_t>(width()) * height(), 0.0f);
  if (cc.speckle) laser_rate.assign(static_cast<std::size_t>(width()) * height(), 0.0f);
  const Eigen::Isometry3d robot_from_camera =
      core::RobotFromCameraAt(calibration, pan_rad, tilt_rad);
  // A rolling shutter exposes row v at t + (v_mid / H - 1/2) readout: groups of bands,
  // each rendered at the time of its middle row (a global shutter is one group).
  const int bands = (height() + 3) / 4;
  const int groups = cc.rolling_shutter_s > 0 ? std::min(bands, kRollingShutterGroups) : 1;
  for (int g = 0; g < groups; ++g) {
    const int b0 = g * bands / groups, b1 = (g + 1) * bands / groups;
    const double v_mid = 0.5 * (4 * b0 + std::min(4 * b1, height()));
    const double row_dt = groups > 1 ? (v_mid / height() - 0.5) * cc.rolling_shutter_s : 0.0;
    for (int i = 0; i < n; ++i) {
      const double dt = row_dt + ((i + 0.5) / n - 0.5) * exposure_s;
      const Isometry3d wr = WorldFromRobot(Advance(pose, dt), t + dt, jitter);
      RenderPass(wr * robot_from_camera, 1.0f / n, rate, i == n / 2, b0, b1);
    }
  }
  truth.world_from_robot = WorldFromRobot(pose, t, jitter);
  truth.world_from_camera = truth.world_from_robot * robot_from_camera;
}

}  // namespace roughscan::sim
