// Links the installed core and applies the multiscale roughness to a known profile:
// a straight line has zero detrended variance at every scale, and a zig-zag of amplitude
// 1 mm has a positive one. Prints "ok" and exits 0 when both hold.
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/base/calibration.hpp"
#include "core/measure/multiscale_variance.hpp"

int main() {
  using namespace roughscan::core;
  std::vector<double> x, line, zigzag;
  for (int i = 0; i < 200; ++i) {
    x.push_back(0.001 * i);
    line.push_back(0.01 + 0.2 * x.back());
    zigzag.push_back(i % 2 ? 0.001 : -0.001);
  }
  MultiscaleVariance mv({0.01, 0.05}, Detrend::kLeastSquares);
  MultiscaleResult flat, rough;
  mv.Compute(x, line, flat);
  mv.Compute(x, zigzag, rough);
  const Calibration head = DefaultCalibration();
  const bool ok = flat.variance_m2.size() == 2 && std::abs(flat.variance_m2[0]) < 1e-18 &&
                  rough.variance_m2[1] > 5e-7 && head.camera.width_px == 320;
  std::printf("%s\n", ok ? "ok" : "wrong");
  return ok ? 0 : 1;
}
