// Multiscale kernel (docs/design.md §8): N = 4096 samples, 16 scales, the O(N) running-sum
// kernel against the O(N·n) definition in the same binary, so the ratio of the two medians
// is the speedup (budget: >= 50x).
//   bench/multiscale_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/measure/multiscale_variance.hpp"

namespace roughscan::core {
namespace {

constexpr int kSamples = 4096;
constexpr double kDxM = 0.001;

// 16 scales, geometric from 5 mm to 500 mm (n = 5 .. 500 samples).
std::vector<double> Scales() {
  std::vector<double> s;
  for (int k = 0; k < 16; ++k) s.push_back(0.005 * std::pow(100.0, k / 15.0));
  return s;
}

// A random-walk profile with 3 % missing samples, seeded.
void Profile(std::vector<double>& x, std::vector<double>& z) {
  std::mt19937_64 rng(4096);
  std::normal_distribution<double> g(0.0, 0.0005);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  x.resize(kSamples);
  z.resize(kSamples);
  double walk = 0;
  for (int i = 0; i < kSamples; ++i) {
    x[i] = kDxM * i;
    walk += g(rng);
    z[i] = u(rng) < 0.03 ? std::nan("") : walk;
  }
}

void BM_MultiscaleFast(benchmark::State& state) {
  std::vector<double> x, z;
  Profile(x, z);
  MultiscaleVariance kernel(Scales(), Detrend::kLeastSquares);
  MultiscaleResult out;
  for (auto _ : state) {
    kernel.Compute(x, z, out);
    benchmark::DoNotOptimize(out.variance_m2.data());
  }
}
BENCHMARK(BM_MultiscaleFast)->Unit(benchmark::kMicrosecond);

void BM_MultiscaleReference(benchmark::State& state) {
  std::vector<double> x, z;
  Profile(x, z);
  const std::vector<double> scales = Scales();
  MultiscaleResult out;
  for (auto _ : state) {
    MultiscaleVarianceReference(x, z, scales, Detrend::kLeastSquares, out);
    benchmark::DoNotOptimize(out.variance_m2.data());
  }
}
BENCHMARK(BM_MultiscaleReference)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace roughscan::core
