#include "sim/simulator.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <random>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sim/camera_model.hpp"
#include "sim/detail/world_impl.hpp"
#include "sim/random_streams.hpp"

namespace roughscan::sim {

namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kInfD = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Ray offsets against self-intersection (m) and the tolerance for "the same point".
constexpr float kRayEpsilon = 2e-5f;
constexpr double kSamePointM = 5e-4;
// Largest pixel footprint across a laser plane the line profile is filtered over (m):
// grazing views are clamped to it.
constexpr double kMaxFootprintM = 0.02;

// A laser plane in the world: n . X = c, its source, central ray and in-plane fan axis.
struct LaserWorld {
  Vector3d n, source, central, across;
  double c = 0.0;
  Eigen::Vector3f n_f;  // n and c in float, for the per-pixel "near the plane?" test
  float c_f = 0.0f;
};

// Everything a render pass needs, in float for the inner loop.
struct PassSetup {
  Eigen::Matrix3f r;  // world_from_camera rotation
  Eigen::Vector3f centre;
  float fx, fy, cx, cy;
  int width, height;
  bool sun = false;
  Eigen::Vector3f sun_dir;  // toward the sun
  float sun_w_m2 = 0, sky_w_m2 = 0;
  std::vector<LaserWorld> lasers;
  // Farthest distance from a laser plane at which a point can be lit (the Gaussian's
  // 4 sigma plus the largest pixel footprint LaserIrradiance allows), plus a margin for
  // the float test.
  float laser_reach_m = 0.0f;
};

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

LaserWorld ToWorld(const core::LaserPlane& l, const Isometry3d& world_from_camera) {
  LaserWorld w;
  w.n = world_from_camera.linear() * l.normal_camera;
  w.source = world_from_camera * l.source_camera;
  w.c = w.n.dot(w.source) + (l.offset_m - l.normal_camera.dot(l.source_camera));
  w.central = (world_from_camera.linear() * l.central_ray_camera).normalized();
  w.across = w.n.cross(w.central).normalized();
  w.n_f = w.n.cast<float>();
  w.c_f = static_cast<float>(w.c);
  return w;
}

}  // namespace

core::Calibration DefaultCalibrationFor(const SensorConfig& sensor) {
  return core::DefaultCalibrationFor(sensor.Description());
}

struct Simulator::Impl {
  std::shared_ptr<const World> world_ptr;
  const World::Impl& world;
  SimConfig config;
  core::Calibration calibration;
  std::uint64_t seed;
  CameraModel camera;

  // Run state.
  core::Pose2 pose;
  double forward_m_s = 0.0, turn_rad_s = 0.0;
  std::int64_t frame_index = 0;
  bool laser_on = true;
  double pan_rad = 0.0, tilt_rad = 0.0;
  double exposure_s = 0.0, gain = 1.0;
  // The head's exposure loop (core/measure/exposure_control.hpp) and its input: the
  // measurement of the last frame (none before the first).
  core::ExposureController exposure_loop;
  std::optional<core::ExposureMeasurement> last_metering;
  std::mt19937_64 jitter_rng;
  double vibration_phase = 0.0, vibration_roll_phase = 0.0;
  GroundTruth truth;
  bool have_previous_centre = false;
  Vector3d previous_centre{0, 0, 0};
  // Sun visibility per heightfield cell: 0 not yet known, 1 lit, 2 in shadow.
  std::unique_ptr<std::atomic<std::uint8_t>[]> sun_cache;
  std::vector<float> rate;  // electron rate per pixel and channel (R, G, B)

