#include "core/measure/noise_floor.hpp"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/base/lanes.hpp"
#include "core/base/math.hpp"
#include "core/base/median.hpp"
#include "core/measure/multiscale_variance.hpp"

namespace roughscan::core {

namespace {
using core::kNaN;  // core/base/math.hpp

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

// Median of the values v[lo, hi) (copied into `buffer`, which holds at least hi - lo).
template <std::size_t N>
double MedianOf(const std::vector<double>& v, std::size_t lo, std::size_t hi,
                std::array<double, N>& buffer) {
  std::copy(v.begin() + lo, v.begin() + hi, buffer.begin());
  return MedianInPlace(buffer.data(), hi - lo);
}

// Marks keep[i] = 0 for the frames whose variance is an isolated outlier of the run (the
// rule of kOutlierFrameRobustSigmas) and returns how many; `y`, `residual` and `excess` are
// scratch.
int RejectOutlierFrames(const std::vector<double>& variance_m2, std::vector<char>& keep,
                        std::vector<double>& y, std::vector<double>& residual,
                        std::vector<double>& excess) {
  keep.assign(variance_m2.size(), 1);
  y.clear();
  for (double v : variance_m2)
    if (v > 0.0) y.push_back(std::log(v));
  const std::size_t n = y.size();
  if (static_cast<int>(n) < kMinFramesForRejection) return 0;
  // Per frame: the excess over the median of its neighbours on both sides pooled (for the
  // scatter) and the smaller excess over each side's own median (for the test).
  constexpr std::size_t k = kOutlierFrameNeighbours;
  std::array<double, 2 * k> buffer{};
  residual.resize(n);
  excess.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= k ? i - k : 0, hi = std::min(n, i + 1 + k);
    std::copy(y.begin() + lo, y.begin() + i, buffer.begin());
    std::copy(y.begin() + i + 1, y.begin() + hi, buffer.begin() + (i - lo));
    residual[i] = y[i] - MedianInPlace(buffer.data(), hi - lo - 1);
    excess[i] = std::numeric_limits<double>::infinity();
    constexpr std::size_t min_side = kOutlierFrameMinSide;
    if (i - lo >= min_side) excess[i] = y[i] - MedianOf(y, lo, i, buffer);
    if (hi - i - 1 >= min_side)
      excess[i] = std::min(excess[i], y[i] - MedianOf(y, i + 1, hi, buffer));
    if (std::isinf(excess[i])) excess[i] = -excess[i];  // no side to compare with: kept
  }
  // The frame-to-frame scatter: 1.4826 MAD of the residuals.
  const double centre = MedianInPlace(residual.data(), n);  // reorders residual (not needed again)
  for (double& r : residual) r = std::abs(r - centre);
  const double sigma = kMadToSigma * MedianInPlace(residual.data(), n);
  if (!(sigma > 0.0)) return 0;
  int rejected = 0;
  for (std::size_t i = 0, j = 0; i < variance_m2.size(); ++i) {
    if (!(variance_m2[i] > 0.0)) continue;
    if (excess[j++] > kOutlierFrameRobustSigmas * sigma) {
      keep[i] = 0;
      ++rejected;
    }
  }
  return rejected;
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

namespace {
// Whether a value is finite, without a branch (NaN and infinities give false).
[[gnu::always_inline]] inline bool Finite(double v) { return v - v == 0.0; }

// e[i] = the three-point residual of middle sample j0 + i, i = 0..m-1,
// (z_j - a z_{j-1} - b z_{j+1}) / sqrt(1 + a^2 + b^2), a = (x_{j+1} - x_j) / span,
// b = (x_j - x_{j-1}) / span, span = x_{j+1} - x_{j-1}; NaN where a sample is not finite or x
// is not strictly ordered through the triple (a, b > 0 fails, also for span 0). In lanes
// (the compiler does not vectorise the select of a NaN itself), the same bits as the scalar
// form: IEEE division and square root round correctly in every instruction set. Lanes
// [0, m - m % kLanes) only; TripleResidualTail does the rest.
#define ROUGHSCAN_TRIPLE_RESIDUAL_LANES(SQRT4)                                                  \
  const Lanes zero = Broadcast(0.0), one = Broadcast(1.0), nan = Broadcast(kNaN);               \
  for (std::size_t i = 0; i + kLanes <= m; i += kLanes) {                                       \
    const std::size_t j = j0 + i;                                                               \
    const Lanes x0 = LoadLanes(x + j - 1), x1 = LoadLanes(x + j), x2 = LoadLanes(x + j + 1);    \
    const Lanes z0 = LoadLanes(z + j - 1), z1 = LoadLanes(z + j), z2 = LoadLanes(z + j + 1);    \
    const Lanes span = x2 - x0;                                                                 \
    const Lanes a = (x2 - x1) / span, b = (x1 - x0) / span;                                     \
    Lanes q = one + a * a + b * b;                                                              \
    SQRT4;                                                                                      \
    const Lanes r = (z1 - a * z0 - b * z2) / q;                                                 \
    const LaneMask ok = FiniteLanes(x0) & FiniteLanes(x1) & FiniteLanes(x2) & FiniteLanes(z0) & \
                        FiniteLanes(z1) & FiniteLanes(z2) & (a > zero) & (b > zero);            \
    StoreLanes(e + i, Select(ok, r, nan));                                                      \
  }

void TripleResidualTail(const double* x, const double* z, std::size_t j0, std::size_t m,
                        double* __restrict e) {
  for (std::size_t i = m - m % kLanes; i < m; ++i) {
    const std::size_t j = j0 + i;
    const double x0 = x[j - 1], x1 = x[j], x2 = x[j + 1];
    const double z0 = z[j - 1], z1 = z[j], z2 = z[j + 1];
    const double span = x2 - x0;
    const double a = (x2 - x1) / span, b = (x1 - x0) / span;
    const double r = (z1 - a * z0 - b * z2) / std::sqrt(1.0 + a * a + b * b);
    const bool ok = Finite(x0) && Finite(x1) && Finite(x2) && Finite(z0) && Finite(z1) &&
                    Finite(z2) && a > 0.0 && b > 0.0;
    e[i] = ok ? r : kNaN;
  }
}

#if ROUGHSCAN_LANES_AVX2
// With AVX2 (chosen at run time where the processor has it): one vsqrtpd for four lanes.
__attribute__((target("avx2"))) void TripleResidualsAvx2(const double* x, const double* z,
                                                         std::size_t j0, std::size_t m,
                                                         double* __restrict e) {
  ROUGHSCAN_TRIPLE_RESIDUAL_LANES(
      q = reinterpret_cast<Lanes>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(q))))
}
#endif

// Without: each lane's square root on its own.
void TripleResidualsPlain(const double* x, const double* z, std::size_t j0, std::size_t m,
                          double* __restrict e) {
  ROUGHSCAN_TRIPLE_RESIDUAL_LANES(for (int l = 0; l < kLanes; ++l) q[l] = std::sqrt(q[l]))
}
#undef ROUGHSCAN_TRIPLE_RESIDUAL_LANES

void TripleResiduals(const double* x, const double* z, std::size_t j0, std::size_t m,
                     double* __restrict e) {
#if ROUGHSCAN_LANES_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2)
    TripleResidualsAvx2(x, z, j0, m, e);
  else
    TripleResidualsPlain(x, z, j0, m, e);
#else
  TripleResidualsPlain(x, z, j0, m, e);
#endif
  TripleResidualTail(x, z, j0, m, e);
}

// Sum of e_j^2 over the residuals of every consecutive finite triple with strictly ordered
// x (either direction), e_j as above; `residuals` (when given) receives each e_j. With `parts`
// (increasing sample bounds), each part's own sum and count over the triples wholly inside it,
// into part_sum / part_count. The residuals are computed in runs of middle samples that lie
// wholly inside one part or in none, summed in order (the sums' bits do not depend on the runs).
void SumTripleResiduals(std::span<const double> x_m, std::span<const double> z_m,
                        std::vector<double>* residuals, std::span<const std::size_t> parts,
                        double* part_sum, int* part_count, double& sum_sq, int& triples) {
  sum_sq = 0.0;
  triples = 0;
  const std::size_t n = std::min(x_m.size(), z_m.size());
  constexpr std::size_t kRun = 512;
  double e[kRun];
  std::size_t p = 0;  // the part holding the triple's first sample
  for (std::size_t j = 1; j + 1 < n;) {
    // The run from middle sample j: up to where its part membership changes. Triple j lies
    // wholly inside part p when parts[p] <= j - 1 and j + 1 < parts[p + 1].
    std::size_t stop = std::min(j + kRun, n - 1);
    int inside = -1;
    if (!parts.empty()) {
      while (p + 1 < parts.size() && parts[p + 1] <= j - 1) ++p;
      if (p + 1 < parts.size()) {
        if (j - 1 >= parts[p] && j + 1 < parts[p + 1]) {
          inside = static_cast<int>(p);
          stop = std::min(stop, parts[p + 1] - 1);  // the first triple reaching past the part
        } else {
          stop = std::min(stop, std::max(parts[p + 1] + 1, j + 1));  // the next part's first
        }
      }
    }
    const std::size_t m = stop - j;
    TripleResiduals(x_m.data(), z_m.data(), j, m, e);
    double sum = sum_sq, part = inside >= 0 ? part_sum[inside] : 0.0;
    int count = 0;
    for (std::size_t i = 0; i < m; ++i) {
      if (!(e[i] == e[i])) continue;  // NaN: no triple
      sum += e[i] * e[i];
      part += e[i] * e[i];
      ++count;
      if (residuals) residuals->push_back(e[i]);
    }
    sum_sq = sum;
    triples += count;
    if (inside >= 0) {
      part_sum[inside] = part;
      part_count[inside] += count;
    }
    j = stop;
  }
}
}  // namespace

