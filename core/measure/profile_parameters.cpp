#include "core/measure/profile_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "core/measure/noise_floor.hpp"

namespace roughscan::core {

namespace {

using Complex = std::complex<double>;

// In-place radix-2 FFT (size a power of two): X_j = sum_i x_i exp(sign 2 pi i j i / n).
void Fft(std::vector<Complex>& a, double sign) {
  const std::size_t n = a.size();
  // Bit-reversal permutation.
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  // Butterflies of growing length.
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = sign * 2.0 * std::numbers::pi / static_cast<double>(len);
    const Complex step(std::cos(angle), std::sin(angle));
    for (std::size_t i = 0; i < n; i += len) {
      Complex w(1.0, 0.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const Complex u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= step;
      }
    }
  }
}

std::size_t NextPowerOfTwo(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// The finite samples sorted by x.
std::vector<std::pair<double, double>> FiniteSorted(std::span<const double> x_m,
                                                    std::span<const double> z_m) {
  std::vector<std::pair<double, double>> points;
  points.reserve(x_m.size());
  for (std::size_t i = 0; i < x_m.size(); ++i)
    if (std::isfinite(x_m[i]) && std::isfinite(z_m[i])) points.emplace_back(x_m[i], z_m[i]);
  std::sort(points.begin(), points.end());
  return points;
}

// Residuals from the least-squares line z = a + b x (centred sums).
void RemoveMeanLine(std::vector<std::pair<double, double>>& points) {
  const double n = static_cast<double>(points.size());
  double mx = 0.0, mz = 0.0;
  for (const auto& [x, z] : points) mx += x, mz += z;
  mx /= n, mz /= n;
  double sxx = 0.0, sxz = 0.0;
  for (const auto& [x, z] : points) sxx += (x - mx) * (x - mx), sxz += (x - mx) * (z - mz);
  const double b = sxx > 0.0 ? sxz / sxx : 0.0;
  for (auto& [x, z] : points) z -= mz + b * (x - mx);
}

// Ra, Rq, Rsk, Rku from the moments of the residuals.
void AmplitudeParameters(const std::vector<std::pair<double, double>>& points,
                         ProfileParameters& out) {
  double m1 = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0;
  for (const auto& [x, r] : points) {
    const double r2 = r * r;
    m1 += std::abs(r), m2 += r2, m3 += r2 * r, m4 += r2 * r2;
  }
  const double n = static_cast<double>(points.size());
  m1 /= n, m2 /= n, m3 /= n, m4 /= n;
  out.ra_m = m1;
  out.rq_m = std::sqrt(m2);
  out.rsk = m2 > 0.0 ? m3 / (m2 * out.rq_m) : kProfileNaN;
  out.rku = m2 > 0.0 ? m4 / (m2 * m2) : kProfileNaN;
}

// Rz: the mean peak-to-valley height over five equal sampling lengths.
double TenPointHeight(const std::vector<std::pair<double, double>>& points) {
  constexpr int kLengths = 5;
  const double x0 = points.front().first, span = points.back().first - x0;
  double sum = 0.0;
  int used = 0;
  for (int s = 0; s < kLengths; ++s) {
    double lo = INFINITY, hi = -INFINITY;
    int n = 0;
    for (const auto& [x, r] : points) {
      const int segment = std::min(kLengths - 1, static_cast<int>((x - x0) / span * kLengths));
      if (segment != s) continue;
      lo = std::min(lo, r), hi = std::max(hi, r), ++n;
    }
    if (n >= 2) sum += hi - lo, ++used;
  }
  return used > 0 ? sum / used : kProfileNaN;
}

// The residuals on the uniform grid of spacing dx (linear interpolation).
std::vector<double> Resample(const std::vector<std::pair<double, double>>& points, double dx) {
  const double x0 = points.front().first;
  const std::size_t m =
      static_cast<std::size_t>(std::floor((points.back().first - x0) / dx + 1e-9)) + 1;
  std::vector<double> grid(m);
  std::size_t j = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double x = x0 + dx * static_cast<double>(i);
    while (j + 2 < points.size() && points[j + 1].first < x) ++j;
    const auto& [xa, za] = points[j];
    const auto& [xb, zb] = points[std::min(j + 1, points.size() - 1)];
    const double t = xb > xa ? std::clamp((x - xa) / (xb - xa), 0.0, 1.0) : 0.0;
    grid[i] = za + t * (zb - za);
  }
  return grid;
}

// The first lag where the autocorrelation falls to 0.2 (sums r_i r_{i+k} by FFT).
double CorrelationLength(const std::vector<double>& r, double dx) {
  constexpr double kThreshold = 0.2;
  const std::size_t m = r.size();
  std::vector<Complex> a(NextPowerOfTwo(2 * m), Complex(0.0, 0.0));
  for (std::size_t i = 0; i < m; ++i) a[i] = r[i];
  Fft(a, -1.0);
  for (auto& v : a) v = Complex(std::norm(v), 0.0);
  Fft(a, +1.0);  // a[k] = P * sum_i r_i r_{i+k}
  const double c0 = a[0].real() / static_cast<double>(m);
  if (!(c0 > 0.0)) return kProfileNaN;
  double previous = 1.0;
  for (std::size_t k = 1; k <= m / 2; ++k) {
    const double rho = a[k].real() / static_cast<double>(m - k) / c0;
    if (rho <= kThreshold)
      return dx * (static_cast<double>(k - 1) + (previous - kThreshold) / (previous - rho));
    previous = rho;
  }
  return kProfileNaN;
}

// The Hann-windowed periodogram's log-log slope over j = 2 .. M/4.
void PsdSlope(const std::vector<double>& r, double dx, ProfileParameters& out) {
  const std::size_t m = r.size();
  const std::size_t p = NextPowerOfTwo(m);
  std::vector<Complex> a(p, Complex(0.0, 0.0));
  for (std::size_t i = 0; i < m; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                          static_cast<double>(m - 1));
    a[i] = w * r[i];
  }
  Fft(a, -1.0);
  // Frequencies of the padded transform f = j / (P dx); the band 2 / (M dx) .. 1 / (4 dx).
  const double length_m = static_cast<double>(m) * dx;
  std::vector<double> f, power;
  for (std::size_t j = 1; j < p / 2; ++j) {
    const double fj = static_cast<double>(j) / (static_cast<double>(p) * dx);
    if (fj < 2.0 / length_m || fj > 0.25 / dx) continue;
    f.push_back(fj);
    power.push_back(std::norm(a[j]));  // the normalisation does not change the slope
  }
  out.psd_slope = LogLogSlope(f, power);
  if (!f.empty()) out.psd_f_low_per_m = f.front(), out.psd_f_high_per_m = f.back();
}

