#include "core/measure/multiscale_variance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/base/lanes.hpp"
#include "core/base/math.hpp"
#include "core/base/median.hpp"
#include "core/measure/large_buffer.hpp"

namespace roughscan::core {

// Working arrays of the least-squares kernel (owned by MultiscaleVariance, reused).
struct LsScratch {
  // One block's prefix sums, relative to the block's reference line: entry j sums samples
  // block .. block + j - 1 of w (1 valid, 0 missing), x', z', x'^2, x'z', z'^2.
  std::vector<double> pw, px, pz, pxx, pxz, pzz;
  std::vector<double> v, keep;      // one block's window variances (0 if skipped) and 1/0 kept
  std::vector<double> total, kept;  // per scale over the blocks so far
};

// Working storage of the window-by-window definition (robust detrenders, the reference).
struct WindowBuffers {
  std::vector<double> wx, wz;   // one window's valid samples
  std::vector<double> scratch;  // the robust line fits' storage
  std::vector<double> residual;
};

namespace {

using core::kNaN;  // core/base/math.hpp

bool Valid(double x, double z) { return std::isfinite(x) && std::isfinite(z); }

// A window is kept when at least 80 % of its n samples are valid (and a line fits).
bool EnoughValid(int m, int n) { return m >= 3 && 5 * m >= 4 * n; }

void PrepareOut(std::span<const double> scales_m, std::span<const std::size_t> parts,
                MultiscaleResult& out) {
  out.scales_m.assign(scales_m.begin(), scales_m.end());
  out.variance_m2.assign(scales_m.size(), kNaN);
  out.windows.assign(scales_m.size(), 0);
  out.samples.assign(scales_m.size(), 0);
  const std::size_t cells = parts.empty() ? 0 : scales_m.size() * (parts.size() - 1);
  out.part_sum_m2.assign(cells, 0.0);
  out.part_windows.assign(cells, 0);
}

// Least squares over every scale at once, O(N) per scale with prefix sums. Window starts are
// taken in blocks of B (at least kMinBlockStarts, 16 n of the smallest window and 2 n of the
// widest, a multiple of kLanes); per block the B + n_max - 1 samples it uses are re-expressed
// relative to the least-squares line of its first B samples (x' = x - x0, z' = z - z0 - b0 x'),
// and the prefix sums P of w, x', z', x'^2, x'z', z'^2 over them are built once for all
// scales. A window of n samples at start i then has its sums in O(1), S = P[i + n] - P[i], and
// with
//   Dxx = m Sxx - Sx^2,  Dxz = m Sxz - Sx Sz,  Dzz = m Szz - Sz^2   (m = Sw)
// its least-squares residual variance is
//   v = RSS / m = (Dzz Dxx - Dxz^2) / (Dxx m^2).
// Subtracting a fixed line leaves every window's residuals unchanged but removes the local
// trend from the sums, and the prefix sums restart every block, so the cancellation stays
// small (a straight line gives 0 to rounding). Missing samples enter with weight 0
// (x' = z' = 0), so the window loop has no branches on validity and vectorises; a block
// without missing samples skips w (m = n).
// B trades the n_max - 1 samples each block sums again against the cancellation in Dxx and
// Dxz, which grows as the square of a window's offset in its block (x' reaches B dx): on the
// 1e6-sample random walk of bench/analyze_vs_numpy.py at n = 10, against the definition
// window by window, B = 512 gives 5e-13 relative, 2048 gives 3.5e-11 (and 512 recomputes
// 1.35x the samples at the default scales, 256 1.7x).
constexpr int kMinBlockStarts = 512;

// The least-squares line z = z0 + b0 (x - x0) of the valid samples [block, ref_end), from sums
// relative to the first valid sample, kept in kLanes lanes (the line only conditions the sums: any
// line gives the same variances up to rounding).
ROUGHSCAN_LANE_FUNCTION void ReferenceLine(const double* x, const double* z, int block, int ref_end,
                                           double& x0, double& z0, double& b0) {
  x0 = z0 = b0 = 0.0;
  int first = block;
  while (first < ref_end && !Valid(x[first], z[first])) ++first;
  if (first == ref_end) return;
  const Lanes xf = Broadcast(x[first]), zf = Broadcast(z[first]), zero = Broadcast(0.0),
              one = Broadcast(1.0);
  Lanes m = zero, sx = zero, sz = zero, sxx = zero, sxz = zero;
  const int count = ref_end - first;
  const Lanes limit = Broadcast(count);
  for (int k = 0; k < count; k += kLanes) {
    // A last partial group is copied, its missing lanes NaN (not valid).
    Lanes xv, zv;
    if (k + kLanes <= count) {
      xv = LoadLanes(x + first + k);
      zv = LoadLanes(z + first + k);
    } else {
      xv = zv = Broadcast(kNaN);
      for (int l = 0; k + l < count; ++l) {
        xv[l] = x[first + k + l];
        zv[l] = z[first + k + l];
      }
    }
    const LaneMask ok = FiniteLanes(xv) & FiniteLanes(zv) & (LaneIndex() + k < limit);
    const Lanes dx = Select(ok, xv - xf, zero), dz = Select(ok, zv - zf, zero);
    m += Select(ok, one, zero);
    sx += dx;
    sz += dz;
    sxx += dx * dx;
    sxz += dx * dz;
  }
  const double mm = SumLanes(m), mx = SumLanes(sx) / mm, mz = SumLanes(sz) / mm;
  const double cxx = SumLanes(sxx) - mm * mx * mx, cxz = SumLanes(sxz) - mm * mx * mz;
  x0 = x[first] + mx;
  z0 = z[first] + mz;
  if (cxx > 0) b0 = cxz / cxx;
}

// Prefix sums of the samples [block, end) relative to the reference line of the valid samples
// [block, ref_end); returns whether every sample of [block, end) is valid. (Summing the two
// halves side by side, for twice the independent addition chains, spilled the twelve running
// sums to the stack: no faster.)
bool BuildPrefixSums(std::span<const double> x, std::span<const double> z, int block, int ref_end,
                     int end, LsScratch& work) {
  double x0 = 0, z0 = 0, b0 = 0;
  ReferenceLine(x.data(), z.data(), block, ref_end, x0, z0, b0);
  double w = 0, sx = 0, sz = 0, sxx = 0, sxz = 0, szz = 0;
  double* pw = work.pw.data();
  double* px = work.px.data();
  double* pz = work.pz.data();
  double* pxx = work.pxx.data();
  double* pxz = work.pxz.data();
  double* pzz = work.pzz.data();
  pw[0] = px[0] = pz[0] = pxx[0] = pxz[0] = pzz[0] = 0;
  for (int i = block; i < end; ++i) {
    const bool ok = Valid(x[i], z[i]);
    const double xr = ok ? x[i] - x0 : 0.0;
    const double zr = ok ? z[i] - z0 - b0 * xr : 0.0;
    const int j = i - block + 1;
    pw[j] = w += ok ? 1.0 : 0.0;
    px[j] = sx += xr;
    pz[j] = sz += zr;
    pxx[j] = sxx += xr * xr;
    pxz[j] = sxz += xr * zr;
    pzz[j] = szz += zr * zr;
  }
  return w == end - block;
}

// The window variances of n samples at block starts k = 0 .. starts-1, kLanes at a time: v[k]
// (0 where the window is skipped) and keep[k] (1 kept, 0 not) for the part sums, and their sums
// into the lanes sum_v, sum_keep. Kept or not is arithmetic, not a branch; a skipped window
// divides by 1. The arrays hold starts + n + kLanes entries (a last group's extra lanes read
// stale entries and are masked off). With `all_valid`, m = n without reading w: the same bits.
template <bool kAllValid>
[[gnu::always_inline]] inline void WindowLanes(const LsScratch& work, int n, int starts,
                                               double* __restrict v, double* __restrict keep,
                                               Lanes& sum_v, Lanes& sum_keep) {
  const double* pw = work.pw.data();
  const double* px = work.px.data();
  const double* pz = work.pz.data();
  const double* pxx = work.pxx.data();
  const double* pxz = work.pxz.data();
  const double* pzz = work.pzz.data();
  const Lanes min_m = Broadcast(std::max(3, (4 * n + 4) / 5));  // EnoughValid: m >= 3, 5 m >= 4 n
  const Lanes zero = Broadcast(0.0), one = Broadcast(1.0), limit = Broadcast(starts);
  const Lanes all = Broadcast(n);
  for (int k = 0; k < starts; k += kLanes) {
    const Lanes m = kAllValid ? all : LoadLanes(pw + k + n) - LoadLanes(pw + k);
    const Lanes sx = LoadLanes(px + k + n) - LoadLanes(px + k);
    const Lanes sz = LoadLanes(pz + k + n) - LoadLanes(pz + k);
    const Lanes dxx = m * (LoadLanes(pxx + k + n) - LoadLanes(pxx + k)) - sx * sx;
    const Lanes dxz = m * (LoadLanes(pxz + k + n) - LoadLanes(pxz + k)) - sx * sz;
    const Lanes dzz = m * (LoadLanes(pzz + k + n) - LoadLanes(pzz + k)) - sz * sz;
    LaneMask ok = (m >= min_m) & (dxx > zero);
    if (k + kLanes > starts) ok &= LaneIndex() + k < limit;
    const Lanes num = dzz * dxx - dxz * dxz;
    const Lanes den = Select(ok, dxx * m * m, one);
    const Lanes vk = Select(ok, Select(num > zero, num, zero) / den, zero);
    const Lanes kk = Select(ok, one, zero);
    StoreLanes(v + k, vk);
    StoreLanes(keep + k, kk);
    sum_v += vk;
    sum_keep += kk;
  }
}

// WindowLanes, returning the sums of v and keep over the starts (SumLanes of the lanes).
ROUGHSCAN_LANE_FUNCTION void WindowVariances(const LsScratch& work, int n, int starts,
                                             bool all_valid, double* __restrict v,
                                             double* __restrict keep, double& sum_v,
                                             double& sum_keep) {
  Lanes lanes_v = Broadcast(0.0), lanes_keep = Broadcast(0.0);
  if (all_valid)
    WindowLanes<true>(work, n, starts, v, keep, lanes_v, lanes_keep);
  else
    WindowLanes<false>(work, n, starts, v, keep, lanes_v, lanes_keep);
  sum_v = SumLanes(lanes_v);
  sum_keep = SumLanes(lanes_keep);
}

// Sum of a[lo .. hi) in a fixed order (four running lanes, then combined).
double SumRange(const double* a, int lo, int hi) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int k = lo;
  for (; k + 3 < hi; k += 4) {
    s0 += a[k];
    s1 += a[k + 1];
    s2 += a[k + 2];
    s3 += a[k + 3];
  }
  for (; k < hi; ++k) s0 += a[k];
  return (s0 + s1) + (s2 + s3);
}

// Every scale's mean window variance (out.samples holds each n, 0 to skip), and with
// `parts` the sums over the windows wholly inside each part.
void LeastSquaresScales(std::span<const double> x, std::span<const double> z,
                        std::span<const std::size_t> parts, LsScratch& work,
                        MultiscaleResult& out) {
  const int size = static_cast<int>(x.size());
  const std::size_t scales = out.samples.size();
  int n_min = size + 1, n_max = 0;
  for (int n : out.samples)
    if (n > 0) {
      n_min = std::min(n_min, n);
      n_max = std::max(n_max, n);
    }
  if (n_max == 0) return;
  int block_starts = std::max({kMinBlockStarts, 16 * n_min, 2 * n_max});
  block_starts = (block_starts + kLanes - 1) / kLanes * kLanes;
  const std::size_t room = static_cast<std::size_t>(block_starts + n_max + kLanes);
  for (auto* p : {&work.pw, &work.px, &work.pz, &work.pxx, &work.pxz, &work.pzz})
    if (p->size() < room) p->resize(room, 0.0);
  if (work.v.size() < static_cast<std::size_t>(block_starts)) {
    work.v.resize(block_starts);
    work.keep.resize(block_starts);
  }
  work.total.assign(scales, 0.0);
  work.kept.assign(scales, 0.0);
  const std::size_t part_count = parts.empty() ? 0 : parts.size() - 1;
  for (int block = 0; block + n_min <= size; block += block_starts) {
    const int ref_end = std::min(block + block_starts, size);
    const bool all_valid = BuildPrefixSums(x, z, block, ref_end,
                                           std::min(block + block_starts + n_max - 1, size), work);
    for (std::size_t s = 0; s < scales; ++s) {
      const int n = out.samples[s];
      const int starts = std::min(block_starts, size - n - block + 1);
      if (n == 0 || starts <= 0) continue;
      double sum_v = 0, sum_keep = 0;
      WindowVariances(work, n, starts, all_valid, work.v.data(), work.keep.data(), sum_v, sum_keep);
      work.total[s] += sum_v;
      work.kept[s] += sum_keep;
      // The windows of this block wholly inside part p: starts parts[p] .. parts[p+1] - n (all
      // of the block's, the common case: its sums; else summed again over the range).
      for (std::size_t p = 0; p < part_count; ++p) {
        const int lo = std::max(static_cast<int>(parts[p]) - block, 0);
        const int hi = std::min(static_cast<int>(parts[p + 1]) - n + 1 - block, starts);
        if (lo >= hi) continue;
        const bool whole_block = lo == 0 && hi == starts;
        out.part_sum_m2[s * part_count + p] +=
            whole_block ? sum_v : SumRange(work.v.data(), lo, hi);
        out.part_windows[s * part_count + p] +=
            static_cast<int>(whole_block ? sum_keep : SumRange(work.keep.data(), lo, hi));
      }
    }
  }
  for (std::size_t s = 0; s < scales; ++s) {
    if (out.samples[s] == 0) continue;
    out.windows[s] = static_cast<int>(work.kept[s]);
    out.variance_m2[s] = out.windows[s] > 0 ? work.total[s] / work.kept[s] : kNaN;
  }
}

// One window by the definition: fit with the chosen detrender over the valid samples,
// v = mean squared residual over them (or the squared MAD scale of the residuals, with
// WindowVariance::kMad). `buf.wx`, `buf.wz` receive the window's valid samples,
// `buf.residual` its residuals (kMad only).
double OneWindowVariance(std::span<const double> x, std::span<const double> z, int start, int n,
                         Detrend detrend, WindowVariance kind, WindowBuffers& buf) {
  std::vector<double>& wx = buf.wx;
  std::vector<double>& wz = buf.wz;
  std::vector<double>& scratch = buf.scratch;
  std::vector<double>& residual = buf.residual;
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

// Every window start of one scale by the definition (O(N·n)); with `parts`, also the sums
// over the windows wholly inside each part (into part_sum, part_windows).
void DirectScale(std::span<const double> x, std::span<const double> z, int n, Detrend detrend,
                 WindowVariance kind, std::span<const std::size_t> parts, WindowBuffers& buf,
                 double& mean_v, int& kept, double* part_sum, int* part_windows) {
  double total = 0;
  kept = 0;
  const int size = static_cast<int>(x.size());
  std::size_t p = 0;  // the part holding the window start
  for (int start = 0; start + n <= size; ++start) {
    const double v = OneWindowVariance(x, z, start, n, detrend, kind, buf);
    if (!std::isfinite(v)) continue;
    total += v;
    ++kept;
    if (parts.empty()) continue;
    while (p + 1 < parts.size() && parts[p + 1] <= static_cast<std::size_t>(start)) ++p;
    if (p + 1 < parts.size() && static_cast<std::size_t>(start + n) <= parts[p + 1] &&
        static_cast<std::size_t>(start) >= parts[p]) {
      part_sum[p] += v;
      ++part_windows[p];
    }
  }
  mean_v = kept > 0 ? total / kept : kNaN;
}

void CheckLengths(std::span<const double> x_m, std::span<const double> z_m) {
  if (x_m.size() != z_m.size())
    throw std::invalid_argument("multiscale variance: x has " + std::to_string(x_m.size()) +
                                " samples but z has " + std::to_string(z_m.size()));
}

// Part bounds must be non-decreasing sample indices within the profile (a part may be
// empty).
void CheckParts(std::span<const std::size_t> parts, std::size_t size) {
  if (parts.size() == 1)
    throw std::invalid_argument("multiscale variance: parts need at least 2 bounds, got 1");
  for (std::size_t p = 0; p < parts.size(); ++p)
    if (parts[p] > size || (p > 0 && parts[p] < parts[p - 1]))
      throw std::invalid_argument("multiscale variance: part bounds must not decrease within the " +
                                  std::to_string(size) + " samples, got " +
                                  std::to_string(parts[p]) + " at " + std::to_string(p));
}

}  // namespace

namespace {
// How the finite spacings d_i = |x[i] - x[i-1]| rank against a value c: how many lie below
// and at c (of `total`), the largest below and the smallest above. One pass in lanes (counts
// and extremes are exact, so the order does not matter).
struct SpacingRanks {
  double total = 0, below = 0, at = 0;
  double max_below = -std::numeric_limits<double>::infinity();
  double min_above = std::numeric_limits<double>::infinity();
};

ROUGHSCAN_LANE_FUNCTION void RankSpacings(const double* x, std::size_t size, double c,
                                          SpacingRanks& r) {
  r = SpacingRanks{};
  std::size_t i = 1;
  if (size >= 1 + kLanes) {
    const Lanes zero = Broadcast(0.0), one = Broadcast(1.0), cv = Broadcast(c);
    const LaneMask magnitude = LaneMask{} + 0x7fffffffffffffffL;
    Lanes total = zero, below = zero, at = zero, max_below = Broadcast(r.max_below),
          min_above = Broadcast(r.min_above);
    for (; i + kLanes <= size; i += kLanes) {
      const Lanes a = LoadLanes(x + i - 1), b = LoadLanes(x + i);
      const LaneMask ok = FiniteLanes(a) & FiniteLanes(b);
      const Lanes d = reinterpret_cast<Lanes>(reinterpret_cast<LaneMask>(b - a) & magnitude);
      const LaneMask lt = ok & (d < cv), gt = ok & (d > cv);
      total += Select(ok, one, zero);
      below += Select(lt, one, zero);
      at += Select(ok & (d == cv), one, zero);
      max_below = Select(lt & (d > max_below), d, max_below);
      min_above = Select(gt & (d < min_above), d, min_above);
    }
    r.total = SumLanes(total);
    r.below = SumLanes(below);
    r.at = SumLanes(at);
    for (int l = 0; l < kLanes; ++l) {
      r.max_below = std::max(r.max_below, max_below[l]);
      r.min_above = std::min(r.min_above, min_above[l]);
    }
  }
  for (; i < size; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(x[i - 1])) continue;
    const double d = std::abs(x[i] - x[i - 1]);
    r.total += 1;
    if (d < c) {
      r.below += 1;
      r.max_below = std::max(r.max_below, d);
    } else if (d == c) {
      r.at += 1;
    } else {
      r.min_above = std::min(r.min_above, d);
    }
  }
}

// The median spacing without sorting, where the spacings take few distinct values (a regular
// grid: the same step up to rounding): a candidate c, the median of 1024 spacings spread over
// the profile, is ranked against all spacings; the spacing of sorted rank h is c when h falls
// among those equal to c, the largest below c or the smallest above c next to them. Else c
// moves one distinct value towards the median, a few times. The value is then exactly
// MedianInPlace's (the same elements, the same mean of the two middle ones). False when it
// does not settle (spacings that vary: the caller sorts).
bool MedianSpacingByRank(std::span<const double> x, std::vector<double>& sample, double& median) {
  constexpr std::size_t kSample = 1024, kMinSize = 8 * kSample;
  constexpr int kMoves = 4;
  if (x.size() < kMinSize) return false;
  sample.clear();
  const std::size_t stride = (x.size() - 1) / kSample;
  for (std::size_t i = 1; i < x.size(); i += stride)
    if (std::isfinite(x[i]) && std::isfinite(x[i - 1])) sample.push_back(std::abs(x[i] - x[i - 1]));
  if (sample.size() < kSample / 2) return false;
  double c = UpperMedianInPlace(sample.data(), sample.size());
  for (int move = 0; move <= kMoves; ++move) {
    SpacingRanks r;
    RankSpacings(x.data(), x.size(), c, r);
    if (r.total < 2) return false;
    // The spacing of sorted rank k (0-based), when the counts tell it.
    const auto at_rank = [&](double k, double& v) {
      if (k >= r.below && k < r.below + r.at)
        v = c;
      else if (k + 1 == r.below)
        v = r.max_below;
      else if (k == r.below + r.at)
        v = r.min_above;
      else
        return false;
      return true;
    };
    const double h = std::floor(r.total / 2);
    double upper = 0, lower = 0;
    const bool odd = std::fmod(r.total, 2.0) == 1.0;
    if (at_rank(h, upper) && (odd || at_rank(h - 1, lower))) {
      median = odd ? upper : 0.5 * (upper + lower);
      return true;
    }
    c = h < r.below ? r.max_below : r.min_above;
    if (!std::isfinite(c)) return false;
  }
  return false;
}
}  // namespace

