#include "sim/path_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "core/base/math.hpp"
#include "sim/random_streams.hpp"

namespace roughscan::sim {

namespace {

// Stream of the layout draws (a fixed id beside sim/random_streams.hpp's; sub-streams are
// the retries of the centre line and the surroundings).
constexpr std::uint64_t kLayoutStreamSub = 0x1a7047ULL;
constexpr Stream kLayoutStream = static_cast<Stream>(300);
// Centre line draws per layout before giving up (a draw fails when it leaves the lateral
// limit).
constexpr int kLayoutAttempts = 50;
// Patch placement attempts per patch.
constexpr int kPlacementAttempts = 200;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// Index of the last sample with x <= x_m (0 when before the first).
std::size_t SampleBefore(const PathLayout& p, double x_m) {
  const auto it = std::upper_bound(p.x_m.begin(), p.x_m.end(), x_m);
  return it == p.x_m.begin() ? 0 : static_cast<std::size_t>(it - p.x_m.begin() - 1);
}

// Linear interpolation of `v` at x between the samples around it.
double InterpolateAt(const PathLayout& p, const std::vector<double>& v, double x_m) {
  const std::size_t i = std::min(SampleBefore(p, x_m), p.x_m.size() - 2);
  const double t = std::clamp((x_m - p.x_m[i]) / (p.x_m[i + 1] - p.x_m[i]), 0.0, 1.0);
  return (1 - t) * v[i] + t * v[i + 1];
}

// One attempt at the centre line (x, y, heading); false when it leaves |y| <= y_limit.
bool DrawCentreLine(std::mt19937_64& rng, double size_x_m, double y_limit_m, double radius_m,
                    PathLayout& p) {
  p.x_m.clear(), p.y_m.clear(), p.heading_rad.clear();
  double x = -1.0, y = Uniform(rng, -0.5, 0.5) * std::min(1.0, y_limit_m), theta = 0.0;
  // One step of arc length at curvature kappa (heading at the mid-point).
  const auto step = [&](double kappa) {
    const double mid = theta + 0.5 * kappa * kPathStepM;
    x += kPathStepM * std::cos(mid);
    y += kPathStepM * std::sin(mid);
    theta += kappa * kPathStepM;
    p.x_m.push_back(x), p.y_m.push_back(y), p.heading_rad.push_back(theta);
    return std::abs(y) <= y_limit_m;
  };
  p.x_m.push_back(x), p.y_m.push_back(y), p.heading_rad.push_back(theta);
  while (x < size_x_m + 1.0) {
    // A straight.
    const int straight = static_cast<int>(Uniform(rng, 0.5, 2.5) / kPathStepM);
    for (int i = 0; i < straight; ++i)
      if (!step(0.0)) return false;
    // The bend's target heading, mirrored toward the centre when it would carry the path
    // past the limit within the next 2.5 m.
    double target = Uniform(rng, -kMaxPathHeadingRad, kMaxPathHeadingRad);
    if (std::abs(y + 2.5 * std::sin(target)) > y_limit_m)
      target = -std::copysign(Uniform(rng, 0.3, 1.0) * kMaxPathHeadingRad, y);
    const double change = target - theta;
    // Radius: the minimum for half the bends, else up to three times it.
    const double radius = Uniform(rng, 0, 1) < 0.5 ? radius_m : radius_m * Uniform(rng, 1.0, 3.0);
    double kappa = std::copysign(1.0 / radius, change);
    double hold_m = (std::abs(change) - std::abs(kappa) * kBendRampM) / std::abs(kappa);
    if (hold_m < 0) kappa = change / kBendRampM, hold_m = 0;
    // Ramp up, hold, ramp down (kappa at the middle of each ramp step).
    const int ramp = static_cast<int>(std::lround(kBendRampM / kPathStepM));
    const int hold = static_cast<int>(std::lround(hold_m / kPathStepM));
    for (int i = 0; i < ramp; ++i)
      if (!step(kappa * (i + 0.5) / ramp)) return false;
    for (int i = 0; i < hold; ++i)
      if (!step(kappa)) return false;
    for (int i = 0; i < ramp; ++i)
      if (!step(kappa * (ramp - i - 0.5) / ramp)) return false;
  }
  return true;
}

// The width along the line and the envelope of the quick test.
void AddWidthAndEnvelope(std::mt19937_64& rng, const std::array<double, 2>& range, PathLayout& p) {
  const double lambda = Uniform(rng, 4.0, 8.0), phase = Uniform(rng, 0.0, 2 * core::kPi);
  p.half_width_m.resize(p.x_m.size());
  for (std::size_t i = 0; i < p.x_m.size(); ++i) {
    const double s = i * kPathStepM;
    const double w =
        range[0] + (range[1] - range[0]) * 0.5 * (1 + std::sin(2 * core::kPi * s / lambda + phase));
    p.half_width_m[i] = 0.5 * w;
  }
  p.max_half_width_m = 0.5 * range[1];
  // Envelope: every sample widens the bins within max_half_width of its x.
  p.envelope_x0_m = p.x_m.front() - p.max_half_width_m;
  const double span = p.x_m.back() + p.max_half_width_m - p.envelope_x0_m;
  const auto bins = static_cast<std::size_t>(std::ceil(span / PathLayout::kEnvelopeBinM)) + 1;
  p.envelope_lo_m.assign(bins, std::numeric_limits<float>::infinity());
  p.envelope_hi_m.assign(bins, -std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < p.x_m.size(); ++i) {
    const auto b0 = static_cast<std::size_t>((p.x_m[i] - p.max_half_width_m - p.envelope_x0_m) /
                                             PathLayout::kEnvelopeBinM);
    const auto b1 = static_cast<std::size_t>((p.x_m[i] + p.max_half_width_m - p.envelope_x0_m) /
                                             PathLayout::kEnvelopeBinM);
    for (std::size_t b = b0; b <= std::min(b1, bins - 1); ++b) {
      p.envelope_lo_m[b] = std::min(p.envelope_lo_m[b], static_cast<float>(p.y_m[i]));
      p.envelope_hi_m[b] = std::max(p.envelope_hi_m[b], static_cast<float>(p.y_m[i]));
    }
  }
}

}  // namespace

double PathLayout::DistanceToCentre(double x, double y, double* half_width) const {
  // Scan outward from the sample at x while the samples' x stay within the best distance
  // (a sample further along x cannot be nearer).
  const std::size_t i0 = SampleBefore(*this, x);
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_i = i0;
  const auto visit = [&](std::size_t i) {
    const double d = std::hypot(x_m[i] - x, y_m[i] - y);
    if (d < best) best = d, best_i = i;
  };
  for (std::size_t i = i0; i < x_m.size() && x_m[i] - x <= best; ++i) visit(i);
  for (std::size_t i = i0; i-- > 0 && x - x_m[i] <= best;) visit(i);
  if (half_width) *half_width = half_width_m[best_i];
  return best;
}

bool PathLayout::Contains(double x, double y) const {
  // Quick test against the envelope, then the nearest sample.
  const double b = (x - envelope_x0_m) / kEnvelopeBinM;
  if (b < 0 || b >= static_cast<double>(envelope_lo_m.size())) return false;
  const auto bin = static_cast<std::size_t>(b);
  if (y < envelope_lo_m[bin] - max_half_width_m || y > envelope_hi_m[bin] + max_half_width_m)
    return false;
  double half_width = 0.0;
  return DistanceToCentre(x, y, &half_width) < half_width;
}

double PathLayout::CentreYAt(double x) const { return InterpolateAt(*this, y_m, x); }
double PathLayout::HeadingAt(double x) const { return InterpolateAt(*this, heading_rad, x); }
double PathLayout::HalfWidthAt(double x) const { return InterpolateAt(*this, half_width_m, x); }

double PathLayout::MinBendRadiusM() const {
  double max_kappa = 0.0;
  for (std::size_t i = 1; i < heading_rad.size(); ++i)
    max_kappa = std::max(max_kappa, std::abs(heading_rad[i] - heading_rad[i - 1]) / kPathStepM);
  return max_kappa > 0 ? 1.0 / max_kappa : std::numeric_limits<double>::infinity();
}

double MinDrawableBendRadiusM(double max_width_m) { return 0.5 * max_width_m + 0.2; }

PathLayout DrawPathLayout(const PathLayoutSpec& spec) {
  const RegionConfig& r = *spec.region;
  const std::string& key = spec.region_key;
  // Bad input: a reversed or too wide width range, a radius the generator cannot draw.
  const auto& w = r.width_range_m;
  if (!(w[0] <= w[1]))
    throw core::ConfigError(key + ".width_range_m", "must be [narrowest, widest], got [" +
                                                        Num(w[0]) + ", " + Num(w[1]) + "]");
  const double widest_allowed = spec.terrain_size_m[1] - 2 * kPathSideRoomM;
  if (w[1] > widest_allowed)
    throw core::ConfigError(key + ".width_range_m",
                            "widest width " + Num(w[1]) + " m does not fit the terrain (size_m y " +
                                Num(spec.terrain_size_m[1]) + " m leaves at most " +
                                Num(std::max(0.0, widest_allowed)) + " m with " +
                                Num(kPathSideRoomM) + " m each side)");
  const double min_radius = MinDrawableBendRadiusM(w[1]);
  if (r.min_bend_radius_m < min_radius)
    throw core::ConfigError(key + ".min_bend_radius_m",
                            "must be at least " + Num(min_radius) + " m for a path up to " +
                                Num(w[1]) + " m wide (half the width plus 0.2 m), got " +
                                Num(r.min_bend_radius_m));
  // Draw until the line stays within the lateral limit.
  const double y_limit = 0.5 * spec.terrain_size_m[1] - kPathSideRoomM - 0.5 * w[1];
  PathLayout p;
  for (int attempt = 0; attempt < kLayoutAttempts; ++attempt) {
    std::mt19937_64 rng = MakeStream(spec.seed, kLayoutStream, kLayoutStreamSub + attempt);
    if (!DrawCentreLine(rng, spec.terrain_size_m[0], std::max(0.0, y_limit), r.min_bend_radius_m,
                        p))
      continue;
    AddWidthAndEnvelope(rng, w, p);
    return p;
  }
  throw core::ConfigError(key + ".min_bend_radius_m",
                          "no centre line with bends of " + Num(r.min_bend_radius_m) +
                              " m stays inside the terrain (size_m y " +
                              Num(spec.terrain_size_m[1]) + " m) in " +
                              std::to_string(kLayoutAttempts) + " draws");
}

namespace {

// The patch surfaces drawn beside a path (gravel, mulch, grass tussocks, rocks), without
// the base surface (a patch of it would not show).
std::vector<RegionSurface> PatchSurfaces(TerrainSurface base) {
  std::vector<RegionSurface> out;
  for (RegionSurface s : {RegionSurface::kGravel, RegionSurface::kMulch, RegionSurface::kGrass,
                          RegionSurface::kCoarseGravel})
    if (ToTerrainSurface(s) != base) out.push_back(s);
  return out;
}

// The disc's clearance from the path: min over samples of (distance - half width) - radius.
double Clearance(const PathLayout& p, double cx, double cy, double radius) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.x_m.size(); i += 2)
    best = std::min(best, std::hypot(p.x_m[i] - cx, p.y_m[i] - cy) - p.half_width_m[i]);
  return best - radius;
}

}  // namespace

