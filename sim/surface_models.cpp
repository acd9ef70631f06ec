#include "sim/surface_models.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include <opencv2/imgproc.hpp>

#include "core/base/math.hpp"
#include "sim/fbm.hpp"
#include "sim/random_streams.hpp"

namespace roughscan::sim {

namespace {

using core::kPi;
using core::SurfaceClass;

// Bytes per grass blade / chip in the estimate: vertices, indices, colour, BVH nodes.
constexpr double kBytesPerBlade = 9 * 12 + 7 * 16 + 7 * 64;
constexpr double kBytesPerChip = 8 * 12 + 12 * 16 + 12 * 64;

// Blade and chip geometry (docs/terrain.md).
struct GrassParams {
  double density_per_m2 = 30000;  // lawn: about 3 blades per cm^2
  double height_min_m = 0.025, height_max_m = 0.065;
  double width_min_m = 0.002, width_max_m = 0.004;
  double max_lean_rad = 35.0 * kPi / 180.0;  // pliable: bent by their weight and wind
  double dry_fraction = 0.15;
};
struct MulchParams {
  double layers = 2.5;  // chips cover the ground this many times over
  double length_min_m = 0.02, length_max_m = 0.05;
  double width_min_m = 0.006, width_max_m = 0.018;
  double thickness_min_m = 0.002, thickness_max_m = 0.005;
  double max_tilt_rad = 25.0 * kPi / 180.0;
};
struct RockParams {
  double diameter_min_m, diameter_max_m;
  double flatness_min, flatness_max;  // vertical semi-axis / horizontal
  double spacing_factor;              // jittered grid spacing / mean diameter
  double fillet_factor;               // crease fillet width / rock semi-axis
  double fill_factor;                 // depth of the bed of fines / mean diameter
  double edge_radius_m;               // rounding of rock edges (water/transport wear)
};
constexpr RockParams kGravel{0.006, 0.020, 0.35, 0.7, 0.6, 0.15, 0.2, 0.001};
constexpr RockParams kCoarseGravel{0.025, 0.060, 0.3, 0.5, 0.5, 0.3, 0.08, 0.003};
struct PaperParams {
  double rms_m = 0.0012;         // relief of a crumpled, flattened sheet
  double creases_per_m2 = 2500;  // one crease per 4 cm^2
  double length_min_m = 0.01, length_max_m = 0.06;
  double width_min_m = 0.002, width_max_m = 0.012;
};
const GrassParams kGrass;
const MulchParams kMulch;
const PaperParams kPaper;

SurfaceModel MakeModel(SurfaceClass c) {
  SurfaceModel m;
  switch (c) {
    case SurfaceClass::kSmooth:  // painted plywood board
      m.ground_rms_m = 0.0002, m.ground_hurst = 0.8, m.ground_correlation_m = 0.2;
      m.albedo_rgb = {0.55, 0.45, 0.32}, m.texture_contrast = 0.05, m.speckle = 0.01;
      break;
    case SurfaceClass::kDirt:  // compacted dirt path
      m.ground_rms_m = 0.003, m.ground_hurst = 0.75, m.ground_correlation_m = 0.3;
      m.albedo_rgb = {0.32, 0.24, 0.17}, m.texture_contrast = 0.2, m.speckle = 0.12;
      break;
    case SurfaceClass::kGrass:  // soil under a lawn; blades carry the colour
      m.ground_rms_m = 0.004, m.ground_hurst = 0.7, m.ground_correlation_m = 0.3;
      m.albedo_rgb = {0.20, 0.16, 0.11}, m.texture_contrast = 0.15, m.speckle = 0.1;
      m.elements_per_m2 = kGrass.density_per_m2, m.bytes_per_element = kBytesPerBlade;
      break;
    case SurfaceClass::kMulch:
      m.ground_rms_m = 0.003, m.ground_hurst = 0.7, m.ground_correlation_m = 0.3;
      m.albedo_rgb = {0.16, 0.12, 0.08}, m.texture_contrast = 0.1, m.speckle = 0.1;
      m.elements_per_m2 = kMulch.layers / (0.035 * 0.012), m.bytes_per_element = kBytesPerChip;
      break;
    case SurfaceClass::kGravel:
      m.ground_rms_m = 0.0, m.albedo_rgb = {0.45, 0.43, 0.40};
      m.texture_contrast = 0.05, m.speckle = 0.04;
      break;
    case SurfaceClass::kCoarseGravel:
      m.ground_rms_m = 0.0, m.albedo_rgb = {0.48, 0.46, 0.43};
      m.texture_contrast = 0.05, m.speckle = 0.03;
      break;
    case SurfaceClass::kRoughPaper:  // white printer paper
      m.ground_rms_m = 0.0001, m.ground_hurst = 0.8, m.ground_correlation_m = 0.05;
      m.albedo_rgb = {0.80, 0.80, 0.77}, m.texture_contrast = 0.02, m.speckle = 0.01;
      break;
    case SurfaceClass::kUnknown:  // fbm / heightmap: neutral soil colour
      m.albedo_rgb = {0.30, 0.26, 0.21}, m.texture_contrast = 0.15, m.speckle = 0.06;
      break;
  }
  return m;
}

std::uint8_t ToByte(double reflectance) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(reflectance * 255.0), 0L, 255L));
}