  Impl(std::shared_ptr<const World> w, const SimConfig& c, const core::Calibration& cal,
       std::uint64_t s)
      : world_ptr(std::move(w)),
        world(world_ptr->impl()),
        config(c),
        calibration(cal),
        seed(s),
        camera(c.sensor.camera, c.sensor.laser.wavelength_nm),
        exposure_loop(c.sensor.camera.exposure_control, 1.0 / c.sensor.camera.fps),
        jitter_rng(MakeStream(s, Stream::kPlatformJitter)) {
    calibration.Validate();
    const std::size_t cells = world.terrain.height.z.size();
    sun_cache.reset(new std::atomic<std::uint8_t>[cells]);
    for (std::size_t k = 0; k < cells; ++k) sun_cache[k].store(0, std::memory_order_relaxed);
    pose.x_m = c.platform.start_x_m;
    pose.y_m = c.platform.start_y_m;
    pose.heading_rad = c.platform.start_heading_deg * kDeg;
    forward_m_s = c.platform.speed_m_s;
    exposure_s = c.sensor.camera.exposure_s;
    gain = c.sensor.camera.gain;
    const double sun_on_ground =
        c.lighting.sun.irradiance_w_m2 * std::sin(c.lighting.sun.elevation_deg * kDeg);
    camera.SetWhiteBalance(sun_on_ground, c.lighting.sky.irradiance_w_m2);
    std::mt19937_64 vib = MakeStream(s, Stream::kPlatformVibration);
    std::uniform_real_distribution<double> phase(0.0, 2 * kPi);
    vibration_phase = phase(vib);
    vibration_roll_phase = phase(vib);
  }

  int width() const { return calibration.camera.width_px; }
  int height() const { return calibration.camera.height_px; }

  // Height of the terrain under a wheel: the highest of three points along the heading
  // within the wheel's half radius (a wheel rides over small bumps, not into them).
  double WheelHeight(double x, double y, double c, double s) const {
    const double r = 0.5 * config.platform.wheel_radius_m;
    const Heightfield& h = world.terrain.height;
    return std::max(
        {h.Sample(x, y), h.Sample(x + r * c, y + r * s), h.Sample(x - r * c, y - r * s)});
  }

  // Body pose: planar pose, wheels on the terrain (bounce, pitch, roll), vibration at
  // time t and the frame's jitter.
  Isometry3d WorldFromRobot(const core::Pose2& p, double t, const Vector3d& jitter) const {
    const PlatformConfig& pc = config.platform;
    const double c = std::cos(p.heading_rad), s = std::sin(p.heading_rad);
    double z = 0.0, pitch = 0.0, roll = 0.0;
    if (pc.follow_terrain) {
      const auto at = [&](double ax, double ay) {
        return WheelHeight(p.x_m + ax * c - ay * s, p.y_m + ax * s + ay * c, c, s);
      };
      const double front = pc.front_axle_x_m, rear = front - pc.wheelbase_m,
                   half = 0.5 * pc.track_m;
      const double fl = at(front, half), fr = at(front, -half), rl = at(rear, half),
                   rr = at(rear, -half);
      const double z_front = 0.5 * (fl + fr), z_rear = 0.5 * (rl + rr);
      pitch = std::atan2(z_rear - z_front, pc.wheelbase_m);  // nose down when the front is lower
      roll = std::atan2(0.5 * (fl + rl) - 0.5 * (fr + rr), pc.track_m);
      z = z_front + (0.0 - front) * (z_front - z_rear) / pc.wheelbase_m;
    }
    const double w = 2 * kPi * pc.vibration.frequency_hz * t;
    z += pc.vibration.amplitude_m * std::sin(w + vibration_phase) + jitter.x();
    roll +=
        pc.vibration.roll_amplitude_deg * kDeg * std::sin(w + vibration_roll_phase) + jitter.y();
    pitch += jitter.z();
    Isometry3d x = Isometry3d::Identity();
    x.translation() = Vector3d(p.x_m, p.y_m, z);
    x.linear() =
        (Eigen::AngleAxisd(p.heading_rad, Vector3d::UnitZ()) *
         Eigen::AngleAxisd(pitch, Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Vector3d::UnitX()))
            .toRotationMatrix();
    return x;
  }

  // Planar pose `dt` seconds after `p` at the commanded velocity (exact unicycle arc).
  core::Pose2 Advance(const core::Pose2& p, double dt) const {
    core::Pose2 q = p;
    const double w = turn_rad_s, v = forward_m_s;
    if (std::abs(w) < 1e-12) {
      q.x_m += v * dt * std::cos(p.heading_rad);
      q.y_m += v * dt * std::sin(p.heading_rad);
    } else {
      q.heading_rad = p.heading_rad + w * dt;
      q.x_m += v / w * (std::sin(q.heading_rad) - std::sin(p.heading_rad));
      q.y_m -= v / w * (std::cos(q.heading_rad) - std::cos(p.heading_rad));
    }
    return q;
  }

