#include "core/measure/stripe_extractor.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <opencv2/core/hal/intrin.hpp>

#include "core/base/math.hpp"

namespace roughscan::core {

namespace {

using core::kNaN;  // core/base/math.hpp

double ParabolaOffset(double m, double c, double p) {
  const double denom = m - 2 * c + p;
  if (!(denom < 0)) return 0.0;  // not a strict maximum (flat top): stay on the pixel
  return std::clamp(0.5 * (m - p) / denom, -0.5, 0.5);
}

double GaussianOffset(double m, double c, double p) {
  if (!(m > 0 && p > 0 && c > 0)) return ParabolaOffset(m, c, p);
  return ParabolaOffset(std::log(m), std::log(c), std::log(p));
}

// Contiguous run of pixels >= fraction * peak around the peak: [a, b].
template <class T>
void PeakRun(const T* row, int n, int peak, float fraction, int& a, int& b) {
  const float level = fraction * static_cast<float>(row[peak]);
  a = peak;
  b = peak;
  while (a > 0 && row[a - 1] >= level) --a;
  while (b + 1 < n && row[b + 1] >= level) ++b;
}

// Centre of gravity over a window symmetric about the peak, +-1.5 half-maximum run
// widths (about 3.5 sigma for a Gaussian, so the cut tails are negligible).
template <class T>
double CentroidOffset(const T* row, int n, int peak, int half_max_width) {
  const int k = std::max(2, (3 * half_max_width + 1) / 2);
  const int a = std::max(0, peak - k), b = std::min(n - 1, peak + k);
  double s = 0, sw = 0;
  for (int i = a; i <= b; ++i) {
    s += static_cast<double>(row[i]) * (i - peak);
    sw += row[i];
  }
  return sw > 0 ? s / sw : 0.0;
}

}  // namespace

namespace {

// Largest value in row[a, b) (0 when empty).
template <class T>
T RangeMax(const T* row, int a, int b) {
  T m = 0;
  for (int c = a; c < b; ++c) m = std::max(m, row[c]);
  return m;
}

// Column of the first maximum of row[0, n), n >= 1.
template <class T>
int ArgMax(const T* row, int n) {
  int peak = 0;
  T best = row[0];
  for (int c = 1; c < n; ++c)
    if (row[c] > best) {
      best = row[c];
      peak = c;
    }
  return peak;
}

#if CV_SIMD128
// The 16-bit forms eight columns at a time (the frame difference's output type).
template <>
std::uint16_t RangeMax(const std::uint16_t* row, int a, int b) {
  std::uint16_t m = 0;
  int c = a;
  if (b - a >= 8) {
    cv::v_uint16x8 v = cv::v_load(row + c);
    for (c += 8; c + 8 <= b; c += 8) v = cv::v_max(v, cv::v_load(row + c));
    m = cv::v_reduce_max(v);
  }
  for (; c < b; ++c) m = std::max(m, row[c]);
  return m;
}

template <>
int ArgMax(const std::uint16_t* row, int n) {
  // The maximum, then the first column holding it.
  const std::uint16_t best = RangeMax(row, 0, n);
  int c = 0;
  const cv::v_uint16x8 target = cv::v_setall_u16(best);
  for (; c + 8 <= n; c += 8) {
    const int mask = cv::v_signmask(cv::v_load(row + c) == target);
    if (mask) return c + std::countr_zero(static_cast<unsigned>(mask));
  }
  while (row[c] != best) ++c;
  return c;
}
#endif

// ---- Centre from the flanks (kFlanks) ---------------------------------------------------------
constexpr int kCoarseBoxPx = 5;  // coarse search and edge smoothing: 5 px (a speckle grain or two)

// Exact running sums: integers for the 16-bit difference (one-cycle adds), double for
// float rows (exact for the integer-valued rows of tests, so both give the same bits).
template <class T>
using SumOf = std::conditional_t<std::is_integral_v<T>, std::int64_t, double>;

// Start of the `box`-wide run of row[0, n) with the largest sum (first on ties), and the sum.
template <class T>
int BestBox(const T* row, int n, int box, double& best) {
  SumOf<T> s = 0;
  for (int i = 0; i < box; ++i) s += row[i];
  SumOf<T> top = s;
  int start = 0;
  for (int i = box; i < n; ++i) {
    s += static_cast<SumOf<T>>(row[i]) - static_cast<SumOf<T>>(row[i - box]);
    if (s > top) {
      top = s;
      start = i - box + 1;
    }
  }
  best = static_cast<double>(top);
  return start;
}

// Largest sum of a `box`-wide run whose centre (start + box / 2) lies outside [lo, hi]
// (0 when none): one running sum, the maximum taken on either side of the band.
template <class T>
double RivalBox(const T* row, int n, int box, int lo, int hi) {
  SumOf<T> s = 0, best = 0;
  for (int i = 0; i < box; ++i) s += row[i];
  // The run [i - box + 1, i] has its centre at i - box + 1 + box / 2.
  const int shift = box / 2 - box + 1;
  int i = box - 1;
  const auto advance = [&] {
    ++i;
    s += static_cast<SumOf<T>>(row[i]) - static_cast<SumOf<T>>(row[i - box]);
  };
  if (i + shift < lo) best = std::max(best, s);
  while (i + 1 < n && i + 1 + shift < lo) {
    advance();
    best = std::max(best, s);
  }
  while (i + 1 < n && i + 1 + shift <= hi) advance();
  if (i + shift > hi) best = std::max(best, s);
  while (i + 1 < n) {
    advance();
    best = std::max(best, s);
  }
  return static_cast<double>(best);
}

// Mean of row[i-Half .. i+Half] (clipped to the row): the profile whose edges are located.
template <int Half, class T>
double BoxMean(const T* row, int n, int i) {
  const int a = std::max(0, i - Half), b = std::min(n - 1, i + Half);
  double s = 0;
  for (int k = a; k <= b; ++k) s += static_cast<double>(row[k]);
  return s / (b - a + 1);
}
template <class T>
double Mean5(const T* row, int n, int i) {
  return BoxMean<2>(row, n, i);
}

// The sub-pixel ends [left, right] of the run around p where the (2 Half + 1)-px mean profile
// m stays >= level, each crossing interpolated linearly between the last pixel inside and
// the first outside. Flanks and cog use the 5-px mean.
template <int Half = 2, class T>
void RunEnds(const T* row, int n, int p, double level, double& left, double& right) {
  int a = p, b = p;
  while (a > 0 && BoxMean<Half>(row, n, a - 1) >= level) --a;
  while (b + 1 < n && BoxMean<Half>(row, n, b + 1) >= level) ++b;
  const auto beyond = [&](int inside, int outside) {
    if (outside < 0 || outside >= n) return 0.0;
    const double vi = BoxMean<Half>(row, n, inside), vo = BoxMean<Half>(row, n, outside);
    return vi > vo ? std::clamp((vi - level) / (vi - vo), 0.0, 1.0) : 0.0;
  };
  left = a - beyond(a, a - 1);
  right = b + beyond(b, b + 1);
}

// ---- What flanks, cog, steger and apex share: the coarse line, its width, the confidence --
// The line on one row, coarsely: p the centre of the brightest 5-px run (not the brightest
// pixel: speckle), top the maximum of the 5-px mean profile m over p +- 2 (the line's top, or
// plateau). False for a row without signal.
struct CoarseLine {
  int p = 0;
  double top = 0;
};
template <class T>
bool FindCoarseLine(const T* row, int n, CoarseLine& line) {
  const int box = std::min(kCoarseBoxPx, n);
  double box_sum = 0;
  line.p = BestBox(row, n, box, box_sum) + box / 2;
  if (!(box_sum > 0)) return false;
  line.top = 0;
  for (int i = std::max(0, line.p - 2); i <= std::min(n - 1, line.p + 2); ++i)
    line.top = std::max(line.top, Mean5(row, n, i));
  return true;
}

// Full width at half the top of m around p (at least 1 px).
template <class T>
double HalfTopWidth(const T* row, int n, const CoarseLine& line) {
  double left = 0, right = 0;
  RunEnds(row, n, line.p, 0.5 * line.top, left, right);
  return std::max(1.0, right - left);
}

// Confidence at the line's own scale: 1 - R / S, with S the sum over the line's width w at
// the centre col and R the largest sum of another run as wide whose centre is more than
// max(guard_px, 2 w) away: exposure, per-pixel speckle and noise do not change its meaning.
template <class T>
float LineScaleConfidence(const T* row, int n, int guard_px, double col, double w) {
  const int wb = std::clamp(static_cast<int>(std::lround(w)), 1, n);
  const int centre = static_cast<int>(std::lround(col));
  const int guard = std::max(guard_px, static_cast<int>(std::ceil(2 * w)));
  double own = 0;
  for (int i = centre - wb / 2; i < centre - wb / 2 + wb; ++i)
    own += static_cast<double>(row[std::clamp(i, 0, n - 1)]);
  const double rival = RivalBox(row, n, wb, centre - guard, centre + guard);
  return own > 0 ? static_cast<float>(std::clamp(1.0 - rival / own, 0.0, 1.0)) : 0.0f;
}

// The centre of a wide, real-camera line on one row from its flanks (kFlanks):
//   coarse   p and the top P (FindCoarseLine);
//   flanks   the sub-pixel crossings x_l(f), x_r(f) of f P by m, for f = 0.25, 0.35, 0.45;
//   centre   the mean of the midpoints (x_l(f) + x_r(f)) / 2; width x_r - x_l at f = 0.5.
// Why the flanks and not the intensities: where the line saturates, on - off is 255 - off,
// so the laser-off texture is printed, inverted, on the flat top (a chessboard square there
// moves a centre of gravity or a smoothed maximum by pixels), and speckle modulates the
// whole line. The lower flanks are steep and unsaturated, a fixed fraction of the line's
// own top, so the window follows the line's width and exposure; the midpoint is the centre
// of any symmetric profile, clipped or not, and three levels average the speckle on the
// flanks. Levels above half are left out: a darker square under a saturated top is ~0.6 P.
// Confidence: LineScaleConfidence. Returns false for a row without signal.
template <class T>
bool FlanksCentre(const T* row, int n, int guard_px, double& col, float& conf, float& width) {
  CoarseLine line;
  if (!FindCoarseLine(row, n, line)) return false;
  // Midpoints of the flanks at three levels; the width at half the top.
  constexpr double kLevels[] = {0.25, 0.35, 0.45};
  double sum = 0, left = 0, right = 0;
  for (double f : kLevels) {
    RunEnds(row, n, line.p, f * line.top, left, right);
    sum += 0.5 * (left + right);
  }
  col = sum / std::size(kLevels);
  const double w = HalfTopWidth(row, n, line);
  width = static_cast<float>(w);
  conf = LineScaleConfidence(row, n, guard_px, col, w);
  return true;
}

// ---- Centre of gravity over the line's own span (kCog) ------------------------------------
// Levels, as fractions of the line's top P, of the band whose centre of gravity is taken.
constexpr double kCogLow = 0.2, kCogHigh = 0.5;

// The centre of gravity of the intensity band [lo, hi] = [0.2 P, 0.5 P] of the line,
// in a window that follows the line's own measured width:
//   span     [x_l, x_r], the run of the 5-px mean m around p that stays >= lo (threshold and
//            span); window = span + max(2, span / 4) px on either side (raw pixels above lo
//            may reach past the crossings of the smoothed profile);
//   weights  v_i = clamp(I_i - lo, 0, hi - lo): the threshold subtracted (the blooming halo,
//            tails and difference residue below lo carry no weight), the top clipped;
//   centre   sum i v_i / sum v_i.
// The band's centre of gravity is the width-weighted mean of the midpoints of every level
// between lo and hi, so it is flanks taken over all levels and all raw pixels instead of
// three crossings of a smoothed profile: exact for any symmetric profile, clipped or not,
// and the inverted laser-off texture on a saturated top (>= 0.6 P) is cut off by hi.
template <class T>
bool CogCentre(const T* row, int n, int guard_px, double& col, float& conf, float& width) {
  CoarseLine line;
  if (!FindCoarseLine(row, n, line)) return false;
  const double lo = kCogLow * line.top, hi = kCogHigh * line.top;
  double left = 0, right = 0;
  RunEnds(row, n, line.p, lo, left, right);
  const double margin = std::max(2.0, 0.25 * (right - left));
  const int a = std::max(0, static_cast<int>(std::floor(left - margin)));
  const int b = std::min(n - 1, static_cast<int>(std::ceil(right + margin)));
  double s = 0, sw = 0;
  for (int i = a; i <= b; ++i) {
    const double v = std::clamp(static_cast<double>(row[i]) - lo, 0.0, hi - lo);
    s += v * (i - line.p);
    sw += v;
  }
  col = line.p + (sw > 0 ? s / sw : 0.0);
  const double w = HalfTopWidth(row, n, line);
  width = static_cast<float>(w);
  conf = LineScaleConfidence(row, n, guard_px, col, w);
  return true;
}

// ---- The apex of the sheet's image (kApex) ------------------------------------------------
// A laser sheet of thickness t lights a band of the surface along travel, not a line. Let xi
// be the distance from the sheet's centre plane along travel and g(xi) the sheet's profile
// (symmetric, any shape). Where the surface within the band is u(xi) = u0 + J xi + (c / 2)
// xi^2 on the image row (u the column, J and c from the slope and curvature of the relief
// along travel), a pixel's value is the sheet's irradiance where its ray meets the surface,
// g(xi(u)) times a shading that is locally constant. The level set at a fraction f of the
// line's top is then xi = +-xi_f, so its midpoint and half-width on the row are
//   m_f = u0 + c xi_f^2 / 2,   h_f = J xi_f + O(c^2),   so   m_f = u0 + (c / (2 J^2)) h_f^2:
// the midpoints lie on a straight line in h^2 whose value at h = 0 is u0, the column where
// the sheet's centre plane meets the surface, for any peak and any c. A centre of gravity
// is u0 + (3 / 2) c sigma^2 instead (sigma the sheet's std along travel): it reads the
// relief's curvature within the band as height, a smoothing of the relief along travel.
// The estimator: levels f = 0.2, 0.3, .. 0.9 of the top P of the 3-px mean profile (a
// speckle grain or so; the 5-px mean would blur the skew the fit reads), their sub-pixel
// crossings (RunEnds), the least-squares line m = u0 + s h^2, centre u0. Two cases have no
// apex to read and take the mean midpoint of the 20-50 % levels instead (cog's band, whose
// upper cut keeps out the inverted laser-off texture on a clipped top):
//   flat top   the half-maximum run wider than kApexFlatTop of the 20 % run (a Gaussian line
//              has 0.66, one clipped at 1 / 1.5 of its peak 0.74, a top hat ~0.9);
//   off line   the midpoints' RMS distance to the fitted line above kApexMaxResidualPx
//              (a clipped top's texture step or a second line moves the upper levels' runs).
// Confidence: LineScaleConfidence; width: the half-top width.
constexpr int kApexLevels = 8;
constexpr double kApexLowLevel = 0.2, kApexLevelStep = 0.1;
constexpr double kApexFlatTop = 0.72;
constexpr double kApexMaxResidualPx = 0.15;

template <class T>
bool ApexCentre(const T* row, int n, int guard_px, double& col, float& conf, float& width) {
  CoarseLine line;
  if (!FindCoarseLine(row, n, line)) return false;
  double top = 0;
  for (int i = std::max(0, line.p - 2); i <= std::min(n - 1, line.p + 2); ++i)
    top = std::max(top, BoxMean<1>(row, n, i));
  // Midpoints m_k and squared half-widths q_k of the level sets; the sums of the fit.
  std::array<double, kApexLevels> m{}, q{};
  double sq = 0, sm = 0, sqq = 0, sqm = 0, low_sum = 0;
  int low = 0;
  for (int k = 0; k < kApexLevels; ++k) {
    const double f = kApexLowLevel + kApexLevelStep * k;
    double left = 0, right = 0;
    RunEnds<1>(row, n, line.p, f * top, left, right);
    m[k] = 0.5 * (left + right);
    q[k] = 0.25 * (right - left) * (right - left);
    sq += q[k], sm += m[k], sqq += q[k] * q[k], sqm += q[k] * m[k];
    if (f <= 0.5 + 1e-9) low_sum += m[k], ++low;
  }
  // The straight line m = u0 + s q and the midpoints' RMS distance to it.
  const double den = kApexLevels * sqq - sq * sq;
  const double s = den > 1e-9 ? (kApexLevels * sqm - sq * sm) / den : 0.0;
  const double u0 = (sm - s * sq) / kApexLevels;
  double res = 0;
  for (int k = 0; k < kApexLevels; ++k) res += (m[k] - u0 - s * q[k]) * (m[k] - u0 - s * q[k]);
  res = std::sqrt(res / kApexLevels);
  // q[0] is the 20 % level's, q[3] the 50 % level's: widths compared as sqrt(q).
  const bool flat_top = q[3] > kApexFlatTop * kApexFlatTop * q[0];
  col = (flat_top || res > kApexMaxResidualPx) ? low_sum / low : u0;
  const double w = HalfTopWidth(row, n, line);
  width = static_cast<float>(w);
  conf = LineScaleConfidence(row, n, guard_px, col, w);
  return true;
}

// ---- Steger's curvilinear line centre (kSteger) ------------------------------------------
// Sampled Gaussian of standard deviation sigma and its first and second derivatives on
// k = -K..K, K = ceil(3 sigma), as correlation weights: with f = g0 * I,
//   f'(x) = sum_k I(x + k) g1(k),  g1(k) =  k / sigma^2 G(k),
//   f''(x) = sum_k I(x + k) g2(k), g2(k) = (k^2 / sigma^4 - 1 / sigma^2) G(k),
// renormalised on the grid so that sum g0 = 1, sum k g1 = 1, sum g2 = 0 and sum k^2 g2 = 2
// (exact on constant, linear and quadratic images). K is capped at kMaxKernelHalf (sigma
// <= 10.7 px, lines up to 37 px wide); fixed storage, so extraction allocates nothing.
constexpr int kMaxKernelHalf = 32;
struct GaussianKernels {
  int half = 0;
  std::array<double, 2 * kMaxKernelHalf + 1> g0{}, g1{}, g2{};
  void Make(double sigma) {
    half = std::min(kMaxKernelHalf, static_cast<int>(std::ceil(3 * sigma)));
    const int len = 2 * half + 1;
    double s0 = 0, s1 = 0, s2 = 0, s2k = 0;
    for (int k = -half; k <= half; ++k) {
      const double g = std::exp(-0.5 * k * k / (sigma * sigma));
      g0[k + half] = g;
      g1[k + half] = k * g;
      g2[k + half] = (k * k / (sigma * sigma) - 1.0) * g;
      s0 += g;
      s1 += k * k * g;
      s2 += g2[k + half];
    }
    for (int k = -half; k <= half; ++k) {
      g0[k + half] /= s0;
      g1[k + half] /= s1;
      g2[k + half] -= s2 / len;
      s2k += k * k * g2[k + half];
    }
    for (int i = 0; i < len; ++i) g2[i] *= 2.0 / s2k;
  }
};

// The smoothed image's derivatives at (column c, row r) of `diff`, rows and columns clamped at
// the borders: separable, rows first (g0, g1, g2 along x), then down the 2K + 1 rows.
struct Derivatives {
  double rx = 0, ry = 0, rxx = 0, rxy = 0, ryy = 0;
};
template <class T>
Derivatives DerivativesAt(const cv::Mat& diff, int r, int c, const GaussianKernels& g) {
  Derivatives d;
  const int n = diff.cols, h = g.half;
  for (int j = -h; j <= h; ++j) {
    const T* row = diff.ptr<T>(std::clamp(r + j, 0, diff.rows - 1));
    double x0 = 0, x1 = 0, x2 = 0;
    for (int k = -h; k <= h; ++k) {
      const double v = static_cast<double>(row[std::clamp(c + k, 0, n - 1)]);
      x0 += g.g0[k + h] * v;
      x1 += g.g1[k + h] * v;
      x2 += g.g2[k + h] * v;
    }
    d.rx += g.g0[j + h] * x1;
    d.rxx += g.g0[j + h] * x2;
    d.ry += g.g1[j + h] * x0;
    d.rxy += g.g1[j + h] * x1;
    d.ryy += g.g2[j + h] * x0;
  }
  return d;
}

// Steger (1998) on row r: at pixel (c, r) the Hessian of the smoothed image has the line's
// normal n = (nx, ny) as the eigenvector of its most negative eigenvalue lambda (a bright
// line); the second-order Taylor expansion along n puts the centre at (c, r) + t n with
//   t = -(rx nx + ry ny) / lambda,   lambda = rxx nx^2 + 2 rxy nx ny + ryy ny^2,
// accepted where |t nx| <= 0.5 and |t ny| <= 0.5 (the centre lies in this pixel). The row's
// column is where the line's tangent through that point crosses row r: c + t / nx. The pixel
// starts at the coarse centre and moves to round(c + t nx) until accepted (at most 4 steps).
// sigma = max(1, w / (2 sqrt 3)) from the measured half-top width w: Steger's condition for a
// bar-shaped (flat-topped, saturated) line of width w to give one maximum at its centre.
template <class T>
bool StegerCentre(const cv::Mat& diff, int r, int guard_px, GaussianKernels& kernels, double& col,
                  float& conf, float& width) {
  const T* row = diff.ptr<T>(r);
  const int n = diff.cols;
  CoarseLine line;
  if (!FindCoarseLine(row, n, line)) return false;
  const double w = HalfTopWidth(row, n, line);
  width = static_cast<float>(w);
  const double sigma = std::max(1.0, w / (2.0 * std::sqrt(3.0)));
  kernels.Make(sigma);
  int c = line.p;
  for (int step = 0; step < 5; ++step) {
    const Derivatives d = DerivativesAt<T>(diff, r, c, kernels);
    // The most negative eigenvalue of [[rxx, rxy], [rxy, ryy]] and its eigenvector.
    const double mean = 0.5 * (d.rxx + d.ryy);
    const double root = std::hypot(0.5 * (d.rxx - d.ryy), d.rxy);
    const double lambda = mean - root;
    if (!(lambda < 0) || std::abs(mean + root) > std::abs(lambda)) break;  // not a bright line
    double nx = d.rxy, ny = lambda - d.rxx;
    if (std::abs(d.rxx - lambda) < std::abs(d.ryy - lambda)) {
      nx = lambda - d.ryy;
      ny = d.rxy;
    }
    const double norm = std::hypot(nx, ny);
    if (!(norm > 0)) {
      nx = 1;
      ny = 0;
    } else {
      nx /= norm;
      ny /= norm;
    }
    if (nx < 0) {
      nx = -nx;
      ny = -ny;
    }
    if (nx < 0.2) break;  // the line runs along the row: no crossing to report
    const double t = -(d.rx * nx + d.ry * ny) / lambda;
    if (std::abs(t * nx) <= 0.5 && std::abs(t * ny) <= 0.5) {
      col = c + t / nx;
      conf = LineScaleConfidence(row, n, guard_px, col, w);
      return true;
    }
    const int next = std::clamp(static_cast<int>(std::lround(c + t * nx)), 0, n - 1);
    if (next == c) break;
    c = next;
  }
  col = kNaN;
  conf = 0.0f;
  return true;
}

// The rows of one difference image of element type T (16-bit fixed point or float).
template <class T>
void ExtractRows(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& o,
                 std::span<double> col_px, std::span<float> confidence, std::span<float> width_px) {
  const int n = diff.cols;
  GaussianKernels kernels;  // kSteger's, remade per row from the line's width
  for (int r = 0; r < diff.rows; ++r) {
    const T* row = diff.ptr<T>(r);
    if (o.extraction == Extraction::kFlanks || o.extraction == Extraction::kCog ||
        o.extraction == Extraction::kSteger || o.extraction == Extraction::kApex) {
      double col = kNaN;
      float conf = 0.0f, width = 0.0f;
      bool found = false;
      if (o.extraction == Extraction::kFlanks)
        found = FlanksCentre(row, n, o.guard_px, col, conf, width);
      else if (o.extraction == Extraction::kCog)
        found = CogCentre(row, n, o.guard_px, col, conf, width);
      else if (o.extraction == Extraction::kApex)
        found = ApexCentre(row, n, o.guard_px, col, conf, width);
      else
        found = StegerCentre<T>(diff, r, o.guard_px, kernels, col, conf, width);
      if (found) col += col_offset;
      confidence[r] = conf;
      if (!width_px.empty()) width_px[r] = width;
      col_px[r] = (o.reject_weak_rows && conf < o.weak_row_confidence) ? kNaN : col;
      continue;
    }
    // The maximum (first one on ties).
    const int peak = ArgMax(row, n);
    const T best = row[peak];
    if (!(best > 0)) {
      col_px[r] = kNaN;
      confidence[r] = 0.0f;
      if (!width_px.empty()) width_px[r] = 0.0f;
      continue;
    }
    // Confidence: the strongest competitor outside the guard band, which is at least
    // guard_px and at least twice the peak's half-maximum width (wide stripes).
    int ha = 0, hb = 0;
    PeakRun(row, n, peak, 0.5f, ha, hb);
    const int guard = std::max(o.guard_px, 2 * (hb - ha + 1));
    const T rival = std::max(RangeMax(row, 0, std::max(0, peak - guard)),
                             RangeMax(row, std::min(n, peak + guard + 1), n));
    const float conf =
        std::clamp(1.0f - static_cast<float>(rival) / static_cast<float>(best), 0.0f, 1.0f);
    double offset = 0.0;
    const bool inner = peak > 0 && peak + 1 < n;
    switch (o.extraction) {
      case Extraction::kMax:
        break;
      case Extraction::kParabola:
        if (inner) offset = ParabolaOffset(row[peak - 1], row[peak], row[peak + 1]);
        break;
      case Extraction::kGaussian:
        if (inner) offset = GaussianOffset(row[peak - 1], row[peak], row[peak + 1]);
        break;
      case Extraction::kCentroid:
        offset = CentroidOffset(row, n, peak, hb - ha + 1);
        break;
      case Extraction::kFlanks:  // handled above
      case Extraction::kCog:
      case Extraction::kSteger:
      case Extraction::kApex:
        break;
    }
    confidence[r] = conf;
    if (!width_px.empty()) width_px[r] = static_cast<float>(hb - ha + 1);
    col_px[r] =
        (o.reject_weak_rows && conf < o.weak_row_confidence) ? kNaN : col_offset + peak + offset;
  }
}

}  // namespace

void ExtractStripe(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& options,
                   std::span<double> col_px, std::span<float> confidence) {
  ExtractStripe(diff, col_offset, options, col_px, confidence, {});
}

void ExtractStripe(const cv::Mat& diff, int col_offset, const StripeExtractorOptions& options,
                   std::span<double> col_px, std::span<float> confidence,
                   std::span<float> width_px) {
  if (diff.type() == CV_16UC1) {
    ExtractRows<std::uint16_t>(diff, col_offset, options, col_px, confidence, width_px);
  } else if (diff.type() == CV_32FC1) {
    ExtractRows<float>(diff, col_offset, options, col_px, confidence, width_px);
  } else {
    throw std::invalid_argument("stripe extractor: difference image must be CV_16UC1 or CV_32FC1");
  }
}

}  // namespace roughscan::core