Stream StreamOf(SurfaceClass c) {
  switch (c) {
    case SurfaceClass::kSmooth:
      return Stream::kTerrainSmooth;
    case SurfaceClass::kDirt:
      return Stream::kTerrainDirt;
    case SurfaceClass::kGrass:
      return Stream::kTerrainGrass;
    case SurfaceClass::kMulch:
      return Stream::kTerrainMulch;
    case SurfaceClass::kGravel:
      return Stream::kTerrainGravel;
    case SurfaceClass::kCoarseGravel:
      return Stream::kTerrainCoarseGravel;
    case SurfaceClass::kRoughPaper:
      return Stream::kTerrainRoughPaper;
    case SurfaceClass::kUnknown:
      break;
  }
  return Stream::kTerrainFbm;
}

// Ground fBm of the class, written into the masked cells; colour from texture + speckle.
void WriteGround(SurfaceClass c, const SurfaceModel& m, const SurfaceContext& ctx,
                 const std::vector<std::uint8_t>& mask, Terrain& t) {
  Heightfield& h = t.height;
  std::vector<float> synthesized;
  if (!ctx.ground) synthesized = SynthesizeGround(c, ctx, h);
  const std::vector<float>& ground = ctx.ground ? *ctx.ground : synthesized;
  std::mt19937_64 rng = MakeStream(ctx.seed, StreamOf(c), 2);
  std::normal_distribution<double> speckle(0.0, m.speckle);
  const std::vector<float>& tex = *ctx.texture;
  for (std::size_t k = 0; k < mask.size(); ++k) {
    if (!mask[k]) continue;
    if (!ground.empty()) h.z[k] += ground[k];
    const double f = std::max(0.05, 1.0 + m.texture_contrast * tex[k] + speckle(rng));
    for (int ch = 0; ch < 3; ++ch) t.albedo[3 * k + ch] = ToByte(m.albedo_rgb[ch] * f);
    t.surface[k] = c;
  }
}