// The least-squares slope of log sigma vs log w of a variance per scale.
double SigmaSlope(std::span<const double> scales_m, const std::vector<double>& variance_m2) {
  std::vector<double> sigma(variance_m2.size());
  for (std::size_t k = 0; k < sigma.size(); ++k) sigma[k] = std::sqrt(variance_m2[k]);
  return LogLogSlope(scales_m, sigma);
}

// Mean per scale of the finite per-frame variances of frames [begin, end).
std::vector<double> MeanVariance(const std::vector<std::vector<double>>& frames, std::size_t scales,
                                 std::size_t begin, std::size_t end) {
  std::vector<double> sum(scales, 0.0), count(scales, 0.0);
  for (std::size_t f = begin; f < end; ++f)
    for (std::size_t k = 0; k < scales && k < frames[f].size(); ++k)
      if (std::isfinite(frames[f][k])) sum[k] += frames[f][k], count[k] += 1.0;
  for (std::size_t k = 0; k < scales; ++k) sum[k] = count[k] > 0 ? sum[k] / count[k] : kProfileNaN;
  return sum;
}

}  // namespace

double LogLogSlope(std::span<const double> x, std::span<const double> y) {
  std::vector<std::pair<double, double>> points;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i]) && x[i] > 0.0 && y[i] > 0.0)
      points.emplace_back(std::log(x[i]), std::log(y[i]));
  if (points.size() < 2) return kProfileNaN;
  double mx = 0.0, my = 0.0;
  for (const auto& [a, b] : points) mx += a, my += b;
  mx /= static_cast<double>(points.size()), my /= static_cast<double>(points.size());
  double sxx = 0.0, sxy = 0.0;
  for (const auto& [a, b] : points) sxx += (a - mx) * (a - mx), sxy += (a - mx) * (b - my);
  return sxx > 0.0 ? sxy / sxx : kProfileNaN;
}