HeightNoise EstimateHeightNoise(std::span<const double> x_m, std::span<const double> z_m,
                                std::vector<double>& scratch) {
  HeightNoise out;
  scratch.clear();
  double sum_sq = 0.0;
  SumTripleResiduals(x_m, z_m, &scratch, {}, nullptr, nullptr, sum_sq, out.triples);
  if (out.triples < 2) return out;
  out.variance_m2 = sum_sq / out.triples;
  // MAD about the median.
  const double med = MedianInPlace(scratch.data(), scratch.size());
  for (double& e : scratch) e = std::abs(e - med);
  const double mad = MedianInPlace(scratch.data(), scratch.size());
  out.mad_variance_m2 = (kMadToSigma * mad) * (kMadToSigma * mad);
  return out;
}

HeightNoise EstimateHeightNoiseByParts(std::span<const double> x_m, std::span<const double> z_m,
                                       std::span<const std::size_t> parts,
                                       std::vector<HeightNoise>& part_noise) {
  const std::size_t count = parts.size() < 2 ? 0 : parts.size() - 1;
  std::vector<double> part_sum(count, 0.0);
  part_noise.assign(count, HeightNoise{});
  std::vector<int> part_triples(count, 0);
  HeightNoise out;
  double sum_sq = 0.0;
  SumTripleResiduals(x_m, z_m, nullptr, count ? parts : std::span<const std::size_t>{},
                     part_sum.data(), part_triples.data(), sum_sq, out.triples);
  if (out.triples >= 2) out.variance_m2 = sum_sq / out.triples;
  for (std::size_t p = 0; p < count; ++p) {
    part_noise[p].triples = part_triples[p];
    if (part_triples[p] >= 2) part_noise[p].variance_m2 = part_sum[p] / part_triples[p];
  }
  return out;
}