  PassSetup Setup(const Isometry3d& world_from_camera) const {
    PassSetup ps;
    ps.r = world_from_camera.linear().cast<float>();
    ps.centre = world_from_camera.translation().cast<float>();
    const core::CameraIntrinsics& k = calibration.camera;
    ps.fx = static_cast<float>(k.fx_px), ps.fy = static_cast<float>(k.fy_px);
    ps.cx = static_cast<float>(k.cx_px), ps.cy = static_cast<float>(k.cy_px);
    ps.width = k.width_px, ps.height = k.height_px;
    const SunConfig& sun = config.lighting.sun;
    ps.sun = sun.irradiance_w_m2 > 0;
    const double el = sun.elevation_deg * kDeg, az = sun.azimuth_deg * kDeg;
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
  double LaserSigma() const {
    return config.sensor.laser.thickness_m / (2.0 * std::sqrt(2.0 * std::numbers::ln2));
  }

  // Laser irradiance (W/m^2) at a surface point P (normal ns, pixel footprint rays) or 0.
  double LaserIrradiance(const LaserWorld& l, const Vector3d& p, const Vector3d& ns,
                         const Vector3d& centre, const Vector3d& dir_u, const Vector3d& dir_v,
                         const Vector3d& dir) const {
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
      profile = std::exp(-0.5 * d * d / (s_eff * s_eff)) / (s_eff * std::sqrt(2 * kPi));
    } else {
      profile =
          (NormalCdf((d + 0.5 * w_box) / s_eff) - NormalCdf((d - 0.5 * w_box) / s_eff)) / w_box;
    }
    // Inside the fan?
    const Vector3d v = p - l.source;
    const double along = v.dot(l.central), side = v.dot(l.across);
    if (along <= 0 || std::abs(std::atan2(side, along)) > 0.5 * config.sensor.laser.fan_deg * kDeg)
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
    const double fan = config.sensor.laser.fan_deg * kDeg;
    return config.sensor.laser.power_mw * 1e-3 / (fan * r) * profile * cos_in;
  }