// Packed rocks: centres on a jittered grid, each an ellipsoid (random size, flatness and
// yaw) sunk into the ground; the surface is the upper envelope, so every rock face is
// smooth and the relief is set by the rock size. Each rock has its own grey.
void WriteRocks(const RockParams& p, const SurfaceModel& m, const SurfaceContext& ctx,
                SurfaceClass c, const std::vector<std::uint8_t>& mask, Terrain& t) {
  Heightfield& h = t.height;
  std::mt19937_64 rng = MakeStream(ctx.seed, StreamOf(c), 3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double mean_d = 0.5 * (p.diameter_min_m + p.diameter_max_m);
  const double spacing = p.spacing_factor * mean_d;
  const double x_max = h.x_m(h.nx - 1), y_min = h.y_m(0), y_max = h.y_m(h.ny - 1);
  // Between the rocks: a bed of dark fines (sand, grit) at fill_factor mean diameters
  // below the nominal surface.
  std::vector<float> top(mask.size(), -static_cast<float>(p.fill_factor * mean_d));
  std::vector<std::uint8_t> grey(mask.size(), 0);
  for (std::size_t k = 0; k < mask.size(); ++k)
    if (mask[k]) grey[k] = ToByte(0.12);
  for (double gy = y_min - spacing; gy < y_max + spacing; gy += spacing) {
    for (double gx = -spacing; gx < x_max + spacing; gx += spacing) {
      const double cx = gx + spacing * u01(rng), cy = gy + spacing * u01(rng);
      const double d = p.diameter_min_m + (p.diameter_max_m - p.diameter_min_m) * u01(rng);
      const double a = 0.5 * d, b = a * (0.6 + 0.4 * u01(rng));
      const double cz = a * (p.flatness_min + (p.flatness_max - p.flatness_min) * u01(rng));
      const double z0 = -cz * (0.2 + 0.4 * u01(rng));
      const double yaw = kPi * u01(rng);
      const double shade = std::clamp(1.0 + 0.25 * (u01(rng) - 0.5) * 2.0, 0.5, 1.5);
      const std::uint8_t g = ToByte(m.albedo_rgb[0] * shade);
      const double cs = std::cos(yaw), sn = std::sin(yaw);
      const int i0 = std::max(0, static_cast<int>((cx - a) / h.cell_m));
      const int i1 = std::min(h.nx - 1, static_cast<int>((cx + a) / h.cell_m) + 1);
      const int j0 = std::max(0, static_cast<int>((cy - a - h.y0_m) / h.cell_m));
      const int j1 = std::min(h.ny - 1, static_cast<int>((cy + a - h.y0_m) / h.cell_m) + 1);
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          const std::size_t k = h.Index(i, j);
          if (!mask[k]) continue;
          const double dx = h.x_m(i) - cx, dy = h.y_m(j) - cy;
          const double u = (cs * dx + sn * dy) / a, v = (-sn * dx + cs * dy) / b;
          const double r2 = u * u + v * v;
          if (r2 >= 1.0) continue;
          const double z = z0 + cz * std::sqrt(1.0 - r2);
          // Smooth maximum: fines settle in the crease where two rocks meet, a fillet
          // of width k instead of a sharp V (smax = max + max(k - |a - b|, 0)^2 / 4k).
          const double fillet = p.fillet_factor * a;
          const double gap = std::max(0.0, fillet - std::abs(z - top[k]));
          if (z > top[k]) grey[k] = g;
          top[k] = static_cast<float>(std::max<double>(z, top[k]) + gap * gap / (4 * fillet));
        }
      }
    }
  }
  // Rounded edges: the envelope smoothed with a Gaussian of the edge radius.
  const double sigma_cells = p.edge_radius_m / h.cell_m;
  if (sigma_cells > 0.3) {
    cv::Mat field(h.ny, h.nx, CV_32F, top.data());
    cv::GaussianBlur(field, field, cv::Size(0, 0), sigma_cells, sigma_cells, cv::BORDER_REFLECT);
  }
  std::normal_distribution<double> speckle(0.0, m.speckle);
  for (std::size_t k = 0; k < mask.size(); ++k) {
    if (!mask[k]) continue;
    h.z[k] += top[k];
    const double f = 1.0 + m.texture_contrast * (*ctx.texture)[k] + speckle(rng);
    const double tint[3] = {1.0, m.albedo_rgb[1] / m.albedo_rgb[0],
                            m.albedo_rgb[2] / m.albedo_rgb[0]};
    for (int ch = 0; ch < 3; ++ch) t.albedo[3 * k + ch] = ToByte(grey[k] / 255.0 * f * tint[ch]);
    t.surface[k] = c;
  }
}