namespace {
// d2[i] = the squared normalised chord of middle sample i + lag over x, z (NaN where the three
// samples are not finite or x is not strictly ordered through them), i = 0..m-1. In lanes, no
// branch (an AVX2 clone where the processor has it; the same bits as the scalar form, no FMA).
ROUGHSCAN_LANE_FUNCTION void ChordSquares(const double* x, const double* z, std::size_t lag,
                                          std::size_t m, double* __restrict d2) {
  const Lanes zero = Broadcast(0.0), one = Broadcast(1.0), nan = Broadcast(kNaN);
  std::size_t i = 0;
  for (; i + kLanes <= m; i += kLanes) {
    const Lanes x0 = LoadLanes(x + i), x1 = LoadLanes(x + i + lag), x2 = LoadLanes(x + i + 2 * lag);
    const Lanes z0 = LoadLanes(z + i), z1 = LoadLanes(z + i + lag), z2 = LoadLanes(z + i + 2 * lag);
    const Lanes inv_span = one / (x2 - x0);
    const Lanes a = (x2 - x1) * inv_span, b = (x1 - x0) * inv_span;
    const Lanes d = z1 - a * z0 - b * z2;
    const Lanes v = d * d / (one + a * a + b * b);
    StoreLanes(d2 + i, Select((a > zero) & (b > zero), v, nan));  // false for a NaN a or b
  }
  for (; i < m; ++i) {
    const double x0 = x[i], x1 = x[i + lag], x2 = x[i + 2 * lag];
    const double z0 = z[i], z1 = z[i + lag], z2 = z[i + 2 * lag];
    const double inv_span = 1.0 / (x2 - x0);
    const double a = (x2 - x1) * inv_span, b = (x1 - x0) * inv_span;
    const double d = z1 - a * z0 - b * z2;
    const double v = d * d / (1.0 + a * a + b * b);
    d2[i] = (a > 0.0 && b > 0.0) ? v : kNaN;
  }
}
}  // namespace

