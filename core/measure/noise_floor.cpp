#include "core/measure/noise_floor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/base/median.hpp"
#include "core/measure/multiscale_variance.hpp"

namespace roughscan::core {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMadToSigma = 1.482602218505602;  // 1 / Phi^-1(3/4)

// Mean and 95 % interval of the values (chronological) by batch means; the interval ends
// are NaN with fewer than two values.
struct MeanInterval {
  double mean = kNaN, low = kNaN, high = kNaN;
  int batches = 0;
};

MeanInterval BatchMeans(const std::vector<double>& values) {
  MeanInterval r;
  const int n = static_cast<int>(values.size());
  if (n == 0) return r;
  double sum = 0.0;
  for (double v : values) sum += v;
  r.mean = sum / n;
  if (n < 2) return r;
  // B batches of consecutive values, sizes differing by at most one.
  const int b = std::min(kMaxBatches, n);
  double sum_b = 0.0, sum_b2 = 0.0;
  for (int k = 0; k < b; ++k) {
    const int lo = static_cast<int>(static_cast<long long>(n) * k / b);
    const int hi = static_cast<int>(static_cast<long long>(n) * (k + 1) / b);
    double s = 0.0;
    for (int i = lo; i < hi; ++i) s += values[i];
    const double m = s / (hi - lo);
    sum_b += m;
    sum_b2 += m * m;
  }
  // se = sd(batch means) / sqrt(B), sd with B - 1 degrees of freedom.
  const double mean_b = sum_b / b;
  const double var_b = std::max(0.0, (sum_b2 - b * mean_b * mean_b) / (b - 1));
  const double half = StudentT975(b - 1) * std::sqrt(var_b / b);
  r.low = r.mean - half;
  r.high = r.mean + half;
  r.batches = b;
  return r;
}

// The floor's systematic uncertainty added in quadrature to an interval's half width.
void WidenForFloor(double floor_m2, MeanInterval& m) {
  if (!std::isfinite(m.low) || !std::isfinite(floor_m2)) return;
  const double half = std::hypot(0.5 * (m.high - m.low), kFloorRelativeUncertainty * floor_m2);
  m.low = m.mean - half;
  m.high = m.mean + half;
}

double SqrtOrZero(double v) { return std::isfinite(v) ? std::sqrt(std::max(0.0, v)) : kNaN; }
}  // namespace

double StudentT975(int dof) {
  static constexpr double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365,
                                      2.306,  2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
                                      2.131,  2.120, 2.110, 2.101, 2.093, 2.086};
  if (dof < 1) return kNaN;
  if (dof <= 20) return kTable[dof - 1];
  if (dof <= 30) return 2.042 + (2.086 - 2.042) * (30 - dof) / 10.0;
  return 1.96 + 0.082 * 30.0 / dof;  // within 0.3 % of the exact quantile beyond 30
}

HeightNoise EstimateHeightNoise(std::span<const double> x_m, std::span<const double> z_m,
                                std::vector<double>& scratch) {
  HeightNoise out;
  scratch.clear();
  const std::size_t n = std::min(x_m.size(), z_m.size());
  // e_j = (z_j - a z_{j-1} - b z_{j+1}) / sqrt(1 + a^2 + b^2) over consecutive finite triples
  // whose x is strictly ordered (either direction).
  double sum_sq = 0.0;
  for (std::size_t j = 1; j + 1 < n; ++j) {
    const double x0 = x_m[j - 1], x1 = x_m[j], x2 = x_m[j + 1];
    const double z0 = z_m[j - 1], z1 = z_m[j], z2 = z_m[j + 1];
    if (!(std::isfinite(x0) && std::isfinite(x1) && std::isfinite(x2) && std::isfinite(z0) &&
          std::isfinite(z1) && std::isfinite(z2)))
      continue;
    const double span = x2 - x0;
    if (span == 0.0) continue;
    const double a = (x2 - x1) / span, b = (x1 - x0) / span;
    if (a <= 0.0 || b <= 0.0) continue;  // x not strictly ordered through the triple
    const double e = (z1 - a * z0 - b * z2) / std::sqrt(1.0 + a * a + b * b);
    sum_sq += e * e;
    scratch.push_back(e);
  }
  out.triples = static_cast<int>(scratch.size());
  if (out.triples < 2) return out;
  out.variance_m2 = sum_sq / out.triples;
  // MAD about the median.
  const double med = MedianInPlace(scratch.data(), scratch.size());
  for (double& e : scratch) e = std::abs(e - med);
  const double mad = MedianInPlace(scratch.data(), scratch.size());
  out.mad_variance_m2 = (kMadToSigma * mad) * (kMadToSigma * mad);
  return out;
}

double NoiseFloorVariance(double noise_variance_m2, int samples) {
  if (samples < 3 || !std::isfinite(noise_variance_m2)) return kNaN;
  return noise_variance_m2 * (samples - 2) / samples;
}