// Crumpled paper: finite creases, each a tent fold of random sign, width and length
// (tapered at its ends), summed and scaled to the sheet's RMS relief.
void WritePaper(const SurfaceModel& m, const SurfaceContext& ctx,
                const std::vector<std::uint8_t>& mask, Terrain& t) {
  Heightfield& h = t.height;
  WriteGround(SurfaceClass::kRoughPaper, m, ctx, mask, t);
  std::mt19937_64 rng = MakeStream(ctx.seed, Stream::kTerrainRoughPaper, 3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double area = h.x_m(h.nx - 1) * (h.y_m(h.ny - 1) - h.y_m(0));
  const auto creases = static_cast<std::size_t>(kPaper.creases_per_m2 * area);
  std::vector<float> relief(mask.size(), 0.0f);
  for (std::size_t n = 0; n < creases; ++n) {
    const double cx = h.x_m(h.nx - 1) * u01(rng),
                 cy = h.y_m(0) + (h.y_m(h.ny - 1) - h.y_m(0)) * u01(rng);
    const double len = kPaper.length_min_m + (kPaper.length_max_m - kPaper.length_min_m) * u01(rng);
    const double w = kPaper.width_min_m + (kPaper.width_max_m - kPaper.width_min_m) * u01(rng);
    const double amp = (u01(rng) < 0.5 ? -1.0 : 1.0) * w * (0.1 + 0.2 * u01(rng));
    const double ang = kPi * u01(rng), cs = std::cos(ang), sn = std::sin(ang);
    const double reach = 0.5 * len + w;
    const int i0 = std::max(0, static_cast<int>((cx - reach) / h.cell_m));
    const int i1 = std::min(h.nx - 1, static_cast<int>((cx + reach) / h.cell_m) + 1);
    const int j0 = std::max(0, static_cast<int>((cy - reach - h.y0_m) / h.cell_m));
    const int j1 = std::min(h.ny - 1, static_cast<int>((cy + reach - h.y0_m) / h.cell_m) + 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double dx = h.x_m(i) - cx, dy = h.y_m(j) - cy;
        const double along = cs * dx + sn * dy, across = -sn * dx + cs * dy;
        const double ends = 1.0 - std::abs(along) / (0.5 * len);
        if (ends <= 0 || std::abs(across) >= w) continue;
        relief[h.Index(i, j)] +=
            static_cast<float>(amp * std::min(1.0, 3.0 * ends) * (1.0 - std::abs(across) / w));
      }
  }
  // Scale the creases to the documented RMS over the masked cells.
  double sum = 0, sum2 = 0, n = 0;
  for (std::size_t k = 0; k < mask.size(); ++k)
    if (mask[k]) sum += relief[k], sum2 += double(relief[k]) * relief[k], n += 1;
  if (n < 2) return;
  const double mean = sum / n, rms = std::sqrt(std::max(1e-30, sum2 / n - mean * mean));
  for (std::size_t k = 0; k < mask.size(); ++k)
    if (mask[k]) h.z[k] += static_cast<float>((relief[k] - mean) * kPaper.rms_m / rms);
}

std::size_t AddVertex(ElementMesh& e, double x, double y, double z) {
  e.vertices.push_back(static_cast<float>(x));
  e.vertices.push_back(static_cast<float>(y));
  e.vertices.push_back(static_cast<float>(z));
  return e.vertices.size() / 3 - 1;
}

void AddTriangle(ElementMesh& e, std::size_t a, std::size_t b, std::size_t c,
                 const std::array<std::uint8_t, 3>& rgb, SurfaceClass s) {
  e.indices.push_back(static_cast<std::uint32_t>(a));
  e.indices.push_back(static_cast<std::uint32_t>(b));
  e.indices.push_back(static_cast<std::uint32_t>(c));
  e.albedo.insert(e.albedo.end(), rgb.begin(), rgb.end());
  e.surface.push_back(s);
}

// Where elements go: a rectangle, which points of it belong to the class, the ground
// height there, and the mesh to add to.
struct ElementArea {
  double x0, x1, y0, y1;
  std::function<bool(double, double)> inside;
  std::function<double(double, double)> ground;
  ElementMesh* out;
};

// Grass blades: a tapered strip rooted 5 mm below the soil, bent in an arc (lean grows
// along the blade, as a pliable blade under its weight), 4 segments, pointed tip.
void WriteBlades(std::mt19937_64& rng, const ElementArea& area) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double x_span = area.x1 - area.x0, y_span = area.y1 - area.y0;
  const auto blades = static_cast<std::size_t>(kGrass.density_per_m2 * x_span * y_span);
  ElementMesh& e = *area.out;
  constexpr int kSegments = 4;
  for (std::size_t n = 0; n < blades; ++n) {
    const double x = area.x0 + x_span * u01(rng), y = area.y0 + y_span * u01(rng);
    const double height =
        kGrass.height_min_m + (kGrass.height_max_m - kGrass.height_min_m) * u01(rng);
    const double width = kGrass.width_min_m + (kGrass.width_max_m - kGrass.width_min_m) * u01(rng);
    const double lean = kGrass.max_lean_rad * std::sqrt(u01(rng));
    const double heading = 2 * kPi * u01(rng);
    const bool dry = u01(rng) < kGrass.dry_fraction;
    const double shade = 0.75 + 0.5 * u01(rng);
    if (!area.inside(x, y)) continue;
    const std::array<std::uint8_t, 3> rgb =
        dry ? std::array<std::uint8_t, 3>{ToByte(0.30 * shade), ToByte(0.27 * shade),
                                          ToByte(0.12 * shade)}
            : std::array<std::uint8_t, 3>{ToByte(0.06 * shade), ToByte(0.20 * shade),
                                          ToByte(0.045 * shade)};
    // Lean direction (horizontal) and the blade's flat side, perpendicular to it.
    const double lx = std::cos(heading), ly = std::sin(heading);
    const double sx = -ly, sy = lx;
    double px = x, py = y, pz = area.ground(x, y) - 0.005;
    const double seg = (height + 0.005) / kSegments;
    std::size_t prev_l = AddVertex(e, px - 0.5 * width * sx, py - 0.5 * width * sy, pz);
    std::size_t prev_r = AddVertex(e, px + 0.5 * width * sx, py + 0.5 * width * sy, pz);
    for (int s = 1; s <= kSegments; ++s) {
      const double ang = lean * (s - 0.5) / kSegments;
      px += seg * std::sin(ang) * lx, py += seg * std::sin(ang) * ly, pz += seg * std::cos(ang);
      if (s == kSegments) {
        const std::size_t tip = AddVertex(e, px, py, pz);
        AddTriangle(e, prev_l, prev_r, tip, rgb, SurfaceClass::kGrass);
      } else {
        const double half = 0.5 * width * (1.0 - 0.6 * s / kSegments);
        const std::size_t l = AddVertex(e, px - half * sx, py - half * sy, pz);
        const std::size_t r = AddVertex(e, px + half * sx, py + half * sy, pz);
        AddTriangle(e, prev_l, prev_r, r, rgb, SurfaceClass::kGrass);
        AddTriangle(e, prev_l, r, l, rgb, SurfaceClass::kGrass);
        prev_l = l, prev_r = r;
      }
    }
  }
}

