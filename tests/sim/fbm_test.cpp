// Spectral synthesis against its defining statistics: the variance the spectrum implies,
// the self-affine structure function slope 2H, determinism in the seed.
#include "sim/fbm.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace roughscan::sim {
namespace {

double Variance(const std::vector<float>& z) {
  double s = 0, s2 = 0;
  for (float v : z) s += v, s2 += double(v) * v;
  const double n = static_cast<double>(z.size());
  return s2 / n - (s / n) * (s / n);
}

// Mean squared height difference at lag h cells along x.
double StructureX(const std::vector<float>& z, int nx, int ny, int h) {
  double sum = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i + h < nx; ++i) {
      const double d = z[j * nx + i + h] - z[j * nx + i];
      sum += d * d;
    }
  return sum / (static_cast<double>(ny) * (nx - h));
}

TEST(FbmTest, VarianceMatchesTheSpectrum) {
  const FbmSpec spec{512, 512, 0.002, 0.7, 0.004, 0.2};
  double mean_var = 0;
  for (int seed = 1; seed <= 4; ++seed) mean_var += Variance(SynthesizeFbm(spec, seed)) / 4;
  const double expected = ExpectedFbmVariance(spec);
  EXPECT_NEAR(mean_var / expected, 1.0, 0.1);
  // A field 5 correlation lengths wide holds most of the unbounded RMS.
  EXPECT_GT(std::sqrt(expected), 0.85 * spec.rms_m);
  EXPECT_LT(std::sqrt(expected), 1.0 * spec.rms_m);
}

TEST(FbmTest, StructureFunctionSlopeIsTwiceHurst) {
  // Far below the correlation length, E[(z(x+h)-z(x))^2] ~ h^(2H).
  for (double hurst : {0.5, 0.8}) {
    const FbmSpec spec{1024, 256, 0.001, hurst, 0.01, 10.0};
    const auto z = SynthesizeFbm(spec, 3);
    const double s4 = StructureX(z, spec.nx, spec.ny, 4), s32 = StructureX(z, spec.nx, spec.ny, 32);
    const double slope = std::log(s32 / s4) / std::log(8.0);
    EXPECT_NEAR(slope, 2 * hurst, 0.15) << "H = " << hurst;
  }
}

TEST(FbmTest, SameSeedSameFieldOtherSeedOtherField) {
  const FbmSpec spec{64, 48, 0.001, 0.7, 0.005, 0.5};
  EXPECT_EQ(SynthesizeFbm(spec, 9), SynthesizeFbm(spec, 9));
  EXPECT_NE(SynthesizeFbm(spec, 9), SynthesizeFbm(spec, 10));
}

TEST(FbmTest, RejectsBadSpecWithTheField) {
  try {
    SynthesizeFbm(FbmSpec{64, 64, 0.001, 1.5, 0.005, 0.5}, 1);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hurst"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roughscan::sim
