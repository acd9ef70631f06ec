// Straight-line fits z = a + b x used to detrend each window of the multiscale variance
// (docs/design.md §5): least squares (the paper, §3.2) and the robust fits the paper names as
// future work (§5): Huber and Tukey-bisquare IRLS with a MAD scale, and Theil–Sen.
//
//   least squares  minimise sum r_i^2,              r_i = z_i - a - b x_i
//   Huber          minimise sum rho_k(r_i / s),     rho_k(u) = u^2/2 (|u| <= k), k|u| - k^2/2
//                  k = 1.345 (95 % efficiency at the normal); weights w = min(1, k s / |r|)
//   Tukey          rho_c(u) = c^2/6 (1 - (1 - (u/c)^2)^3) for |u| <= c, c^2/6 beyond;
//                  c = 4.685; weights w = (1 - (r / (c s))^2)^2, 0 beyond c s
//   MAD scale      s = median(|r_i - median(r)|) / 0.6745, re-estimated every iteration
//   Theil–Sen      b = median over pairs i<j with x_i != x_j of (z_j - z_i) / (x_j - x_i),
//                  a = median(z_i - b x_i)
// Huber starts from least squares; Tukey (not convex) starts from the converged Huber fit.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "core/base/choice.hpp"

namespace roughscan::core {

// processing.detrend: the trend removed in each window.
enum class Detrend { kLeastSquares, kHuber, kTukey, kTheilSen };
inline constexpr ChoiceTable<Detrend, 4> kDetrendNames{{{Detrend::kLeastSquares, "ls"},
                                                        {Detrend::kHuber, "huber"},
                                                        {Detrend::kTukey, "tukey"},
                                                        {Detrend::kTheilSen, "theil-sen"}}};
constexpr const auto& ChoiceNames(Detrend) { return kDetrendNames; }

struct LineFit {
  double a = 0.0;   // intercept at x = 0
  double b = 0.0;   // slope dz/dx
  bool ok = false;  // false when the samples cannot define a line (fewer than 2 distinct x)
};

// Fits a line to the finite pairs (x_i, z_i); `scratch` is working storage reused between
// calls (no allocation once it has grown to the largest window).
LineFit FitLine(std::span<const double> x, std::span<const double> z, Detrend detrend,
                std::vector<double>& scratch);

}  // namespace roughscan::core
