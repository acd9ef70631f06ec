// Synthetic "webcam" laser-stripe pairs for the stripe extractor's tests and benchmark: what
// the laser lines of consumer webcam scanners have and the simulator's clean 1-mm Gaussian
// line has not (roughscan issue 15):
//   - width 8-20 px (full width at half maximum, across the line), Gaussian or top-hat;
//   - saturation: the laser is several times brighter than 255, so the recorded line is
//     clipped to a flat top, and blooms: a wide, low halo (sigma 2 widths) around it;
//   - laser speckle: the laser light times a unit-mean random field with a grain of a few
//     pixels (Gaussian-smoothed white noise, contrast `speckle_contrast`), 2-D so the grain
//     is correlated across rows as on a real sensor;
//   - asymmetry on slopes: a one-sided exponential tail (light scattered under and along an
//     inclined surface) on the downhill side; the beam centre, not the tail, is the truth;
//   - a flat target (a chessboard, turned ~30 degrees, in the background; the laser's own
//     reflectance is kept uniform there: an albedo edge inside the line moves every
//     intensity-based centre and is not what this generator tests)
//     or a curved, bust-like line (slopes up to ~2 px/row, a nose bump, reflectance varying
//     with the local slope);
//   - 8-bit laser-on and laser-off images, each with its own sensor noise; the difference
//     given to the extractor is max(0, on - off), as core/measure/frame_difference.hpp makes.
// The truth is the exact centre column on every row. All randomness is from `seed`.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace roughscan::core::testing {

enum class WebcamTarget { kFlatBoard, kCurvedBust };
enum class WebcamProfile { kGaussian, kTopHat };

struct WebcamStripeSpec {
  int width = 320;
  int height = 240;
  WebcamTarget target = WebcamTarget::kFlatBoard;
  WebcamProfile profile = WebcamProfile::kGaussian;
  double line_width_px = 12;     // full width at half maximum, across the line
  double peak_dn = 600;          // laser peak before clipping (255 saturates)
  double bloom_fraction = 0.05;  // halo amplitude / peak
  double speckle_contrast = 0.3;
  double speckle_grain_px = 2.0;
  double tail_fraction = 0.0;  // asymmetric tail amplitude / peak (flat board)
  double noise_dn = 2.0;       // sensor noise of each 8-bit image
  unsigned seed = 1;
};

struct WebcamStripe {
  cv::Mat on, off;             // CV_8UC1 red planes
  cv::Mat diff;                // CV_32FC1 max(0, on - off)
  std::vector<double> centre;  // true centre column per row
};

// The centre line and its local slope dc/dr (px per row) for the target.
inline void WebcamCentre(const WebcamStripeSpec& s, std::mt19937_64& rng, std::vector<double>& c,
                         std::vector<double>& slope) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  c.assign(s.height, 0.0);
  slope.assign(s.height, 0.0);
  const double x0 = s.width * (0.4 + 0.2 * u(rng));
  if (s.target == WebcamTarget::kFlatBoard) {
    // A straight line, slightly tilted so every sub-pixel phase occurs.
    const double tilt = (u(rng) < 0.5 ? -1 : 1) * (0.05 + 0.15 * u(rng));
    for (int r = 0; r < s.height; ++r) {
      c[r] = x0 + tilt * (r - s.height / 2.0);
      slope[r] = tilt;
    }
    return;
  }
  // A bust's profile: forehead-to-chin curve (two sinusoids) plus a nose bump whose sides
  // are steep (about 2 px/row at 320 px wide).
  const double k = s.width / 320.0;
  const double a1 = k * (14 + 6 * u(rng)), ph1 = 6.283 * u(rng);
  const double a2 = k * (5 + 3 * u(rng)), ph2 = 6.283 * u(rng);
  const double nose = k * (22 + 8 * u(rng)) * (u(rng) < 0.5 ? -1 : 1);
  const double nose_r = s.height * (0.35 + 0.3 * u(rng)), nose_s = s.height * 0.045;
  for (int r = 0; r < s.height; ++r) {
    const double t = static_cast<double>(r) / s.height;
    const double d = (r - nose_r) / nose_s;
    c[r] = x0 + a1 * std::sin(4.0 * t + ph1) + a2 * std::sin(11.0 * t + ph2) +
           nose * std::exp(-0.5 * d * d);
    slope[r] = a1 * 4.0 / s.height * std::cos(4.0 * t + ph1) +
               a2 * 11.0 / s.height * std::cos(11.0 * t + ph2) -
               nose * d / nose_s * std::exp(-0.5 * d * d);
  }
}