void AddChordResiduals(std::span<const double> x_m, std::span<const double> z_m, ChordSums& sums) {
  const std::size_t n = std::min(x_m.size(), z_m.size());
  constexpr std::size_t kBlock = 512;
  double d2[kBlock];
  for (int lag = 1; lag <= kChordLags; ++lag) {
    const std::size_t l = static_cast<std::size_t>(lag);
    if (n < 2 * l + 1) break;
    double sum = 0.0, count = 0.0;
    // One chord per middle sample j: d = (z_j - a z_{j-L} - b z_{j+L}) / sqrt(1 + a^2 + b^2),
    // counted when the three samples are finite and x strictly ordered through them. Per
    // block of middle samples the squares go to a buffer (NaN: not counted) in a loop without
    // branches, which the compiler vectorises; then they are summed.
    for (std::size_t j0 = l; j0 + l < n; j0 += kBlock) {
      const std::size_t m = std::min(kBlock, n - l - j0);
      const double* xm = x_m.data() + j0 - l;
      const double* zm = z_m.data() + j0 - l;
      ChordSquares(xm, zm, l, m, d2);
      for (std::size_t i = 0; i < m; ++i) {
        const bool ok = Finite(d2[i]);
        sum += ok ? d2[i] : 0.0;
        count += ok ? 1.0 : 0.0;
      }
    }
    sums.sum_sq_m2[lag - 1] += sum;
    sums.count[lag - 1] += count;
  }
}

namespace {
// The model's row for lag L: coefficients of (c_0, c_1, c_2, c_3, A) in Q(L).
std::array<double, kNoiseCorrelationLags + 2> ModelRow(int lag) {
  std::array<double, kNoiseCorrelationLags + 2> row{};
  row[0] = 1.0;
  if (lag <= kNoiseCorrelationLags) row[lag] += -4.0 / 3.0;
  if (2 * lag <= kNoiseCorrelationLags) row[2 * lag] += 1.0 / 3.0;
  row[kNoiseCorrelationLags + 1] = static_cast<double>(lag) * lag * lag;
  return row;
}

// Solves the symmetric positive definite system m u = r in place (Gaussian elimination with
// partial pivoting; m is 5 x 5). False when singular.
template <std::size_t N>
bool SolveInPlace(std::array<std::array<double, N>, N>& m, std::array<double, N>& r) {
  for (std::size_t c = 0; c < N; ++c) {
    std::size_t p = c;
    for (std::size_t i = c + 1; i < N; ++i)
      if (std::abs(m[i][c]) > std::abs(m[p][c])) p = i;
    if (m[p][c] == 0.0) return false;
    std::swap(m[p], m[c]);
    std::swap(r[p], r[c]);
    for (std::size_t i = c + 1; i < N; ++i) {
      const double f = m[i][c] / m[c][c];
      for (std::size_t k = c; k < N; ++k) m[i][k] -= f * m[c][k];
      r[i] -= f * r[c];
    }
  }
  for (std::size_t c = N; c-- > 0;) {
    for (std::size_t k = c + 1; k < N; ++k) r[c] -= m[c][k] * r[k];
    r[c] /= m[c][c];
  }
  return true;
}
}  // namespace

