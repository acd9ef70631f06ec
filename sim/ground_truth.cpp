// Ground truth of a simulated frame: the stripe's true points per image row, the true
// image shift of the ground, and the true profile under a laser plane, all by ray casts
// into the same world the image was rendered from.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <tbb/parallel_for.h>

#include "core/base/math.hpp"
#include "core/base/median.hpp"
#include "sim/detail/simulator_impl.hpp"

namespace roughscan::sim {

namespace {
using core::kNaN;  // core/base/math.hpp
using Eigen::Isometry3d;
using Eigen::Vector3d;
// Tolerance for "the same point" (m).
constexpr double kSamePointM = 5e-4;
}  // namespace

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

// First hit from o along unit d within t_max.
bool Simulator::Impl::Cast(const Vector3d& o, const Vector3d& d, double t_max,
                           Vector3d* hit) const {
  World::Impl::SurfaceHit h;
  if (!world.FirstHit(o.data(), d.data(), 0.0, t_max, &h)) return false;
  *hit = o + h.t * d;
  return true;
}

// True when the segment from `from` to `to` is free of geometry (up to kSamePointM).
bool Simulator::Impl::Clear(const Vector3d& from, const Vector3d& to) const {
  const Vector3d d = to - from;
  const double len = d.norm();
  Vector3d hit;
  if (!Cast(from, d / len, len + 1.0, &hit)) return true;
  return (hit - from).norm() >= len - kSamePointM;
}

// Per-row stripe truth for the pose in `truth` (see StripeTruth).
void Simulator::Impl::StripeRows() {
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
      const Vector3d d1 =
          wc.linear() * Vector3d((k.width_px - 1 - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1);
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
                              0.5 * config.sensor.laser.fan_deg * core::kDegToRad;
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
void Simulator::Impl::TrueShift() {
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

// The true profile under laser plane `stripe` at robot-frame lateral positions (see
// Simulator::TrueProfile).
void Simulator::Impl::TrueProfile(int stripe, const std::vector<double>& lateral,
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
    spacing = core::UpperMedianInPlace(gaps.data(), gaps.size());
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

}  // namespace roughscan::sim
