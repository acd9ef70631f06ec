#include "core/classify/change_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace roughscan::core {

namespace {

using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;

// Least-squares fit of the running-averaged piecewise-constant model for change points
// `cuts` (first index of each segment after the first) over the measured samples `a`
// (prefix sums `s1` of a, total sum of squares `aa`). Writes the levels b and returns the
// residual, which at the optimum of the normal equations (F'F) b = F'a is a'a - b'F'a.
// A row whose window lies inside one segment j has f = e_j and only adds to (j, j) and
// rhs_j, so those rows are summed from the prefix sums; only the K - 1 rows after each
// cut are evaluated one by one: O(E K) per placement.
double FitLevels(const std::vector<double>& a, const std::vector<double>& s1, double aa,
                 const std::vector<int>& cuts, int k, SmallVector& levels) {
  const int n = static_cast<int>(a.size());
  const int segments = static_cast<int>(cuts.size()) + 1;
  SmallMatrix normal = SmallMatrix::Zero(segments, segments);
  SmallVector rhs = SmallVector::Zero(segments);
  SmallVector f(segments);
  // Segment j covers [begin_j, end_j).
  const auto begin = [&](int j) { return j == 0 ? 0 : cuts[j - 1]; };
  const auto end = [&](int j) { return j == segments - 1 ? n : cuts[j]; };
  for (int j = 0; j < segments; ++j) {
    // Rows [partial_end, end_j) have their whole window in segment j.
    const int partial_end = j == 0 ? 0 : std::min(begin(j) + k - 1, end(j));
    const int full = end(j) - partial_end;
    normal(j, j) += full;
    rhs[j] += s1[end(j)] - s1[partial_end];
    for (int i = begin(j); i < partial_end; ++i) {
      // Window of the trailing average at i: [i - k_i + 1, i].
      const int k_i = std::min(k, i + 1);
      const int lo = i - k_i + 1, hi = i + 1;
      for (int m = 0; m < segments; ++m) {
        const int overlap = std::max(0, std::min(hi, end(m)) - std::max(lo, begin(m)));
        f[m] = static_cast<double>(overlap) / k_i;
      }
      normal.noalias() += f * f.transpose();
      rhs.noalias() += f * a[i];
    }
  }
  levels = normal.ldlt().solve(rhs);
  return std::max(0.0, aa - levels.dot(rhs));
}

}  // namespace

ChangePointResult LocateChangePoints(std::span<const double> distance_m,
                                     std::span<const double> values,
                                     const ChangePointOptions& options) {
  if (distance_m.size() != values.size())
    throw std::invalid_argument("LocateChangePoints: " + std::to_string(distance_m.size()) +
                                " distances for " + std::to_string(values.size()) + " values");
  if (options.edges < 1 || options.edges > 2)
    throw std::invalid_argument("LocateChangePoints: edges must be 1 or 2, got " +
                                std::to_string(options.edges));
  if (options.running_average_frames < 1 || options.min_segment_frames < 1)
    throw std::invalid_argument(
        "LocateChangePoints: running_average_frames and min_segment_frames must be >= 1");
  if (options.log_values && options.running_average_frames != 1)
    throw std::invalid_argument(
        "LocateChangePoints: log_values needs running_average_frames = 1 (the average of logs "
        "is not the log of an average)");

  // The measured samples, in order.
  std::vector<double> a, d;
  std::vector<int> index;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i]) && std::isfinite(distance_m[i]) &&
        (!options.log_values || values[i] > 0)) {
      a.push_back(options.log_values ? std::log(values[i]) : values[i]);
      d.push_back(distance_m[i]);
      index.push_back(static_cast<int>(i));
    }
  ChangePointResult out;
  const int n = static_cast<int>(a.size());
  const int m = options.min_segment_frames;
  if (n < (options.edges + 1) * m) return out;

  // Exhaustive search over the placements of the change points.
  const int k = options.running_average_frames;
  double aa = 0.0;
  for (double v : a) aa += v * v;
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> best_cuts, cuts(options.edges);
  SmallVector levels, best_levels;
  // K = 1: the levels are segment means, the residual sum_j (S2_j - S1_j^2 / n_j) from
  // prefix sums, O(1) per placement.
  std::vector<double> s1(n + 1, 0.0), s2(n + 1, 0.0);
  for (int i = 0; i < n; ++i) {
    s1[i + 1] = s1[i] + a[i];
    s2[i + 1] = s2[i] + a[i] * a[i];
  }
  const auto segment_residual = [&](int lo, int hi) {
    const double sum = s1[hi] - s1[lo];
    return (s2[hi] - s2[lo]) - sum * sum / (hi - lo);
  };
  const auto consider = [&] {
    if (k == 1) {
      double r = 0.0;
      int lo = 0;
      for (int c : cuts) {
        r += segment_residual(lo, c);
        lo = c;
      }
      r += segment_residual(lo, n);
      if (r < best) {
        best = r;
        best_cuts = cuts;
      }
      return;
    }
    const double r = FitLevels(a, s1, aa, cuts, k, levels);
    if (r < best) {
      best = r;
      best_cuts = cuts;
      best_levels = levels;
    }
  };
  for (int c0 = m; c0 <= n - m * options.edges; ++c0) {
    cuts[0] = c0;
    if (options.edges == 1) {
      consider();
      continue;
    }
    for (int c1 = c0 + m; c1 <= n - m; ++c1) {
      cuts[1] = c1;
      consider();
    }
  }

  if (k == 1) {
    // Segment means of the winning placement.
    best_levels.resize(options.edges + 1);
    int lo = 0;
    for (int j = 0; j <= options.edges; ++j) {
      const int hi = j < options.edges ? best_cuts[j] : n;
      best_levels[j] = (s1[hi] - s1[lo]) / (hi - lo);
      lo = hi;
    }
  }
  out.found = true;
  out.residual = std::max(0.0, best);
  for (int c : best_cuts) {
    out.edge_m.push_back(0.5 * (d[c - 1] + d[c]));
    out.edge_index.push_back(index[c]);
  }
  out.level.assign(best_levels.data(), best_levels.data() + best_levels.size());
  return out;
}

std::vector<double> LabelEdges(std::span<const double> distance_m, std::span<const int> label) {
  if (distance_m.size() != label.size())
    throw std::invalid_argument("LabelEdges: " + std::to_string(distance_m.size()) +
                                " distances for " + std::to_string(label.size()) + " labels");
  std::vector<double> edges;
  int previous = -1;
  double previous_d = 0.0;
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] < 0 || !std::isfinite(distance_m[i])) continue;
    if (previous >= 0 && label[i] != previous) edges.push_back(0.5 * (previous_d + distance_m[i]));
    previous = label[i];
    previous_d = distance_m[i];
  }
  return edges;
}

}  // namespace roughscan::core
