#include "core/measure/multiscale_variance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/base/median.hpp"

namespace roughscan::core {

// Working arrays of the least-squares kernel (owned by MultiscaleVariance, reused).
struct LsScratch {
  std::vector<double> x, z, w;  // profile with missing samples at weight 0
  // One block's samples relative to its reference line, and their products.
  std::vector<double> bw, bx, bz, bxx, bxz, bzz;
  // Per window of a block: 1/m (0 when skipped), Cxx (1 when skipped), Cxz, Czz.
  std::vector<double> wk, wc, wxz, wzz;
  std::vector<double> inv_m;  // 1 / m for m = 0 .. n
};

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Window starts per rebuild of the running sums, in units of n.
constexpr int kBlockWindows = 8;

bool Valid(double x, double z) { return std::isfinite(x) && std::isfinite(z); }

// A window is kept when at least 80 % of its n samples are valid (and a line fits).
bool EnoughValid(int m, int n) { return m >= 3 && 5 * m >= 4 * n; }

// Median |x[i+1] - x[i]| over consecutive finite x (NaN when there is no such pair).
double MedianSpacing(std::span<const double> x, std::vector<double>& spacing) {
  spacing.clear();
  for (std::size_t i = 1; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(x[i - 1]))
      spacing.push_back(std::abs(x[i] - x[i - 1]));
  if (spacing.empty()) return kNaN;
  return MedianInPlace(spacing.data(), spacing.size());
}

// Window length in samples for a scale, 0 when it does not fit the profile.
int WindowSamples(double scale_m, double dx_m, std::size_t size) {
  if (!(dx_m > 0) || !std::isfinite(dx_m)) return 0;
  const double n = std::round(scale_m / dx_m);
  if (!(n >= 3) || n > static_cast<double>(size)) return 0;
  return static_cast<int>(n);
}

void PrepareOut(std::span<const double> scales_m, MultiscaleResult& out) {
  out.scales_m.assign(scales_m.begin(), scales_m.end());
  out.variance_m2.assign(scales_m.size(), kNaN);
  out.windows.assign(scales_m.size(), 0);
  out.samples.assign(scales_m.size(), 0);
}

// Least squares, O(N) per scale. Window starts are taken in blocks of B = 8n; at each
// block start the block's B + n - 1 samples are re-expressed relative to the least-squares line of
// its first window (x' = x - x0, z' = z - z0 - b0 x'), the sums m, Σx', Σz', Σx'², Σx'z',
// Σz'² of the first window are built from scratch, then slid one start at a time (add the
// entering sample, remove the leaving one). Subtracting a fixed line leaves every window's
// residuals unchanged but removes the local trend from the sums, so the cancellation in
//   RSS = Czz - Cxz^2 / Cxx,  Cab = Σab - Σa Σb / m,  v = RSS / m
// stays small (a straight line gives 0 to rounding); rebuilding every B starts costs
// O(B + n) per B windows and bounds the drift of the running sums. Missing samples enter with
// weight 0 (x' = z' = 0), so the loop has no branches on validity.
void LeastSquaresScale(const LsScratch& in, int n, LsScratch& work, double& mean_v, int& kept) {
  const int size = static_cast<int>(in.x.size());
  const double* x = in.x.data();
  const double* z = in.z.data();
  const double* w = in.w.data();
  double* bx = work.bx.data();
  double* bz = work.bz.data();
  double* bw = work.bw.data();
  double* bxx = work.bxx.data();
  double* bxz = work.bxz.data();
  double* bzz = work.bzz.data();
  double* wk = work.wk.data();
  double* wc = work.wc.data();
  double* wxz = work.wxz.data();
  double* wzz = work.wzz.data();
  const double* inv = work.inv_m.data();
  double total = 0;
  kept = 0;
  const int block_starts = kBlockWindows * n;
  for (int block = 0; block + n <= size; block += block_starts) {
    const int end = std::min(block + block_starts + n - 1, size);  // samples the block uses
    // Reference line: two-pass least squares over the block's first window.
    double m0 = 0, x0 = 0, z0 = 0;
    for (int i = block; i < block + n; ++i) {
      m0 += w[i];
      x0 += w[i] * x[i];
      z0 += w[i] * z[i];
    }
    double b0 = 0;
    if (m0 > 0) {
      x0 /= m0;
      z0 /= m0;
      double sxx = 0, sxz = 0;
      for (int i = block; i < block + n; ++i) {
        sxx += w[i] * (x[i] - x0) * (x[i] - x0);
        sxz += w[i] * (x[i] - x0) * (z[i] - z0);
      }
      if (sxx > 0) b0 = sxz / sxx;
    }
    for (int i = block; i < end; ++i) {
      const double xr = w[i] * (x[i] - x0);
      const double zr = w[i] * (z[i] - z0 - b0 * (x[i] - x0));
      const int j = i - block;
      bw[j] = w[i];
      bx[j] = xr;
      bz[j] = zr;
      bxx[j] = xr * xr;
      bxz[j] = xr * zr;
      bzz[j] = zr * zr;
    }
    double m = 0, sx = 0, sz = 0, sxx = 0, sxz = 0, szz = 0;
    for (int i = 0; i < n; ++i) {
      m += bw[i];
      sx += bx[i];
      sz += bz[i];
      sxx += bxx[i];
      sxz += bxz[i];
      szz += bzz[i];
    }
    // Pass 1: slide the sums and store each window's centred moments (a window that is
    // not kept gets weight 0 and a harmless denominator).
    const int starts = std::min(block_starts, size - n - block + 1);
    for (int k = 0;; ++k) {
      const int mi = static_cast<int>(m + 0.5);
      const double inv_m = inv[mi];
      const double cxx = sxx - sx * sx * inv_m;
      const bool keep = EnoughValid(mi, n) && cxx > 0;
      wk[k] = keep ? inv_m : 0.0;
      wc[k] = keep ? cxx : 1.0;
      wxz[k] = sxz - sx * sz * inv_m;
      wzz[k] = szz - sz * sz * inv_m;
      kept += keep;
      if (k + 1 == starts) break;
      // Slide: sample k leaves, sample k + n enters.
      const int o = k, e = k + n;
      m += bw[e] - bw[o];
      sx += bx[e] - bx[o];
      sz += bz[e] - bz[o];
      sxx += bxx[e] - bxx[o];
      sxz += bxz[e] - bxz[o];
      szz += bzz[e] - bzz[o];
    }
    // Pass 2 (independent iterations, vectorisable): v = max(0, Czz - Cxz^2 / Cxx) / m.
    double t0 = 0, t1 = 0;
    int k = 0;
    for (; k + 1 < starts; k += 2) {
      t0 += std::max(0.0, wzz[k] - wxz[k] * wxz[k] / wc[k]) * wk[k];
      t1 += std::max(0.0, wzz[k + 1] - wxz[k + 1] * wxz[k + 1] / wc[k + 1]) * wk[k + 1];
    }
    if (k < starts) t0 += std::max(0.0, wzz[k] - wxz[k] * wxz[k] / wc[k]) * wk[k];
    total += t0 + t1;
  }
  mean_v = kept > 0 ? total / kept : kNaN;
}

// 1 / Phi^-1(3/4): the MAD of a normal distribution times this is its standard deviation.
constexpr double kMadToSigma = 1.482602218505602;

// One window by the definition: fit with the chosen detrender over the valid samples,
// v = mean squared residual over them (or the squared MAD scale of the residuals, with
// WindowVariance::kMad). `wx`, `wz` receive the window's valid samples, `residual` its
// residuals (kMad only).
double OneWindowVariance(std::span<const double> x, std::span<const double> z, int start, int n,
                         Detrend detrend, WindowVariance kind, std::vector<double>& wx,
                         std::vector<double>& wz, std::vector<double>& scratch,
                         std::vector<double>& residual) {
  wx.clear();
  wz.clear();
  for (int i = start; i < start + n; ++i) {
    if (!Valid(x[i], z[i])) continue;
    wx.push_back(x[i]);
    wz.push_back(z[i]);
  }
  const int m = static_cast<int>(wx.size());
  if (!EnoughValid(m, n)) return kNaN;
  double a = 0, b = 0;
  if (detrend == Detrend::kLeastSquares) {
    // Two-pass centred least squares.
    double mx = 0, mz = 0;
    for (int i = 0; i < m; ++i) {
      mx += wx[i];
      mz += wz[i];
    }
    mx /= m;
    mz /= m;
    double sxx = 0, sxz = 0;
    for (int i = 0; i < m; ++i) {
      sxx += (wx[i] - mx) * (wx[i] - mx);
      sxz += (wx[i] - mx) * (wz[i] - mz);
    }
    if (!(sxx > 0)) return kNaN;
    b = sxz / sxx;
    a = mz - b * mx;
  } else {
    const LineFit fit = FitLine(wx, wz, detrend, scratch);
    if (!fit.ok) return kNaN;
    a = fit.a;
    b = fit.b;
  }
  if (kind == WindowVariance::kMad) {
    // (1.4826 median |r - median r|)^2.
    residual.clear();
    for (int i = 0; i < m; ++i) residual.push_back(wz[i] - a - b * wx[i]);
    const double centre = MedianInPlace(residual.data(), residual.size());
    for (double& r : residual) r = std::abs(r - centre);
    const double sigma = kMadToSigma * MedianInPlace(residual.data(), residual.size());
    return sigma * sigma;
  }
  double rss = 0;
  for (int i = 0; i < m; ++i) {
    const double r = wz[i] - a - b * wx[i];
    rss += r * r;
  }
  return rss / m;
}

// Every window start of one scale by the definition (O(N·n)).
void DirectScale(std::span<const double> x, std::span<const double> z, int n, Detrend detrend,
                 WindowVariance kind, std::vector<double>& wx, std::vector<double>& wz,
                 std::vector<double>& scratch, std::vector<double>& residual, double& mean_v,
                 int& kept) {
  double total = 0;
  kept = 0;
  const int size = static_cast<int>(x.size());
  for (int start = 0; start + n <= size; ++start) {
    const double v = OneWindowVariance(x, z, start, n, detrend, kind, wx, wz, scratch, residual);
    if (!std::isfinite(v)) continue;
    total += v;
    ++kept;
  }
  mean_v = kept > 0 ? total / kept : kNaN;
}

void CheckLengths(std::span<const double> x_m, std::span<const double> z_m) {
  if (x_m.size() != z_m.size())
    throw std::invalid_argument("multiscale variance: x has " + std::to_string(x_m.size()) +
                                " samples but z has " + std::to_string(z_m.size()));
}

}  // namespace