double MedianSpacing(std::span<const double> x, std::vector<double>& spacing) {
  double median = kNaN;
  if (MedianSpacingByRank(x, spacing, median)) return median;
  spacing.clear();
  ReserveLarge(spacing, x.size());
  for (std::size_t i = 1; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(x[i - 1]))
      spacing.push_back(std::abs(x[i] - x[i - 1]));
  if (spacing.empty()) return kNaN;
  return MedianInPlace(spacing.data(), spacing.size());
}

int WindowSamples(double scale_m, double dx_m, std::size_t size) {
  if (!(dx_m > 0) || !std::isfinite(dx_m)) return 0;
  const double n = std::round(scale_m / dx_m);
  if (!(n >= 3) || n > static_cast<double>(size)) return 0;
  return static_cast<int>(n);
}

MultiscaleVariance::~MultiscaleVariance() = default;
MultiscaleVariance::MultiscaleVariance(MultiscaleVariance&&) noexcept = default;
MultiscaleVariance& MultiscaleVariance::operator=(MultiscaleVariance&&) noexcept = default;

MultiscaleVariance::MultiscaleVariance(std::vector<double> scales_m, Detrend detrend,
                                       WindowVariance window_variance)
    : scales_m_(std::move(scales_m)),
      detrend_(detrend),
      window_variance_(window_variance),
      ls_(std::make_unique<LsScratch>()),
      buffers_(std::make_unique<WindowBuffers>()) {
  for (double w : scales_m_)
    if (!(w > 0) || !std::isfinite(w))
      throw std::invalid_argument("multiscale variance: scale must be > 0 m, got " +
                                  std::to_string(w));
}

