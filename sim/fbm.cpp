#include "sim/fbm.hpp"
#include "core/base/math.hpp"

#include <sys/mman.h>

#include <cmath>
#include <cstdint>
#include <new>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace roughscan::sim {

namespace {

// Zeroed memory for one large field, asked for on transparent huge pages (madvise; the
// kernel may refuse): a 2-D synthesis touches tens of MB once, and with 4 kB pages the
// page faults were a fifth of a terrain build (bench/terrain_benchmark, docs/performance.md).
class FieldBuffer {
 public:
  explicit FieldBuffer(std::size_t bytes) : size_(bytes + kHuge) {
    void* p = mmap(nullptr, size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    base_ = p;
    const auto at = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
    data_ = reinterpret_cast<void*>(at);
    madvise(data_, bytes, MADV_HUGEPAGE);
  }
  ~FieldBuffer() { munmap(base_, size_); }
  FieldBuffer(const FieldBuffer&) = delete;
  FieldBuffer& operator=(const FieldBuffer&) = delete;
  void* data() const { return data_; }

 private:
  static constexpr std::size_t kHuge = std::size_t{2} << 20;
  std::size_t size_;
  void* base_ = nullptr;
  void* data_ = nullptr;
};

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

// BinVariance of the bins of row fy for i = 0 .. nx / 2 (bins i and nx - i have frequencies
// of one magnitude, so the same bits: the other half mirrors this one).
void HalfRowVariance(const FbmSpec& s, int nx, int ny, double fy, std::vector<double>& out) {
  out.resize(static_cast<std::size_t>(nx / 2) + 1);
  for (int i = 0; i <= nx / 2; ++i)
    out[i] = BinVariance(s, nx, ny, BinFrequency(i, nx, s.cell_m), fy);
}

double ExpectedFbmVariance(const FbmSpec& spec) {
  Check(spec);
  // Summed in row-major order (the bits do not depend on the mirrored half-rows).
  double sum = 0.0;
  std::vector<double> half;
  for (int j = 0; j < spec.ny; ++j) {
    HalfRowVariance(spec, spec.nx, spec.ny, BinFrequency(j, spec.ny, spec.cell_m), half);
    for (int i = 0; i < spec.nx; ++i) {
      if (i == 0 && j == 0) continue;
      sum += half[i <= spec.nx / 2 ? i : spec.nx - i];
    }
  }
  return sum;
}

std::vector<float> SynthesizeFbm(const FbmSpec& spec, std::uint64_t seed) {
  Check(spec);
  // Synthesize on a DFT-friendly grid at least as large, then crop.
  const int nx = cv::getOptimalDFTSize(spec.nx);
  const int ny = cv::getOptimalDFTSize(spec.ny);

  // Unit white noise w, one stream per call.
  const std::size_t cells = static_cast<std::size_t>(nx) * ny;
  FieldBuffer field_memory(sizeof(float) * cells);
  std::optional<FieldBuffer> spectrum_memory(std::in_place, 2 * sizeof(float) * cells);
  cv::Mat field(ny, nx, CV_32F, field_memory.data());
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (int j = 0; j < ny; ++j) {
    float* row = field.ptr<float>(j);
    for (int i = 0; i < nx; ++i) row[i] = normal(rng);
  }

  // W = DFT(w) has E|W_k|^2 = N; x = IDFT(W A)/N has variance (1/N) sum A_k^2, so
  // A_k = sqrt(N P(f_k) df^2) gives each bin its share of the spectrum.
  cv::Mat spectrum(ny, nx, CV_32FC2, spectrum_memory->data());
  cv::dft(field, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double n_total = static_cast<double>(nx) * ny;
  // Rows j and ny - j (and bins i and nx - i) have frequencies of one magnitude: one
  // half-row of amplitudes serves both rows, mirrored.
  std::vector<double> half;
  std::vector<float> amplitude(nx);
  for (int j = 0; j <= ny / 2; ++j) {
    HalfRowVariance(spec, nx, ny, BinFrequency(j, ny, spec.cell_m), half);
    for (int i = 0; i < nx; ++i)
      amplitude[i] = static_cast<float>(std::sqrt(n_total * half[i <= nx / 2 ? i : nx - i]));
    if (j == 0) amplitude[0] = 0.0f;  // no mean
    const auto scale = [&](int row_index) {
      cv::Vec2f* row = spectrum.ptr<cv::Vec2f>(row_index);
      for (int i = 0; i < nx; ++i) row[i] *= amplitude[i];
    };
    scale(j);
    if (ny - j < ny && ny - j != j) scale(ny - j);
  }
  cv::dft(spectrum, field, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  spectrum.release();
  spectrum_memory.reset();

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