bool PoolFrameChords(const ChordSums& frame, ChordSums& pool) {
  bool tested = true;
  for (int l = 0; l < kChordLags; ++l) tested = tested && pool.count[l] >= kMinChordsForOutlierTest;
  if (tested)
    for (int l = 0; l < kChordLags; ++l)
      if (frame.count[l] > 0 && frame.sum_sq_m2[l] / frame.count[l] >
                                    kChordOutlierFactor * pool.sum_sq_m2[l] / pool.count[l])
        return false;
  for (int l = 0; l < kChordLags; ++l) {
    pool.sum_sq_m2[l] += frame.sum_sq_m2[l];
    pool.count[l] += frame.count[l];
  }
  return true;
}

FloorModel FitFloorModel(const ChordSums& sums) {
  FloorModel model;
  for (int l = 0; l < kChordLags; ++l)
    if (!(sums.count[l] >= kMinChordsPerLag)) return model;
  // Q(L) in units of Q(1).
  std::array<double, kChordLags> q{};
  const double q1 = sums.sum_sq_m2[0] / sums.count[0];
  if (!(q1 > 0.0) || !std::isfinite(q1)) return model;
  for (int l = 0; l < kChordLags; ++l) q[l] = sums.sum_sq_m2[l] / sums.count[l] / q1;
  // Normal equations of the least-squares fit over L = 1..kFitLags.
  constexpr std::size_t kUnknowns = kNoiseCorrelationLags + 2;
  std::array<std::array<double, kUnknowns>, kUnknowns> normal{};
  std::array<double, kUnknowns> rhs{};
  for (int lag = 1; lag <= kFitLags; ++lag) {
    const auto row = ModelRow(lag);
    for (std::size_t i = 0; i < kUnknowns; ++i) {
      rhs[i] += row[i] * q[lag - 1];
      for (std::size_t k = 0; k < kUnknowns; ++k) normal[i][k] += row[i] * row[k];
    }
  }
  if (!SolveInPlace(normal, rhs) || !(rhs[0] > 0.0)) return model;
  for (int k = 0; k <= kNoiseCorrelationLags; ++k) model.covariance[k] = rhs[k];
  model.curvature = rhs[kUnknowns - 1];
  // The check at the last lag, which the fit did not see.
  const auto row = ModelRow(kChordLags);
  double predicted = 0.0;
  for (std::size_t i = 0; i < kUnknowns; ++i) predicted += row[i] * rhs[i];
  model.misfit = (q[kChordLags - 1] - predicted) / q[kChordLags - 1];
  const double w = (kCheckNoWeight - std::abs(model.misfit)) / (kCheckNoWeight - kCheckFullWeight);
  model.weight = std::isfinite(w) ? std::clamp(w, 0.0, 1.0) : 0.0;
  return model;
}

double FloorModel::FloorFactor(int samples) const {
  if (samples < 3) return kNaN;
  const double n = samples;
  const double white = (n - 2.0) / n;
  if (weight <= 0.0) return white;
  // tau_k(n) = -2 ((n - k) / n + S_k / S_xx) on a uniform grid, u_i = i - (n - 1) / 2.
  const double centre = 0.5 * (n - 1.0);
  const double sxx = n * (n * n - 1.0) / 12.0;
  double correlated = covariance[0] * (n - 2.0);
  for (int k = 1; k <= kNoiseCorrelationLags && k < samples; ++k) {
    double s_k = 0.0;
    for (int i = 0; i + k < samples; ++i) s_k += (i - centre) * (i + k - centre);
    correlated += covariance[k] * -2.0 * ((n - k) / n + s_k / sxx);
  }
  const double fitted = std::max(0.0, correlated / n);
  return weight * fitted + (1.0 - weight) * white;
}