ProfileParameters ComputeProfileParameters(std::span<const double> x_m,
                                           std::span<const double> z_m) {
  if (x_m.size() != z_m.size())
    throw std::invalid_argument("ComputeProfileParameters: x_m has " + std::to_string(x_m.size()) +
                                " samples, z_m " + std::to_string(z_m.size()));
  ProfileParameters out;
  std::vector<std::pair<double, double>> points = FiniteSorted(x_m, z_m);
  if (points.size() < static_cast<std::size_t>(kMinProfileParameterSamples) ||
      !(points.back().first > points.front().first))
    return out;
  // Amplitude parameters and Rz on the residuals from the mean line.
  RemoveMeanLine(points);
  out.samples = static_cast<int>(points.size());
  AmplitudeParameters(points, out);
  out.rz_m = TenPointHeight(points);
  // Spacing-dependent parameters on the uniform grid of the median spacing.
  std::vector<double> gaps;
  for (std::size_t i = 1; i < points.size(); ++i)
    if (points[i].first > points[i - 1].first)
      gaps.push_back(points[i].first - points[i - 1].first);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2),
                   gaps.end());
  const double dx = gaps[gaps.size() / 2];
  const std::vector<double> grid = Resample(points, dx);
  if (grid.size() < static_cast<std::size_t>(kMinProfileParameterSamples)) return out;
  out.correlation_length_m = CorrelationLength(grid, dx);
  PsdSlope(grid, dx, out);
  return out;
}

namespace {

// slope +- t_{0.975, B-1} sd(slopes) / sqrt(B) into `out` (nothing with fewer than 2 slopes).
void BatchMeansInterval(const std::vector<double>& slopes, ScalingExponent& out) {
  out.blocks = static_cast<int>(slopes.size());
  if (slopes.size() < 2 || !std::isfinite(out.slope)) return;
  double m = 0.0, ss = 0.0;
  for (double s : slopes) m += s;
  m /= static_cast<double>(slopes.size());
  for (double s : slopes) ss += (s - m) * (s - m);
  const double half = StudentT975(out.blocks - 1) *
                      std::sqrt(ss / static_cast<double>(slopes.size() - 1)) /
                      std::sqrt(static_cast<double>(slopes.size()));
  out.ci_low = out.slope - half;
  out.ci_high = out.slope + half;
}

}  // namespace

ScalingExponent FitProfileScalingExponent(
    std::span<const double> scales_m, const std::vector<double>& variance_m2,
    const std::vector<std::vector<double>>& block_variance_m2) {
  ScalingExponent out;
  for (double v : variance_m2) out.scales += std::isfinite(v) && v > 0.0;
  out.slope = SigmaSlope(scales_m, variance_m2);
  std::vector<double> slopes;
  for (const std::vector<double>& block : block_variance_m2) {
    const double s = SigmaSlope(scales_m, block);
    if (std::isfinite(s)) slopes.push_back(s);
  }
  BatchMeansInterval(slopes, out);
  return out;
}

ScalingExponent FitScalingExponent(std::span<const double> scales_m,
                                   const std::vector<std::vector<double>>& frame_variance_m2) {
  ScalingExponent out;
  const std::size_t scales = scales_m.size(), frames = frame_variance_m2.size();
  // The point estimate: the run-mean variance per scale.
  const std::vector<double> mean = MeanVariance(frame_variance_m2, scales, 0, frames);
  for (double v : mean) out.scales += std::isfinite(v) && v > 0.0;
  out.slope = SigmaSlope(scales_m, mean);
  // Batch means: B consecutive blocks, one slope each.
  const std::size_t blocks = std::min<std::size_t>(10, frames / 2);
  std::vector<double> slopes;
  for (std::size_t b = 0; b < blocks; ++b) {
    const double s = SigmaSlope(
        scales_m,
        MeanVariance(frame_variance_m2, scales, b * frames / blocks, (b + 1) * frames / blocks));
    if (std::isfinite(s)) slopes.push_back(s);
  }
  BatchMeansInterval(slopes, out);
  return out;
}

}  // namespace roughscan::core