// Mulch: wood chips as thin boxes (random length, width, thickness, yaw and tilt) dropped
// at random heights within the mulch layer, overlapping each other.
void WriteChips(std::mt19937_64& rng, const ElementArea& area) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double x_span = area.x1 - area.x0, y_span = area.y1 - area.y0;
  const double mean_area = 0.25 * (kMulch.length_min_m + kMulch.length_max_m) *
                           (kMulch.width_min_m + kMulch.width_max_m);
  const auto chips = static_cast<std::size_t>(kMulch.layers * x_span * y_span / mean_area);
  ElementMesh& e = *area.out;
  for (std::size_t n = 0; n < chips; ++n) {
    const double x = area.x0 + x_span * u01(rng), y = area.y0 + y_span * u01(rng);
    const double len = kMulch.length_min_m + (kMulch.length_max_m - kMulch.length_min_m) * u01(rng);
    const double wid = kMulch.width_min_m + (kMulch.width_max_m - kMulch.width_min_m) * u01(rng);
    const double thk =
        kMulch.thickness_min_m + (kMulch.thickness_max_m - kMulch.thickness_min_m) * u01(rng);
    const double yaw = 2 * kPi * u01(rng), tilt = kMulch.max_tilt_rad * u01(rng),
                 tilt_dir = 2 * kPi * u01(rng);
    const double lift =
        kMulch.layers * 0.5 * (kMulch.thickness_min_m + kMulch.thickness_max_m) * u01(rng);
    const double shade = 0.65 + 0.7 * u01(rng);
    const bool weathered = u01(rng) < 0.3;
    if (!area.inside(x, y)) continue;
    const std::array<std::uint8_t, 3> rgb =
        weathered ? std::array<std::uint8_t, 3>{ToByte(0.20 * shade), ToByte(0.16 * shade),
                                                ToByte(0.12 * shade)}
                  : std::array<std::uint8_t, 3>{ToByte(0.30 * shade), ToByte(0.19 * shade),
                                                ToByte(0.10 * shade)};
    // Box axes: up tilted by `tilt` toward tilt_dir; along = yaw direction made
    // perpendicular to up; across = up x along.
    const double up[3] = {std::sin(tilt) * std::cos(tilt_dir), std::sin(tilt) * std::sin(tilt_dir),
                          std::cos(tilt)};
    double a[3] = {std::cos(yaw), std::sin(yaw), 0.0};
    const double d = a[0] * up[0] + a[1] * up[1];
    for (int q = 0; q < 3; ++q) a[q] -= d * up[q];
    const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (double& q : a) q /= na;
    const double b[3] = {up[1] * a[2] - up[2] * a[1], up[2] * a[0] - up[0] * a[2],
                         up[0] * a[1] - up[1] * a[0]};
    const double cz = area.ground(x, y) + lift + 0.5 * thk - 0.001;
    std::size_t v[8];
    for (int q = 0; q < 8; ++q) {
      const double sa_ = (q & 1 ? 0.5 : -0.5) * len, sb = (q & 2 ? 0.5 : -0.5) * wid,
                   sc = (q & 4 ? 0.5 : -0.5) * thk;
      v[q] = AddVertex(e, x + sa_ * a[0] + sb * b[0] + sc * up[0],
                       y + sa_ * a[1] + sb * b[1] + sc * up[1],
                       cz + sa_ * a[2] + sb * b[2] + sc * up[2]);
    }
    // Six faces, two triangles each (outward winding does not matter: shading is two-sided).
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
    for (const auto& f : faces) {
      AddTriangle(e, v[f[0]], v[f[1]], v[f[2]], rgb, SurfaceClass::kMulch);
      AddTriangle(e, v[f[0]], v[f[2]], v[f[3]], rgb, SurfaceClass::kMulch);
    }
  }
}