double NoiseFloorVariance(double noise_variance_m2, int samples, const FloorModel& model) {
  if (samples < 3 || !std::isfinite(noise_variance_m2)) return kNaN;
  // Without the fit, exactly the white-noise term (the same rounding).
  if (model.weight <= 0.0) return NoiseFloorVariance(noise_variance_m2, samples);
  return noise_variance_m2 * model.FloorFactor(samples);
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
  std::vector<double> v, f, c, y, residual, excess;
  std::vector<char> keep;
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
    }
    r.frames = static_cast<int>(v.size());
    if (v.empty()) continue;
    // The corrected value's frames: all but the gross outliers, in order.
    r.rejected_frames = RejectOutlierFrames(v, keep, y, residual, excess);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (keep[i]) {
        c.push_back(v[i] - f[i]);
        f[kept++] = f[i];
      }
    f.resize(kept);
    // Uncorrected (the paper's, all frames) and corrected variances with their intervals.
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

namespace {
// Smallest and largest |x[i+1] - x[i]| over the consecutive finite pairs of [lo, hi), the
// range the median spacing of that stretch lies in (false when there is no pair). In lanes (min
// and max are exact, so the order does not matter).
ROUGHSCAN_LANE_FUNCTION bool SpacingRange(std::span<const double> x, std::size_t lo, std::size_t hi,
                                          double& min_dx, double& max_dx) {
  min_dx = std::numeric_limits<double>::infinity();
  max_dx = 0.0;
  bool any = false;
  std::size_t i = lo + 1;
  if (hi >= lo + 1 + kLanes) {
    Lanes lanes_min = Broadcast(min_dx), lanes_max = Broadcast(0.0);
    LaneMask lanes_any = LaneMask{} + 0;
    const LaneMask magnitude = LaneMask{} + 0x7fffffffffffffffL;
    for (; i + kLanes <= hi; i += kLanes) {
      const Lanes a = LoadLanes(x.data() + i - 1), b = LoadLanes(x.data() + i);
      const LaneMask ok = FiniteLanes(a) & FiniteLanes(b);
      const Lanes d = reinterpret_cast<Lanes>(reinterpret_cast<LaneMask>(b - a) & magnitude);
      lanes_min = Select(ok & (d < lanes_min), d, lanes_min);
      lanes_max = Select(ok & (d > lanes_max), d, lanes_max);
      lanes_any |= ok;
    }
    for (int l = 0; l < kLanes; ++l) {
      min_dx = std::min(min_dx, lanes_min[l]);
      max_dx = std::max(max_dx, lanes_max[l]);
      any = any || lanes_any[l] != 0;
    }
  }
  for (; i < hi; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(x[i - 1])) continue;
    const double d = std::abs(x[i] - x[i - 1]);
    min_dx = std::min(min_dx, d);
    max_dx = std::max(max_dx, d);
    any = true;
  }
  return any;
}

// Mean, interval and upper-bound rule of one scale of a profile: the whole profile's
// variance v and floor f with the blocks' batch-means half widths (on the variance).
void FillProfileScale(double v, double f, const std::vector<double>& block_v,
                      const std::vector<double>& block_c, ScaleRoughness& r) {
  const double c = v - f;
  const MeanInterval mv = BatchMeans(block_v), mc = BatchMeans(block_c);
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
}  // namespace