std::vector<RegionConfig> DrawPathSurroundings(const PathLayout& p, const PathLayoutSpec& spec) {
  const RegionConfig& r = *spec.region;
  std::mt19937_64 rng = MakeStream(spec.seed, kLayoutStream, kLayoutStreamSub - 1);
  const std::vector<RegionSurface> surfaces = PatchSurfaces(spec.base);
  const double size_x = spec.terrain_size_m[0], half_y = 0.5 * spec.terrain_size_m[1];
  // Candidate sample range: x from the start's clearance to the far edge.
  const std::size_t i_lo = SampleBefore(p, spec.start_x_m + kStartClearM);
  const std::size_t i_hi = SampleBefore(p, size_x - 0.5);
  std::vector<RegionConfig> out;
  if (i_hi <= i_lo) return out;
  // One disc beside the path at a random sample and side, `offset` beyond the edge
  // (negative: reaching into the path); kept when `accept` holds.
  const auto place = [&](RegionSurface surface, double radius, double offset_lo, double offset_hi,
                         auto&& accept) {
    for (int attempt = 0; attempt < kPlacementAttempts; ++attempt) {
      const auto i = std::uniform_int_distribution<std::size_t>(i_lo, i_hi)(rng);
      const double side = Uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
      const double d = p.half_width_m[i] + radius + Uniform(rng, offset_lo, offset_hi);
      const double cx = p.x_m[i] - side * d * std::sin(p.heading_rad[i]);
      const double cy = p.y_m[i] + side * d * std::cos(p.heading_rad[i]);
      if (std::abs(cy) + radius > half_y - 0.5 || cx - radius < spec.start_x_m + kStartClearM)
        continue;
      if (!accept(cx, cy)) continue;
      RegionConfig disc;
      disc.type = RegionShape::kPatch;
      disc.surface = surface;
      disc.center_m = {cx, cy};
      disc.radius_m = radius;
      out.push_back(disc);
      return;
    }
  };
  // Patches: clear of the path everywhere by 5 cm.
  for (int k = 0; k < r.patches && !surfaces.empty(); ++k) {
    const RegionSurface s =
        surfaces[std::uniform_int_distribution<std::size_t>(0, surfaces.size() - 1)(rng)];
    const double radius = Uniform(rng, 0.3, 0.6);
    place(s, radius, 0.05, 0.6,
          [&](double cx, double cy) { return Clearance(p, cx, cy, radius) >= 0.05; });
  }
  // Obstacles: rocks whose edge reaches 0.5-1.3 radii into the path at their own sample
  // and no more than that elsewhere (not on the inside of a tight bend).
  for (int k = 0; k < r.obstacles; ++k) {
    const double radius = Uniform(rng, 0.08, 0.15);
    place(RegionSurface::kCoarseGravel, radius, -1.3 * radius, -0.5 * radius,
          [&](double cx, double cy) { return Clearance(p, cx, cy, radius) >= -1.3 * radius; });
  }
  return out;
}

}  // namespace roughscan::sim