// Elements of one class over its cells. Small terrains get every element explicitly;
// above the tiling area, cells are grouped in square tiles: a tile wholly of this class
// becomes an instance of one of a few pre-built element tiles (random variant and
// quarter turn, at the tile's mean ground height), a tile partly of it gets explicit
// elements on its class cells only.
void WriteElements(SurfaceClass c, const SurfaceContext& ctx, const std::vector<std::uint8_t>& mask,
                   Terrain& t) {
  const Heightfield& h = t.height;
  const Stream stream = StreamOf(c);
  std::mt19937_64 rng = MakeStream(ctx.seed, stream, 3);
  const auto write = [&](const ElementArea& a) {
    if (c == SurfaceClass::kGrass)
      WriteBlades(rng, a);
    else
      WriteChips(rng, a);
  };
  const auto cell_of = [&](double x, double y) {
    const int i = std::clamp(static_cast<int>(std::lround(x / h.cell_m)), 0, h.nx - 1);
    const int j = std::clamp(static_cast<int>(std::lround((y - h.y0_m) / h.cell_m)), 0, h.ny - 1);
    return h.Index(i, j);
  };
  const auto in_mask = [&](double x, double y) { return mask[cell_of(x, y)] != 0; };
  const auto ground = [&](double x, double y) { return h.Sample(x, y); };
  const double x_max = h.x_m(h.nx - 1), y_min = h.y_m(0), y_max = h.y_m(h.ny - 1);
  if (x_max * (y_max - y_min) <= ctx.tile_elements_above_m2) {
    write({0.0, x_max, y_min, y_max, in_mask, ground, &t.elements});
    return;
  }
  // Tile variants of this class, on flat ground z = 0.
  const double size = t.tile_size_m;
  const auto first_tile = static_cast<std::uint32_t>(t.tiles.size());
  constexpr int kVariants = 4;
  for (int v = 0; v < kVariants; ++v) {
    t.tiles.emplace_back();
    write({0.0, size, 0.0, size, [](double, double) { return true; },
           [](double, double) { return 0.0; }, &t.tiles.back()});
  }
  std::mt19937_64 placement = MakeStream(ctx.seed, stream, 4);
  const int cells = std::max(1, static_cast<int>(std::lround(size / h.cell_m)));
  for (int j0 = 0; j0 + 1 < h.ny; j0 += cells) {
    for (int i0 = 0; i0 + 1 < h.nx; i0 += cells) {
      const int i1 = std::min(h.nx - 1, i0 + cells), j1 = std::min(h.ny - 1, j0 + cells);
      std::size_t in = 0, all = 0;
      double z_sum = 0.0;
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const std::size_t k = h.Index(i, j);
          in += mask[k] != 0, all += 1, z_sum += h.z[k];
        }
      const std::uint64_t draw = placement();
      if (in == 0) continue;
      const bool whole = in == all && i1 - i0 == cells && j1 - j0 == cells;
      if (whole) {
        // Roots sink 5 mm more than on the explicit path so dips in the soil stay covered.
        t.instances.push_back({first_tile + static_cast<std::uint32_t>(draw % kVariants),
                               static_cast<float>(h.x_m(i0)), static_cast<float>(h.y_m(j0)),
                               static_cast<float>(z_sum / all - 0.005),
                               static_cast<std::uint8_t>((draw >> 8) % 4)});
      } else {
        write({h.x_m(i0), h.x_m(i1), h.y_m(j0), h.y_m(j1), in_mask, ground, &t.elements});
      }
    }
  }
}

}  // namespace