ProfileSummary SummariseProfile(MultiscaleVariance& kernel, std::span<const double> x_m,
                                std::span<const double> z_m) {
  ProfileSummary out;
  const std::size_t n = std::min(x_m.size(), z_m.size());
  x_m = x_m.first(n);
  z_m = z_m.first(n);
  // One pass over the whole profile also sums each block's windows and noise residuals.
  std::vector<std::size_t> bounds(kProfileBlocks + 1);
  for (int b = 0; b <= kProfileBlocks; ++b) bounds[b] = n * b / kProfileBlocks;
  kernel.Compute(x_m, z_m, out.multiscale, bounds);
  std::vector<HeightNoise> block_noise;
  out.noise = EstimateHeightNoiseByParts(x_m, z_m, bounds, block_noise);
  // The floor model from the chords of at most kModelSegments stretches of kModelSegment
  // samples spread evenly over the profile (all of it when shorter): 2^17 chords per lag pin
  // Q(L) to about 0.4 %, and a 1e6-sample profile need not spend 8 passes on it.
  constexpr std::size_t kModelSegments = 16, kModelSegment = 8192;
  ChordSums chords;
  if (n <= kModelSegments * kModelSegment) {
    AddChordResiduals(x_m, z_m, chords);
  } else {
    for (std::size_t k = 0; k < kModelSegments; ++k) {
      const std::size_t lo = (n - kModelSegment) * k / (kModelSegments - 1);
      AddChordResiduals(x_m.subspan(lo, kModelSegment), z_m.subspan(lo, kModelSegment), chords);
    }
  }
  out.floor_model = FitFloorModel(chords);
  const MultiscaleResult& whole = out.multiscale;
  const std::size_t scales = whole.scales_m.size();

  // Each block like a frame: its corrected and uncorrected variances per scale, as the block
  // computed alone gives them. Its window length comes from its own median spacing (which
  // its spacing range often pins without the median); where that is the whole profile's n,
  // the block's windows are the whole pass's sums, otherwise the block is computed alone.
  std::vector<std::vector<double>> block_v(scales), block_c(scales);
  out.block_variance_m2.assign(kProfileBlocks, std::vector<double>(scales, kNaN));
  std::vector<double> spacing;
  MultiscaleResult alone;
  for (int b = 0; b < kProfileBlocks; ++b) {
    const std::size_t lo = bounds[b], hi = bounds[b + 1];
    const auto bx = x_m.subspan(lo, hi - lo), bz = z_m.subspan(lo, hi - lo);
    double min_dx = 0.0, max_dx = 0.0, median_dx = kNaN;
    const bool spaced = SpacingRange(x_m, lo, hi, min_dx, max_dx);
    bool computed_alone = false;
    for (std::size_t s = 0; s < scales; ++s) {
      // The block's n: pinned by its spacing range, else from its median spacing.
      const double w = whole.scales_m[s];
      int samples = 0;
      if (spaced && std::round(w / min_dx) == std::round(w / max_dx)) {
        samples = WindowSamples(w, min_dx, hi - lo);
      } else if (spaced) {
        if (std::isnan(median_dx)) median_dx = MedianSpacing(bx, spacing);
        samples = WindowSamples(w, median_dx, hi - lo);
      }
      double v = kNaN;
      if (samples > 0 && samples == whole.samples[s]) {
        const std::size_t cell = s * kProfileBlocks + b;
        if (whole.part_windows[cell] > 0) v = whole.part_sum_m2[cell] / whole.part_windows[cell];
      } else if (samples > 0) {
        if (!computed_alone) kernel.Compute(bx, bz, alone);
        computed_alone = true;
        v = alone.variance_m2[s];
      }
      // Only scales at most half a block: a block must hold many windows.
      if (samples == 0 || 2 * static_cast<std::size_t>(samples) > hi - lo || !std::isfinite(v))
        continue;
      const double f = NoiseFloorVariance(block_noise[b].variance_m2, samples, out.floor_model);
      block_v[s].push_back(v);
      block_c[s].push_back(v - (std::isfinite(f) ? f : 0.0));
      out.block_variance_m2[b][s] = v;
    }
  }
  // The whole profile's values with the blocks' half widths.
  out.scales.resize(scales);
  for (std::size_t s = 0; s < scales; ++s) {
    ScaleRoughness& r = out.scales[s];
    r = ScaleRoughness{};
    r.scale_m = whole.scales_m[s];
    r.frames = whole.windows[s];
    const double v = whole.variance_m2[s];
    if (!std::isfinite(v)) continue;
    double f = NoiseFloorVariance(out.noise.variance_m2, whole.samples[s], out.floor_model);
    if (!std::isfinite(f)) f = 0.0;
    FillProfileScale(v, f, block_v[s], block_c[s], r);
  }
  return out;
}

}  // namespace roughscan::core