void MultiscaleVariance::Compute(std::span<const double> x_m, std::span<const double> z_m,
                                 MultiscaleResult& out, std::span<const std::size_t> parts) {
  CheckLengths(x_m, z_m);
  CheckParts(parts, x_m.size());
  PrepareOut(scales_m_, parts, out);
  out.dx_m = MedianSpacing(x_m, spacing_);
  for (std::size_t k = 0; k < scales_m_.size(); ++k)
    out.samples[k] = WindowSamples(scales_m_[k], out.dx_m, x_m.size());
  // The prefix-sum kernel: least squares lines and mean-square variances only.
  if (detrend_ == Detrend::kLeastSquares && window_variance_ == WindowVariance::kMeanSquare) {
    LeastSquaresScales(x_m, z_m, parts, *ls_, out);
    return;
  }
  // Robust fits and robust variances have no running-sum form: each window on its own.
  const std::size_t part_count =
      out.part_windows.size() / std::max<std::size_t>(1, scales_m_.size());
  for (std::size_t k = 0; k < scales_m_.size(); ++k) {
    const int n = out.samples[k];
    if (n == 0) continue;
    if (buffers_->wx.capacity() < static_cast<std::size_t>(n)) {
      buffers_->wx.reserve(n);
      buffers_->wz.reserve(n);
      buffers_->residual.reserve(n);
    }
    DirectScale(x_m, z_m, n, detrend_, window_variance_, parts, *buffers_, out.variance_m2[k],
                out.windows[k], out.part_sum_m2.data() + k * part_count,
                out.part_windows.data() + k * part_count);
  }
}

void MultiscaleVarianceReference(std::span<const double> x_m, std::span<const double> z_m,
                                 std::span<const double> scales_m, Detrend detrend,
                                 MultiscaleResult& out, WindowVariance window_variance) {
  CheckLengths(x_m, z_m);
  PrepareOut(scales_m, {}, out);
  std::vector<double> spacing;
  WindowBuffers buf;
  out.dx_m = MedianSpacing(x_m, spacing);
  for (std::size_t k = 0; k < scales_m.size(); ++k) {
    const int n = WindowSamples(scales_m[k], out.dx_m, x_m.size());
    if (n == 0) continue;
    out.samples[k] = n;
    DirectScale(x_m, z_m, n, detrend, window_variance, {}, buf, out.variance_m2[k], out.windows[k],
                nullptr, nullptr);
  }
}

}  // namespace roughscan::core
