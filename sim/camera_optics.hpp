// What a real camera adds to the ideal one of camera_model.hpp, each behind its own
// scenario key (sensor.camera.*) and off by default, so the ideal camera stays what the
// shipped scenarios measure with:
//   - laser speckle: the coherent stripe is imaged as a speckle pattern whose mean grain
//     diameter on the sensor is d = 2.44 lambda N (subjective speckle, circular pupil);
//   - defocus: a thin lens focused at s blurs a point at depth d into a circle of
//     diameter c = (f / N) f |d - s| / (d (s - f)) on the sensor, plus diffraction;
//   - blooming: charge above the full well spills into the four neighbours;
//   - pixel formats webcams deliver: YUYV 4:2:2 (chroma shared by pixel pairs) and MJPEG.
// The physics and the figures are in docs/simulator.md, "What a real camera adds".
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/base/frame.hpp"

namespace roughscan::sim {

// sensor.camera.pixel_format: how the camera delivers its frames (the core's name, which
// every frame carries: core/base/frame.hpp).
using core::PixelFormat;

// Speckle of a coherent light seen through a circular pupil of f-number N at wavelength
// lambda. The intensity autocorrelation [2 J1(x)/x]^2, x = pi r / (lambda N), has the
// correlation area A_c = (4 / pi) lambda^2 N^2 (Goodman, Speckle Phenomena in Optics, 4.4);
// the model uses the Gaussian exp(-r^2 / (2 sigma^2)) of the same area, sigma = sqrt(2) lambda
// N / pi. A pixel of side p integrates M independent grains, M^-1 = g(p / sigma)^2 with
//   g(a) = (2 / a^2) [a sqrt(pi / 2) erf(a / sqrt 2) - (1 - exp(-a^2 / 2))]
// (the average of the correlation over pairs of points of the pixel, exact for the Gaussian
// model), and its integrated intensity is Gamma distributed with shape M and mean 1 (the
// contrast 1 / sqrt(M)).
struct SpeckleModel {
  double grain_m = 0.0;        // mean grain diameter 2.44 lambda N
  double sigma_m = 0.0;        // std of the Gaussian intensity correlation
  double grains_per_px = 1.0;  // M
  SpeckleModel(double wavelength_m, double f_number, double pixel_pitch_m);
  double Contrast() const;  // 1 / sqrt(M): std / mean of a pixel's laser intensity
};

// Dorsch, Haeusler and Herrmann (Applied Optics 33(7), 1994): the speckle limit of the
// height a laser triangulation can resolve, dz = C lambda / (2 pi sin(u_obs) sin(theta)),
// with u_obs the observation aperture angle (half the lens diameter over the distance),
// theta the triangulation angle and C the speckle contrast.
double SpeckleLimitM(double contrast, double wavelength_m, double sin_u_obs, double sin_theta);

// Multiplies the laser's share of the electron rates by one speckle realisation:
// rate[3 p + c] += (I_p - 1) * laser_rate[p] * laser_channel[c], with I_p the pixel's
// speckle intensity (mean 1). A pure function of `noise_key`. Grains well below a pixel
// (sigma < pixel / 2) are drawn per pixel from the Gamma law above; larger grains from a
// complex Gaussian field on a 2 x 2 sub-pixel grid low-passed to the grain, so neighbouring
// pixels share them.
void ApplySpeckle(const SpeckleModel& model, double pixel_pitch_m,
                  const std::vector<float>& laser_rate, const double laser_channel[3], int width,
                  int height, std::uint64_t noise_key, std::vector<float>& rate);

// Thin-lens defocus plus diffraction as a per-pixel Gaussian blur of the rates (3 floats
// per pixel): sigma^2 = (c / 4)^2 + (0.42 lambda N)^2 (a uniform disc of diameter c has
// the std c / 4; 0.42 lambda N approximates the Airy core), from the depth map (z depth,
// infinity for sky). Returns the blur in pixels at `report_depth_m` (for tests and docs).
struct DefocusLens {
  double focal_m = 0.0;
  double f_number = 2.0;
  double focus_m = 1.0;
  double wavelength_m = 650e-9;
  double pixel_pitch_m = 5.6e-6;
  double BlurSigmaPx(double depth_m) const;
};
void ApplyDefocus(const DefocusLens& lens, const cv::Mat& depth_m, int width, int height,
                  std::vector<float>& rate);

// Blooming: the mean charge (electrons, one plane per channel, `channels` interleaved)
// above `full_well_e` spills: the fraction `blooming` of the excess goes to the four
// neighbours in equal parts, the rest is drained; repeated until no pixel spills more than
// 1e-3 e- (at most 64 passes). The total charge falls by exactly the drained part.
void ApplyBlooming(double blooming, double full_well_e, int width, int height, int channels,
                   std::vector<float>& charge_e);

// The frame as the camera's format delivers it, decoded back to BGR: YUYV 4:2:2 (BT.601
// YCrCb, the chroma of each horizontal pixel pair averaged) or MJPEG at `jpeg_quality`
// (OpenCV's JPEG codec, 4:2:0 chroma). RGB leaves the frame as it is.
void ApplyPixelFormat(PixelFormat format, int jpeg_quality, cv::Mat& bgr);

}  // namespace roughscan::sim