// Laser line profile across the line at distance x (px, along the row) from the centre, for
// full width w (at half maximum) along the row; 1 at the centre.
inline double WebcamCore(WebcamProfile p, double x, double w) {
  if (p == WebcamProfile::kGaussian) {
    const double sigma = w / 2.3548;
    return std::exp(-0.5 * x * x / (sigma * sigma));
  }
  // Top hat of width w with edges blurred by a 1.2 px Gaussian (lens and pixel).
  constexpr double kEdge = 1.2 * 1.41421356;
  return 0.5 * (std::erf((x + 0.5 * w) / kEdge) - std::erf((x - 0.5 * w) / kEdge));
}

inline WebcamStripe MakeWebcamStripe(const WebcamStripeSpec& s) {
  std::mt19937_64 rng(s.seed * 0x9E3779B97F4A7C15ULL + 17);
  std::normal_distribution<double> gauss(0.0, 1.0);
  WebcamStripe out;
  std::vector<double> slope;
  WebcamCentre(s, rng, out.centre, slope);
  // Speckle field: white noise smoothed to the grain, scaled to unit variance.
  cv::Mat speckle(s.height, s.width, CV_32FC1);
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c) speckle.at<float>(r, c) = static_cast<float>(gauss(rng));
  cv::GaussianBlur(speckle, speckle, cv::Size(0, 0), s.speckle_grain_px);
  cv::Scalar mean, sd;
  cv::meanStdDev(speckle, mean, sd);
  speckle = (speckle - mean[0]) / sd[0];
  // Background texture (red plane): chessboard squares or smooth plaster shading.
  const int square = std::max(8, s.width / 10);
  const double phase_x = square * std::uniform_real_distribution<double>(0, 1)(rng);
  // The board is turned by ~30 degrees, so square edges cross the line obliquely.
  const auto board_dark = [&](int r, int c) {
    const double bu = 0.866 * c + 0.5 * r + phase_x, bv = -0.5 * c + 0.866 * r + 4 * square;
    return ((static_cast<int>(bu / square) + static_cast<int>(bv / square)) & 1) != 0;
  };
  out.on.create(s.height, s.width, CV_8UC1);
  out.off.create(s.height, s.width, CV_8UC1);
  out.diff.create(s.height, s.width, CV_32FC1);
  for (int r = 0; r < s.height; ++r) {
    // Along-row width of the line (a line crossing the row obliquely is cut wider).
    const double stretch = std::sqrt(1.0 + slope[r] * slope[r]);
    const double w = s.line_width_px * stretch;
    // Reflectance along the line and the tail: on the bust both follow the local slope.
    double tail = s.tail_fraction, side = slope[r] >= 0 ? 1.0 : -1.0;
    double shade = 1.0;
    if (s.target == WebcamTarget::kCurvedBust) {
      tail = std::min(0.25, 0.05 + 0.15 * std::abs(slope[r]));
      shade = 0.55 + 0.45 / stretch;
    }
    const double tail_len = 0.6 * w;
    for (int c = 0; c < s.width; ++c) {
      const double x = c - out.centre[r];
      double refl = shade, bg = 70 + 25 * std::sin(0.013 * c + 0.021 * r);
      if (s.target == WebcamTarget::kFlatBoard) {
        const bool dark = board_dark(r, c);
        bg = dark ? 28 : 120;
      }
      // Core, one-sided tail (starts at the centre, decays downhill), blooming halo.
      double laser = WebcamCore(s.profile, x, w);
      const double u = side * x;
      if (tail > 0 && u > -w)
        laser += tail * std::exp(-std::max(0.0, u) / tail_len) * 0.5 * std::erfc(-u / (0.5 * w));
      const double halo_sigma = 2.0 * w;
      laser = laser * s.peak_dn * refl;
      laser *= std::max(0.0, 1.0 + s.speckle_contrast * speckle.at<float>(r, c));
      laser +=
          s.bloom_fraction * s.peak_dn * refl * std::exp(-0.5 * x * x / (halo_sigma * halo_sigma));
      const double off = bg + s.noise_dn * gauss(rng);
      const double on = bg + laser + s.noise_dn * gauss(rng);
      const auto on8 = static_cast<std::uint8_t>(std::clamp(std::lround(on), 0L, 255L));
      const auto off8 = static_cast<std::uint8_t>(std::clamp(std::lround(off), 0L, 255L));
      out.on.at<std::uint8_t>(r, c) = on8;
      out.off.at<std::uint8_t>(r, c) = off8;
      out.diff.at<float>(r, c) = static_cast<float>(std::max(0, on8 - off8));
    }
  }
  return out;
}

}  // namespace roughscan::core::testing