std::vector<ScaleRoughness> SummariseRoughness(std::span<const double> scales_m,
                                               std::span<const double> variance_m2,
                                               std::span<const double> floor_variance_m2,
                                               int frames) {
  const std::size_t scales = scales_m.size();
  const std::size_t cells = static_cast<std::size_t>(std::max(0, frames)) * scales;
  if (variance_m2.size() != cells || floor_variance_m2.size() != cells)
    throw std::invalid_argument("SummariseRoughness: " + std::to_string(frames) + " frames x " +
                                std::to_string(scales) + " scales need " + std::to_string(cells) +
                                " values, got " + std::to_string(variance_m2.size()) + " and " +
                                std::to_string(floor_variance_m2.size()));
  std::vector<ScaleRoughness> out(scales);
  std::vector<double> v, f, c;
  for (std::size_t s = 0; s < scales; ++s) {
    ScaleRoughness& r = out[s];
    r.scale_m = scales_m[s];
    // The frames that measured this scale, in order.
    v.clear();
    f.clear();
    c.clear();
    for (int i = 0; i < frames; ++i) {
      const double vi = variance_m2[static_cast<std::size_t>(i) * scales + s];
      if (!std::isfinite(vi)) continue;
      double fi = floor_variance_m2[static_cast<std::size_t>(i) * scales + s];
      if (!std::isfinite(fi)) fi = 0.0;
      v.push_back(vi);
      f.push_back(fi);
      c.push_back(vi - fi);
    }
    r.frames = static_cast<int>(v.size());
    if (v.empty()) continue;
    // Uncorrected (the paper's) and corrected variances with their intervals.
    const MeanInterval mv = BatchMeans(v), mf = BatchMeans(f);
    MeanInterval mc = BatchMeans(c);
    WidenForFloor(mf.mean, mc);
    r.batches = mv.batches;
    r.std_m = SqrtOrZero(mv.mean);
    r.noise_floor_std_m = SqrtOrZero(mf.mean);
    r.std_ci_low_m = SqrtOrZero(mv.low);
    r.std_ci_high_m = SqrtOrZero(mv.high);
    r.corrected_ci_low_m = SqrtOrZero(mc.low);
    r.corrected_ci_high_m = SqrtOrZero(mc.high);
    // Below the floor: the corrected variance is not resolved above zero; report the
    // interval's upper end, an upper bound of the true std (0 .. bound is the interval).
    r.upper_bound = std::isfinite(mc.low) ? mc.low <= 0.0 : mc.mean <= 0.0;
    if (r.upper_bound) {
      // Never above the uncorrected std, itself an upper bound (the noise only adds).
      r.corrected_std_m = std::isfinite(mc.high) ? std::min(SqrtOrZero(mc.high), r.std_m) : r.std_m;
      r.corrected_ci_low_m = 0.0;
      r.corrected_ci_high_m = r.corrected_std_m;
    } else {
      r.corrected_std_m = SqrtOrZero(mc.mean);
    }
  }
  return out;
}

std::vector<ScaleRoughness> ProfileRoughness(MultiscaleVariance& kernel,
                                             std::span<const double> x_m,
                                             std::span<const double> z_m,
                                             const MultiscaleResult& whole,
                                             const HeightNoise& noise) {
  const std::size_t scales = whole.scales_m.size();
  const std::size_t n = std::min(x_m.size(), z_m.size());
  // Each block like a frame: its corrected and uncorrected variances per scale.
  std::vector<std::vector<double>> block_v(scales), block_c(scales);
  std::vector<double> scratch;
  MultiscaleResult block;
  for (int b = 0; b < kProfileBlocks; ++b) {
    const std::size_t lo = n * b / kProfileBlocks, hi = n * (b + 1) / kProfileBlocks;
    const auto bx = x_m.subspan(lo, hi - lo), bz = z_m.subspan(lo, hi - lo);
    kernel.Compute(bx, bz, block);
    const double s2 = EstimateHeightNoise(bx, bz, scratch).variance_m2;
    for (std::size_t s = 0; s < scales; ++s) {
      // Only scales at most half a block: a block must hold many windows.
      if (block.samples[s] == 0 || 2 * static_cast<std::size_t>(block.samples[s]) > hi - lo ||
          !std::isfinite(block.variance_m2[s]))
        continue;
      const double f = NoiseFloorVariance(s2, block.samples[s]);
      block_v[s].push_back(block.variance_m2[s]);
      block_c[s].push_back(block.variance_m2[s] - (std::isfinite(f) ? f : 0.0));
    }
  }
  // The whole profile's values with the blocks' batch-means half widths (on the variance).
  std::vector<ScaleRoughness> out(scales);
  for (std::size_t s = 0; s < scales; ++s) {
    ScaleRoughness& r = out[s];
    r.scale_m = whole.scales_m[s];
    r.frames = whole.windows[s];
    const double v = whole.variance_m2[s];
    if (!std::isfinite(v)) continue;
    double f = NoiseFloorVariance(noise.variance_m2, whole.samples[s]);
    if (!std::isfinite(f)) f = 0.0;
    const double c = v - f;
    const MeanInterval mv = BatchMeans(block_v[s]), mc = BatchMeans(block_c[s]);
    const bool has_ci = mv.batches >= 2;
    const double hv = has_ci ? 0.5 * (mv.high - mv.low) : kNaN;
    const double hc =
        has_ci ? std::hypot(0.5 * (mc.high - mc.low), kFloorRelativeUncertainty * f) : kNaN;
    r.batches = mv.batches;
    r.std_m = SqrtOrZero(v);
    r.noise_floor_std_m = SqrtOrZero(f);
    r.std_ci_low_m = has_ci ? SqrtOrZero(v - hv) : kNaN;
    r.std_ci_high_m = has_ci ? SqrtOrZero(v + hv) : kNaN;
    // Below the floor as in SummariseRoughness.
    r.upper_bound = has_ci ? c - hc <= 0.0 : c <= 0.0;
    if (r.upper_bound) {
      r.corrected_std_m = has_ci ? std::min(SqrtOrZero(c + hc), r.std_m) : r.std_m;
      r.corrected_ci_low_m = 0.0;
      r.corrected_ci_high_m = r.corrected_std_m;
    } else {
      r.corrected_std_m = SqrtOrZero(c);
      r.corrected_ci_low_m = has_ci ? SqrtOrZero(c - hc) : kNaN;
      r.corrected_ci_high_m = has_ci ? SqrtOrZero(c + hc) : kNaN;
    }
  }
  return out;
}

}  // namespace roughscan::core
