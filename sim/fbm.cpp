#include "sim/fbm.hpp"
#include "core/base/math.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

namespace roughscan::sim {

namespace {

void Check(const FbmSpec& s) {
  if (s.nx < 2 || s.ny < 2)
    throw std::invalid_argument("fbm: grid must be at least 2 x 2, got " + std::to_string(s.nx) +
                                " x " + std::to_string(s.ny));
  if (!(s.cell_m > 0)) throw std::invalid_argument("fbm: cell_m must be > 0");
  if (!(s.hurst > 0 && s.hurst <= 1))
    throw std::invalid_argument("fbm: hurst must be in (0, 1], got " + std::to_string(s.hurst));
  if (!(s.rms_m >= 0)) throw std::invalid_argument("fbm: rms_m must be >= 0");
  if (!(s.correlation_length_m > 0))
    throw std::invalid_argument("fbm: correlation_length_m must be > 0");
}

// Signed frequency of DFT bin k of n samples spaced d apart.
double BinFrequency(int k, int n, double d) { return (k <= n / 2 ? k : k - n) / (n * d); }

// P(f) * df_x * df_y: the variance one DFT bin carries.
double BinVariance(const FbmSpec& s, int nx, int ny, double fx, double fy) {
  const double xi = s.correlation_length_m;
  const double c = s.rms_m * s.rms_m * xi * xi * s.hurst / core::kPi;
  const double f2 = fx * fx + fy * fy;
  const double df2 = 1.0 / (nx * s.cell_m) / (ny * s.cell_m);
  return c * std::pow(1.0 + f2 * xi * xi, -(s.hurst + 1.0)) * df2;
}

}  // namespace

double ExpectedFbmVariance(const FbmSpec& spec) {
  Check(spec);
  double sum = 0.0;
  for (int j = 0; j < spec.ny; ++j)
    for (int i = 0; i < spec.nx; ++i) {
      if (i == 0 && j == 0) continue;
      sum += BinVariance(spec, spec.nx, spec.ny, BinFrequency(i, spec.nx, spec.cell_m),
                         BinFrequency(j, spec.ny, spec.cell_m));
    }
  return sum;
}

std::vector<float> SynthesizeFbm(const FbmSpec& spec, std::uint64_t seed) {
  Check(spec);
  // Synthesize on a DFT-friendly grid at least as large, then crop.
  const int nx = cv::getOptimalDFTSize(spec.nx);
  const int ny = cv::getOptimalDFTSize(spec.ny);

  // Unit white noise w, one stream per call.
  cv::Mat field(ny, nx, CV_32F);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (int j = 0; j < ny; ++j) {
    float* row = field.ptr<float>(j);
    for (int i = 0; i < nx; ++i) row[i] = normal(rng);
  }

  // W = DFT(w) has E|W_k|^2 = N; x = IDFT(W A)/N has variance (1/N) sum A_k^2, so
  // A_k = sqrt(N P(f_k) df^2) gives each bin its share of the spectrum.
  cv::Mat spectrum;
  cv::dft(field, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double n_total = static_cast<double>(nx) * ny;
  std::vector<double> fx(nx);
  for (int i = 0; i < nx; ++i) fx[i] = BinFrequency(i, nx, spec.cell_m);
  for (int j = 0; j < ny; ++j) {
    const double fy = BinFrequency(j, ny, spec.cell_m);
    cv::Vec2f* row = spectrum.ptr<cv::Vec2f>(j);
    for (int i = 0; i < nx; ++i) {
      const float a =
          (i == 0 && j == 0)
              ? 0.0f
              : static_cast<float>(std::sqrt(n_total * BinVariance(spec, nx, ny, fx[i], fy)));
      row[i] *= a;
    }
  }
  cv::dft(spectrum, field, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  spectrum.release();

  // Crop and remove the mean of the cropped part.
  std::vector<float> out(static_cast<std::size_t>(spec.nx) * spec.ny);
  double mean = 0.0;
  for (int j = 0; j < spec.ny; ++j) {
    const float* row = field.ptr<float>(j);
    for (int i = 0; i < spec.nx; ++i) {
      out[static_cast<std::size_t>(j) * spec.nx + i] = row[i];
      mean += row[i];
    }
  }
  mean /= static_cast<double>(out.size());
  for (float& z : out) z = static_cast<float>(z - mean);
  return out;
}

}  // namespace roughscan::sim
