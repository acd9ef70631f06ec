#include "core/measure/line_fit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/base/median.hpp"

namespace roughscan::core {

namespace {

constexpr double kHuberK = 1.345;
constexpr double kTukeyC = 4.685;
constexpr int kMaxIterations = 50;

// Weighted least squares on centred samples: minimise sum w (z - a - b x)^2.
bool WeightedLine(const double* x, const double* z, const double* w, std::size_t m, double& a,
                  double& b) {
  double sw = 0, sx = 0, sz = 0;
  for (std::size_t i = 0; i < m; ++i) {
    sw += w[i];
    sx += w[i] * x[i];
    sz += w[i] * z[i];
  }
  if (!(sw > 0)) return false;
  const double mx = sx / sw, mz = sz / sw;
  double sxx = 0, sxz = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double dx = x[i] - mx;
    sxx += w[i] * dx * dx;
    sxz += w[i] * dx * (z[i] - mz);
  }
  if (!(sxx > 0)) return false;
  b = sxz / sxx;
  a = mz - b * mx;
  return true;
}

// MAD scale of the residuals of (a, b); `tmp` holds m values. Floors at a tiny fraction of
// the data spread so an exact fit through most samples stays well defined.
double MadScale(const double* x, const double* z, std::size_t m, double a, double b, double floor,
                double* tmp) {
  for (std::size_t i = 0; i < m; ++i) tmp[i] = z[i] - a - b * x[i];
  const double med = MedianInPlace(tmp, m);
  for (std::size_t i = 0; i < m; ++i) tmp[i] = std::abs(tmp[i] - med);
  return std::max(MedianInPlace(tmp, m) / kMadPerSigma, floor);
}

// Iteratively reweighted least squares with re-estimated MAD scale; `w`, `tmp` hold m.
void Irls(Detrend kind, const double* x, const double* z, std::size_t m, double floor, double* w,
          double* tmp, double& a, double& b) {
  for (int it = 0; it < kMaxIterations; ++it) {
    const double s = MadScale(x, z, m, a, b, floor, tmp);
    for (std::size_t i = 0; i < m; ++i) {
      const double r = std::abs(z[i] - a - b * x[i]);
      if (kind == Detrend::kHuber) {
        w[i] = r <= kHuberK * s ? 1.0 : kHuberK * s / r;
      } else {
        const double u = r / (kTukeyC * s);
        w[i] = u < 1.0 ? (1 - u * u) * (1 - u * u) : 0.0;
      }
    }
    double na = a, nb = b;
    if (!WeightedLine(x, z, w, m, na, nb)) return;  // degenerate weights: keep the last fit
    const double change = std::abs(na - a) + std::abs(nb - b) * 1.0;
    a = na;
    b = nb;
    if (change <= 1e-10 * s) return;
  }
}

}  // namespace

LineFit FitLine(std::span<const double> x, std::span<const double> z, Detrend detrend,
                std::vector<double>& scratch) {
  const std::size_t n = std::min(x.size(), z.size());
  // Gather the finite pairs, centred on their means (conditioning): layout x | z | w | tmp.
  std::size_t m = 0;
  double mx = 0, mz = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(x[i]) && std::isfinite(z[i])) {
      ++m;
      mx += x[i];
      mz += z[i];
    }
  }
  LineFit fit;
  if (m < 2) return fit;
  mx /= static_cast<double>(m);
  mz /= static_cast<double>(m);
  std::size_t need = 4 * m;
  if (detrend == Detrend::kTheilSen) need = std::max(need, 2 * m + m * (m - 1) / 2);
  if (scratch.size() < need) scratch.resize(need);
  double* xs = scratch.data();
  double* zs = xs + m;
  double* w = zs + m;
  double* tmp = w + m;
  double spread = 0;
  for (std::size_t i = 0, k = 0; i < n; ++i) {
    if (!(std::isfinite(x[i]) && std::isfinite(z[i]))) continue;
    xs[k] = x[i] - mx;
    zs[k] = z[i] - mz;
    spread = std::max(spread, std::abs(zs[k]));
    ++k;
  }
  double a = 0, b = 0;
  if (detrend == Detrend::kTheilSen) {
    // Median of pairwise slopes, then median intercept.
    double* slopes = zs + m;
    std::size_t k = 0;
    for (std::size_t i = 0; i < m; ++i)
      for (std::size_t j = i + 1; j < m; ++j)
        if (xs[j] != xs[i]) slopes[k++] = (zs[j] - zs[i]) / (xs[j] - xs[i]);
    if (k == 0) return fit;
    b = MedianInPlace(slopes, k);
    for (std::size_t i = 0; i < m; ++i) slopes[i] = zs[i] - b * xs[i];
    a = MedianInPlace(slopes, m);
  } else {
    std::fill(w, w + m, 1.0);
    if (!WeightedLine(xs, zs, w, m, a, b)) return fit;
    // The MAD floor keeps the scale positive when most samples lie exactly on a line.
    const double floor = 1e-12 * spread + 1e-300;
    if (detrend == Detrend::kHuber || detrend == Detrend::kTukey)
      Irls(Detrend::kHuber, xs, zs, m, floor, w, tmp, a, b);
    if (detrend == Detrend::kTukey) Irls(Detrend::kTukey, xs, zs, m, floor, w, tmp, a, b);
  }
  // Back to uncentred coordinates: z - mz = a + b (x - mx).
  fit.b = b;
  fit.a = a + mz - b * mx;
  fit.ok = true;
  return fit;
}

}  // namespace roughscan::core