MultiscaleVariance::~MultiscaleVariance() = default;
MultiscaleVariance::MultiscaleVariance(MultiscaleVariance&&) noexcept = default;
MultiscaleVariance& MultiscaleVariance::operator=(MultiscaleVariance&&) noexcept = default;

MultiscaleVariance::MultiscaleVariance(std::vector<double> scales_m, Detrend detrend,
                                       WindowVariance window_variance)
    : scales_m_(std::move(scales_m)),
      detrend_(detrend),
      window_variance_(window_variance),
      ls_(std::make_unique<LsScratch>()) {
  for (double w : scales_m_)
    if (!(w > 0) || !std::isfinite(w))
      throw std::invalid_argument("multiscale variance: scale must be > 0 m, got " +
                                  std::to_string(w));
}

void MultiscaleVariance::Compute(std::span<const double> x_m, std::span<const double> z_m,
                                 MultiscaleResult& out) {
  CheckLengths(x_m, z_m);
  PrepareOut(scales_m_, out);
  out.dx_m = MedianSpacing(x_m, spacing_);
  // The running-sum kernel: least squares lines and mean-square variances only.
  const bool running_sums =
      detrend_ == Detrend::kLeastSquares && window_variance_ == WindowVariance::kMeanSquare;
  if (running_sums) {
    // Missing samples become weight 0 at (0, 0).
    LsScratch& ls = *ls_;
    const std::size_t size = x_m.size();
    ls.x.resize(size);
    ls.z.resize(size);
    ls.w.resize(size);
    for (std::size_t i = 0; i < size; ++i) {
      const bool ok = Valid(x_m[i], z_m[i]);
      ls.x[i] = ok ? x_m[i] : 0.0;
      ls.z[i] = ok ? z_m[i] : 0.0;
      ls.w[i] = ok ? 1.0 : 0.0;
    }
  }
  for (std::size_t k = 0; k < scales_m_.size(); ++k) {
    const int n = WindowSamples(scales_m_[k], out.dx_m, x_m.size());
    if (n == 0) continue;
    out.samples[k] = n;
    if (running_sums) {
      LsScratch& ls = *ls_;
      for (auto* v :
           {&ls.bw, &ls.bx, &ls.bz, &ls.bxx, &ls.bxz, &ls.bzz, &ls.wk, &ls.wc, &ls.wxz, &ls.wzz})
        if (v->size() < x_m.size()) v->resize(x_m.size());
      for (int m = static_cast<int>(ls.inv_m.size()); m <= n; ++m)
        ls.inv_m.push_back(m > 0 ? 1.0 / m : 0.0);
      LeastSquaresScale(ls, n, ls, out.variance_m2[k], out.windows[k]);
    } else {
      // Robust fits and robust variances have no running-sum form: each window on its own.
      if (window_x_.capacity() < static_cast<std::size_t>(n)) {
        window_x_.reserve(n);
        window_z_.reserve(n);
        residual_.reserve(n);
      }
      DirectScale(x_m, z_m, n, detrend_, window_variance_, window_x_, window_z_, scratch_,
                  residual_, out.variance_m2[k], out.windows[k]);
    }
  }
}

void MultiscaleVarianceReference(std::span<const double> x_m, std::span<const double> z_m,
                                 std::span<const double> scales_m, Detrend detrend,
                                 MultiscaleResult& out, WindowVariance window_variance) {
  CheckLengths(x_m, z_m);
  PrepareOut(scales_m, out);
  std::vector<double> spacing, wx, wz, scratch, residual;
  out.dx_m = MedianSpacing(x_m, spacing);
  for (std::size_t k = 0; k < scales_m.size(); ++k) {
    const int n = WindowSamples(scales_m[k], out.dx_m, x_m.size());
    if (n == 0) continue;
    out.samples[k] = n;
    DirectScale(x_m, z_m, n, detrend, window_variance, wx, wz, scratch, residual,
                out.variance_m2[k], out.windows[k]);
  }
}

}  // namespace roughscan::core