  // Renders one time sample: adds weight * electron rate (R, G, B per pixel) to `out`,
  // and the depth and label maps when requested.
  void RenderPass(const Isometry3d& world_from_camera, float weight, std::vector<float>& out,
                  bool maps) {
    const PassSetup ps = Setup(world_from_camera);
    const ChannelRates& cr = camera.rates();
    if (maps) {
      truth.depth_m.create(ps.height, ps.width, CV_32F);
      truth.labels.create(ps.height, ps.width, CV_8U);
    }
    const int bands = (ps.height + 3) / 4;
    const Eigen::Vector3f du = ps.r * Eigen::Vector3f(1.0f / ps.fx, 0, 0);
    const Eigen::Vector3f dv = ps.r * Eigen::Vector3f(0, 1.0f / ps.fy, 0);
    const HeightfieldCaster& ground = *world.ground;
    const Heightfield& hf = world.terrain.height;
    const Vector3d centre_d = world_from_camera.translation();
    const Eigen::Matrix3d r_d = world_from_camera.linear();
    const core::CameraIntrinsics& intrinsics = calibration.camera;
    const double cal_fx = intrinsics.fx_px, cal_fy = intrinsics.fy_px;
    const double cal_cx = intrinsics.cx_px, cal_cy = intrinsics.cy_px;
    const Vector3d sun_d = ps.sun_dir.cast<double>();
    tbb::parallel_for(tbb::blocked_range<int>(0, bands), [&](const tbb::blocked_range<int>& range) {
      RTCIntersectContext coherent;
      rtcInitIntersectContext(&coherent);
      coherent.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      RTCIntersectContext incoherent;
      rtcInitIntersectContext(&incoherent);
      alignas(64) RTCRayHit16 rh;
      alignas(64) RTCRay16 shadow;
      alignas(64) int valid[16];
      alignas(64) int shadow_valid[16];
      // The band's ground hits, row by row: each image row is a fan of rays in one plane
      // through the camera centre (HeightfieldCaster::IntersectFan).
      std::vector<double> row_dirs(3 * static_cast<std::size_t>(ps.width));
      std::vector<HeightfieldCaster::Hit> band_hits(4 * static_cast<std::size_t>(ps.width));
      std::vector<std::uint8_t> band_found(4 * static_cast<std::size_t>(ps.width));
      for (int band = range.begin(); band < range.end(); ++band) {
        const int v0 = 4 * band;
        for (int row = 0; row < 4 && v0 + row < ps.height; ++row) {
          const double y = (v0 + row - cal_cy) / cal_fy;
          for (int u = 0; u < ps.width; ++u) {
            const Vector3d d = r_d * Vector3d((u - cal_cx) / cal_fx, y, 1.0);
            for (int c = 0; c < 3; ++c) row_dirs[3 * u + c] = d[c];
          }
          ground.IntersectFan(centre_d.data(), row_dirs.data(), ps.width, kInfD,
                              &band_hits[static_cast<std::size_t>(row) * ps.width],
                              &band_found[static_cast<std::size_t>(row) * ps.width]);
        }
        for (int u0 = 0; u0 < ps.width; u0 += 4) {
          // Primary rays of a 4 x 4 block (direction z_c = 1, so t is the depth): the ground
          // by the caster (above), then the thin geometry by Embree up to the ground hit
          // (whatever Embree finds is nearer).
          Eigen::Vector3f dir[16];
          float t_hit[16];
          float normal[16][3];
          bool on_ground[16], on_element[16];
          for (int lane = 0; lane < 16; ++lane) {
            const int u = u0 + (lane & 3), v = v0 + (lane >> 2);
            valid[lane] = (u < ps.width && v < ps.height) ? -1 : 0;
            dir[lane] = ps.r * Eigen::Vector3f((u - ps.cx) / ps.fx, (v - ps.cy) / ps.fy, 1.0f);
            const std::size_t k = static_cast<std::size_t>(lane >> 2) * ps.width + u;
            on_ground[lane] = valid[lane] && band_found[k];
            on_element[lane] = false;
            t_hit[lane] = on_ground[lane] ? static_cast<float>(band_hits[k].t) : kInf;
            if (on_ground[lane])
              for (int c = 0; c < 3; ++c)
                normal[lane][c] = static_cast<float>(band_hits[k].normal[c]);
          }
          if (world.has_elements) {
            for (int lane = 0; lane < 16; ++lane) {
              rh.ray.org_x[lane] = ps.centre.x(), rh.ray.org_y[lane] = ps.centre.y(),
              rh.ray.org_z[lane] = ps.centre.z();
              rh.ray.dir_x[lane] = dir[lane].x(), rh.ray.dir_y[lane] = dir[lane].y(),
              rh.ray.dir_z[lane] = dir[lane].z();
              rh.ray.tnear[lane] = 0.0f, rh.ray.tfar[lane] = t_hit[lane];
              rh.ray.mask[lane] = 0xFFFFFFFFu, rh.ray.time[lane] = 0.0f, rh.ray.flags[lane] = 0,
              rh.ray.id[lane] = lane;
              rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID,
              rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect16(valid, world.scene, &coherent, &rh);
            for (int lane = 0; lane < 16; ++lane) {
              if (!valid[lane] || rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
              on_element[lane] = true, on_ground[lane] = false;
              t_hit[lane] = rh.ray.tfar[lane];
              normal[lane][0] = rh.hit.Ng_x[lane], normal[lane][1] = rh.hit.Ng_y[lane],
              normal[lane][2] = rh.hit.Ng_z[lane];
              world.NormalToWorld(rh.hit.instID[0][lane], normal[lane]);
            }
          }

          // Shade: sky, sun (shadow rays: the ground's by the caster, the elements' as a
          // packet), laser (per point near a plane).
          float rgb[16][3];
          float albedo[16][3];
          float cos_sun[16];
          long sun_cell[16];
          bool sun_lit[16];
          bool any_shadow_packet = false;
          for (int lane = 0; lane < 16; ++lane) {
            shadow_valid[lane] = 0;
            if (!valid[lane]) continue;
            const int u = u0 + (lane & 3), v = v0 + (lane >> 2);
            const std::size_t px = static_cast<std::size_t>(v) * ps.width + u;
            if (!on_ground[lane] && !on_element[lane]) {
              // Sky: uniform radiance E_sky / pi, as a white surface under the sky.
              for (int c = 0; c < 3; ++c)
                rgb[lane][c] =
                    ps.sky_w_m2 * static_cast<float>(cr.sky[c][0] + cr.sky[c][1] + cr.sky[c][2]);
              if (maps) {
                truth.depth_m.at<float>(v, u) = kInf;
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
            if (on_ground[lane])
              world.GroundMaterialOfCell(cell, &surface, albedo[lane]);
            else
              world.ElementMaterial(rh.hit.primID[lane], rh.hit.instID[0][lane], &surface,
                                    albedo[lane]);
            if (maps) {
              truth.depth_m.at<float>(v, u) = t;
              truth.labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(surface);
            }
            // Sky: irradiance E_sky scaled by the visible sky fraction (1 + n_z) / 2.
            const float sky = ps.sky_w_m2 * 0.5f * (1.0f + n.z());
            for (int c = 0; c < 3; ++c)
              rgb[lane][c] = sky * static_cast<float>(cr.sky[c][0] * albedo[lane][0] +
                                                      cr.sky[c][1] * albedo[lane][1] +
                                                      cr.sky[c][2] * albedo[lane][2]);
            // Laser stripes: the exact irradiance only for points that can be lit (a float
            // test of the distance to each plane skips the rest of the image cheaply).
            bool near_laser = false;
            for (const LaserWorld& l : ps.lasers)
              near_laser |= std::abs(l.n_f.dot(p) - l.c_f) <= ps.laser_reach_m;
            if (near_laser) {
              const Vector3d pd = p.cast<double>(), nd = n.cast<double>(),
                             cd = ps.centre.cast<double>();
              const Vector3d dd = d.cast<double>(), dud = du.cast<double>(),
                             dvd = dv.cast<double>();
              double e_laser = 0.0;
              for (const LaserWorld& l : ps.lasers)
                e_laser += LaserIrradiance(l, pd, nd, cd, dud, dvd, dd);
              if (e_laser > 0) {
                const double rho = cr.laser_basis[0] * albedo[lane][0] +
                                   cr.laser_basis[1] * albedo[lane][1] +
                                   cr.laser_basis[2] * albedo[lane][2];
                for (int c = 0; c < 3; ++c)
                  rgb[lane][c] += static_cast<float>(e_laser * rho * cr.laser[c]);
              }
            }
            // Sun: a shadow ray toward it when the surface faces it.
            cos_sun[lane] = ps.sun ? n.dot(ps.sun_dir) : 0.0f;
            sun_cell[lane] = -1;
            sun_lit[lane] = false;
            if (cos_sun[lane] > 0) {
              // Ground hits over the grid use the cell's cached sun visibility (a ray from
              // the cell's vertex, cast once per run: the world and the sun do not move).
              Vector3d o = (p + n * kRayEpsilon).cast<double>();
              if (on_ground[lane] && world.OverGrid(p.x(), p.y())) {
                const std::uint8_t state = sun_cache[cell].load(std::memory_order_relaxed);
                if (state != 0) {
                  sun_lit[lane] = state == 1;
                  continue;
                }
                sun_cell[lane] = static_cast<long>(cell);
                const int i = static_cast<int>(cell % hf.nx), j = static_cast<int>(cell / hf.nx);
                o = Vector3d(static_cast<float>(hf.x_m(i)), static_cast<float>(hf.y_m(j)),
                             hf.z[cell] + 1e-4f);
              }
              // The ground by the caster; what it leaves lit, the elements by Embree.
              if (ground.Intersect(o.data(), sun_d.data(), kRayEpsilon, kInfD, nullptr)) {
                sun_lit[lane] = false;
              } else if (world.has_elements) {
                shadow_valid[lane] = -1;
                any_shadow_packet = true;
                shadow.org_x[lane] = static_cast<float>(o.x()),
                shadow.org_y[lane] = static_cast<float>(o.y()),
                shadow.org_z[lane] = static_cast<float>(o.z());
                shadow.dir_x[lane] = ps.sun_dir.x(), shadow.dir_y[lane] = ps.sun_dir.y(),
                shadow.dir_z[lane] = ps.sun_dir.z();
                shadow.tnear[lane] = kRayEpsilon, shadow.tfar[lane] = kInf;
                shadow.mask[lane] = 0xFFFFFFFFu, shadow.time[lane] = 0.0f, shadow.flags[lane] = 0,
                shadow.id[lane] = lane;
              } else {
                sun_lit[lane] = true;
              }
              if (!shadow_valid[lane] && sun_cell[lane] >= 0)
                sun_cache[sun_cell[lane]].store(sun_lit[lane] ? 1 : 2, std::memory_order_relaxed);
            }
          }
          if (any_shadow_packet) rtcOccluded16(shadow_valid, world.scene, &incoherent, &shadow);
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
                rgb[lane][c] += e * static_cast<float>(cr.sun[c][0] * albedo[lane][0] +
                                                       cr.sun[c][1] * albedo[lane][1] +
                                                       cr.sun[c][2] * albedo[lane][2]);
            }
            const int u = u0 + (lane & 3), v = v0 + (lane >> 2);
            const std::size_t px = static_cast<std::size_t>(v) * ps.width + u;
            for (int c = 0; c < 3; ++c) out[3 * px + c] += weight * rgb[lane][c];
          }
        }
      }
    });
  }

  // First hit from o along unit d within t_max.
  bool Cast(const Vector3d& o, const Vector3d& d, double t_max, Vector3d* hit) const {
    World::Impl::SurfaceHit h;
    if (!world.FirstHit(o.data(), d.data(), 0.0, t_max, &h)) return false;
    *hit = o + h.t * d;
    return true;
  }

  // True when the segment from `from` to `to` is free of geometry (up to kSamePointM).
  bool Clear(const Vector3d& from, const Vector3d& to) const {
    const Vector3d d = to - from;
    const double len = d.norm();
    Vector3d hit;
    if (!Cast(from, d / len, len + 1.0, &hit)) return true;
    return (hit - from).norm() >= len - kSamePointM;
  }

  // Per-row stripe truth for the pose in `truth` (see StripeTruth).
  void StripeRows() {
    const Isometry3d& wc = truth.world_from_camera;
    const Isometry3d robot_from_world = truth.world_from_robot.inverse();
    const core::CameraIntrinsics& k = calibration.camera;
    const Vector3d centre = wc.translation();
    truth.stripes.assign(calibration.lasers.size(), StripeTruth{});
    std::map<core::SurfaceClass, int> votes;
    for (std::size_t s = 0; s < calibration.lasers.size(); ++s) {
      const LaserWorld l = ToWorld(calibration.lasers[s], wc);
      StripeTruth& st = truth.stripes[s];
      const int h = k.height_px;
      st.lateral_m.assign(h, kNaN), st.height_m.assign(h, kNaN), st.col_px.assign(h, kNaN);
      st.lit.assign(h, 0), st.visible.assign(h, 0);
      // Rows are independent (a few rays each): in parallel, each writing only its own row.
      std::vector<core::SurfaceClass> row_class(h, core::SurfaceClass::kUnknown);
      std::vector<std::uint8_t> row_hit(h, 0);
      tbb::parallel_for(0, h, [&](int v) {
        // The row's plane through the camera centre, cut with the laser plane: a line
        // that descends from the source height; its first surface point is the row's
        // stripe point.
        const Vector3d d0 =
            wc.linear() * Vector3d((0 - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1);
        const Vector3d d1 = wc.linear() * Vector3d((k.width_px - 1 - k.cx_px) / k.fx_px,
                                                   (v - k.cy_px) / k.fy_px, 1);
        const Vector3d n1 = d0.cross(d1).normalized();
        const double h1 = n1.dot(centre);
        Vector3d line = n1.cross(l.n);
        if (line.norm() < 1e-9) return;
        line.normalize();
        if (line.z() > 0) line = -line;
        if (line.z() > -1e-6) return;
        const double n12 = n1.dot(l.n);
        const Vector3d x0 = ((h1 - l.c * n12) * n1 + (l.c - h1 * n12) * l.n) / (1.0 - n12 * n12);
        const Vector3d start = x0 + ((l.source.z() - x0.z()) / line.z()) * line;
        Vector3d q;
        if (!Cast(start, line, 10.0, &q)) return;
        const Vector3d qr = robot_from_world * q;
        st.lateral_m[v] = qr.y(), st.height_m[v] = qr.z();
        const Vector3d to_q = q - l.source;
        const bool in_fan = to_q.dot(l.central) > 0 &&
                            std::abs(std::atan2(to_q.dot(l.across), to_q.dot(l.central))) <=
                                0.5 * config.sensor.laser.fan_deg * kDeg;
        st.lit[v] = laser_on && in_fan && Clear(l.source, q);
        st.visible[v] = Clear(centre, q);
        const Vector3d qc = wc.inverse() * q;
        const double col = k.fx_px * qc.x() / qc.z() + k.cx_px;
        if (st.lit[v] && st.visible[v] && qc.z() > 0 && col >= -0.5 && col <= k.width_px - 0.5)
          st.col_px[v] = col;
        row_class[v] = world_ptr->ClassAt(q.x(), q.y());
        row_hit[v] = 1;
      });
      for (int v = 0; v < h; ++v)
        if (row_hit[v]) ++votes[row_class[v]];
    }
    truth.class_under_stripe = core::SurfaceClass::kUnknown;
    int best = 0;
    for (const auto& [c, n] : votes)
      if (n > best) best = n, truth.class_under_stripe = c;
  }

  // Image shift of the ground: the point seen at the image centre last frame, projected now.
  void TrueShift() {
    const core::CameraIntrinsics& k = calibration.camera;
    const Isometry3d& wc = truth.world_from_camera;
    const Vector3d centre_ray = (wc.linear() * Vector3d(0, 0, 1)).normalized();
    truth.true_shift_px = 0.0;
    if (have_previous_centre) {
      const Vector3d qc = wc.inverse() * previous_centre;
      if (qc.z() > 0) truth.true_shift_px = k.fx_px * qc.x() / qc.z() + k.cx_px - k.cx_px;
    }
    Vector3d hit;
    have_previous_centre = Cast(wc.translation(), centre_ray, 100.0, &hit);
    if (have_previous_centre) previous_centre = hit;
  }

  // Frames the exposure loop runs on the noiseless scene before the first frame.
  static constexpr int kSettleFrames = 40;

  void SetExposure(const core::ExposureSetting& setting) {
    exposure_s = setting.exposure_s;
    gain = setting.gain;
  }

  bool Capture(core::Frame& frame) {
    const CameraConfig& cc = config.sensor.camera;
    const double fps = cc.fps;
    if (frame_index > 0) pose = Advance(pose, 1.0 / fps);
    const double t = frame_index / fps;
    // This frame's jitter (vertical, roll, pitch), constant within the exposure.
    std::normal_distribution<double> unit(0.0, 1.0);
    const JitterConfig& jc = config.platform.jitter;
    const Vector3d jitter(jc.vertical_std_m * unit(jitter_rng),
                          jc.roll_std_deg * kDeg * unit(jitter_rng),
                          jc.pitch_std_deg * kDeg * unit(jitter_rng));
    // Exposure for this frame from the last frame's metering (the head's exposure loop).
    if (last_metering) SetExposure(exposure_loop.Update(*last_metering, {exposure_s, gain}));

    const auto render = [&]() {
      const int n = cc.motion_blur_samples;
      rate.assign(3 * static_cast<std::size_t>(width()) * height(), 0.0f);
      const Eigen::Isometry3d robot_from_camera =
          core::RobotFromCameraAt(calibration, pan_rad, tilt_rad);
      for (int i = 0; i < n; ++i) {
        const double dt = ((i + 0.5) / n - 0.5) * exposure_s;
        const Isometry3d wr = WorldFromRobot(Advance(pose, dt), t + dt, jitter);
        RenderPass(wr * robot_from_camera, 1.0f / n, rate, i == n / 2);
      }
      truth.world_from_robot = WorldFromRobot(pose, t, jitter);
      truth.world_from_camera = truth.world_from_robot * robot_from_camera;
    };
    render();
    // Before the first frame the controller has had time to settle (the camera runs
    // before the robot starts): iterate it on this scene.
    const double highlight_fraction = cc.exposure_control.max_saturated;
    if (cc.exposure_control.enabled && !last_metering) {
      const double e0 = exposure_s;
      for (int i = 0; i < kSettleFrames; ++i)
        SetExposure(exposure_loop.Update(
            camera.PredictedMeasurement(rate, exposure_s, gain, highlight_fraction),
            {exposure_s, gain}));
      if (cc.motion_blur_samples > 1 && exposure_s != e0) render();
    }
    camera.Expose(rate, width(), height(), exposure_s, gain,
                  StreamSeed(seed, Stream::kSensorNoise, frame_index), frame.bgr);
    if (cc.exposure_control.enabled) last_metering = camera.Meter(frame.bgr, highlight_fraction);

    truth.pose = pose;
    truth.time_s = t;
    truth.exposure_s = exposure_s;
    truth.gain = gain;
    truth.distance_m += frame_index > 0 ? std::abs(forward_m_s) / fps : 0.0;
    StripeRows();
    TrueShift();

    frame.index = frame_index;
    frame.time_s = t;
    frame.laser_on = laser_on;
    frame.pan_rad = pan_rad;
    frame.tilt_rad = tilt_rad;
    frame.exposure_s = exposure_s;
    frame.gain = gain;
    ++frame_index;
    return true;
  }

  void TrueProfile(int stripe, const std::vector<double>& lateral,
                   std::vector<double>& height) const {
    height.assign(lateral.size(), kNaN);
    if (stripe < 0 || stripe >= static_cast<int>(calibration.lasers.size())) return;
    const LaserWorld l = ToWorld(calibration.lasers[stripe], truth.world_from_camera);
    const Isometry3d& wr = truth.world_from_robot;
    const Isometry3d rw = wr.inverse();
    // The plane in the robot frame: n_r . X = c_r.
    const Vector3d n_r = rw.linear() * l.n;
    const double c_r = n_r.dot(rw * l.source);
    if (std::abs(n_r.x()) < 1e-6) return;
    // Acceptance: half the median spacing of the requested positions (at least 0.1 mm).
    double spacing = 0.0;
    if (lateral.size() > 1) {
      std::vector<double> gaps;
      for (std::size_t i = 1; i < lateral.size(); ++i)
        gaps.push_back(std::abs(lateral[i] - lateral[i - 1]));
      std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
      spacing = gaps[gaps.size() / 2];
    }
    const double tol = std::max(1e-4, 0.5 * spacing);
    for (std::size_t i = 0; i < lateral.size(); ++i) {
      // Aim a laser ray at the plane's ground point at lateral y, then correct the aim by
      // the lateral miss of the hit until it lands at y.
      // Rows without an estimate (NaN) have no position to sample the truth at.
      if (!std::isfinite(lateral[i])) continue;
      double aim_y = lateral[i];
      for (int it = 0; it < 8; ++it) {
        const Vector3d aim_r((c_r - n_r.y() * aim_y) / n_r.x(), aim_y, 0.0);
        const Vector3d d = (wr * aim_r - l.source).normalized();
        Vector3d hit;
        if (!Cast(l.source, d, 20.0, &hit)) break;
        const Vector3d hr = rw * hit;
        const double miss = lateral[i] - hr.y();
        if (std::abs(miss) <= tol) {
          height[i] = hr.z();
          break;
        }
        aim_y += miss;
      }
    }
  }
};

Simulator::Simulator(std::shared_ptr<const World> world, const SimConfig& config,
                     const core::Calibration& calibration, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(std::move(world), config, calibration, seed)) {}
Simulator::~Simulator() = default;

bool Simulator::Capture(core::Frame& frame) { return impl_->Capture(frame); }

core::Status Simulator::SetLaser(bool on) {
  impl_->laser_on = on;
  return core::Status::Ok();
}

core::Status Simulator::SetPanTilt(double pan_rad, double tilt_rad) {
  impl_->pan_rad = pan_rad;
  impl_->tilt_rad = tilt_rad;
  return core::Status::Ok();
}

const core::Calibration& Simulator::calibration() const { return impl_->calibration; }

core::Status Simulator::SetVelocity(double forward_m_s, double turn_rad_s) {
  impl_->forward_m_s = forward_m_s;
  impl_->turn_rad_s = turn_rad_s;
  return core::Status::Ok();
}

std::optional<core::Pose2> Simulator::Odometry() const { return impl_->pose; }

void Simulator::SetPose(const core::Pose2& pose) {
  impl_->pose = pose;
  impl_->have_previous_centre = false;
}

const GroundTruth& Simulator::truth() const { return impl_->truth; }

void Simulator::TrueProfile(int stripe, const std::vector<double>& lateral_m,
                            std::vector<double>& height_m) const {
  impl_->TrueProfile(stripe, lateral_m, height_m);
}

}  // namespace roughscan::sim