std::vector<float> SynthesizeGround(SurfaceClass surface, const SurfaceContext& ctx,
                                    const Heightfield& grid) {
  // Gravel's heights are its rocks (WriteRocks); every other class starts from WriteGround.
  if (surface == SurfaceClass::kGravel || surface == SurfaceClass::kCoarseGravel) return {};
  const SurfaceModel& m = ModelOf(surface);
  FbmSpec spec{grid.nx,        grid.ny,        grid.cell_m,
               m.ground_hurst, m.ground_rms_m, m.ground_correlation_m};
  if (surface == SurfaceClass::kUnknown) {
    if (ctx.base->type == TerrainSurface::kHeightmap)
      spec.rms_m = 0.0;  // the file's relief only
    else
      spec.rms_m = ctx.base->rms_height_m;
    spec.hurst = ctx.base->hurst;
    spec.correlation_length_m = ctx.base->correlation_length_m;
  }
  if (!(spec.rms_m > 0)) return {};
  return SynthesizeFbm(spec, StreamSeed(ctx.seed, StreamOf(surface), 1));
}

const SurfaceModel& ModelOf(SurfaceClass surface) {
  static const std::array<SurfaceModel, core::kSurfaceClassCount> kModels = [] {
    std::array<SurfaceModel, core::kSurfaceClassCount> m;
    for (int c = 0; c < core::kSurfaceClassCount; ++c)
      m[c] = MakeModel(static_cast<SurfaceClass>(c));
    return m;
  }();
  return kModels[static_cast<int>(surface)];
}

void GenerateSurface(SurfaceClass surface, const SurfaceContext& context,
                     const std::vector<std::uint8_t>& mask, Terrain& terrain) {
  const SurfaceModel& m = ModelOf(surface);
  switch (surface) {
    case SurfaceClass::kGravel:
      WriteRocks(kGravel, m, context, surface, mask, terrain);
      break;
    case SurfaceClass::kCoarseGravel:
      WriteRocks(kCoarseGravel, m, context, surface, mask, terrain);
      break;
    case SurfaceClass::kRoughPaper:
      WritePaper(m, context, mask, terrain);
      break;
    case SurfaceClass::kGrass:
      WriteGround(surface, m, context, mask, terrain);
      WriteElements(surface, context, mask, terrain);
      break;
    case SurfaceClass::kMulch:
      WriteGround(surface, m, context, mask, terrain);
      WriteElements(surface, context, mask, terrain);
      break;
    default:
      WriteGround(surface, m, context, mask, terrain);
      break;
  }
}

}  // namespace roughscan::sim
