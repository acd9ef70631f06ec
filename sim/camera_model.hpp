// The camera as a radiometric instrument (EMVA 1288 linear model):
//   scene  -> electrons:  mu_e = A t T_lens/(4 N^2) * integral rho(l) E(l) eta_c(l) l/(h c) dl
//   noise:               e = mu_e + mu_d + sqrt(mu_e + mu_d) n1 + sigma_read n2,  mu_d = I_d t
//   saturation:          e <= full well;    DN = round(K e) <= 255,  K = gain * 255 / full_well
// with red/green/blue quantum efficiencies eta_c (Gaussian bands cut by an IR-cut edge near
// the laser line), an optional band-pass filter centred on the laser, and spectra for
// direct sun (ASTM G173 direct + circumsolar shape), skylight (Rayleigh-reddened sun) and
// the monochromatic laser. Digital white-balance gains multiply the DN of each channel; a
// channel that the optics leave nearly dark (under a narrow band-pass filter: green and
// blue) is neither balanced nor metered, so the camera reads out as a red-only sensor.
// Reflectance
// spectra are the piecewise-linear curve through the surface's (B 450 nm, G 550 nm, R 650 nm)
// albedo. Its exposure and gain come from the head's one exposure loop
// (core/measure/exposure_control.hpp), which meters what this camera renders.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/measure/exposure_control.hpp"
#include "sim/camera_optics.hpp"
#include "sim/config.hpp"

namespace roughscan::sim {

// The standard normal quantile Phi^-1(p), 0 < p < 1: Halley's iteration on Phi (by erfc)
// to the last bits. The camera's table of 16384 normal deviates (the sensor's noise) is made
// of it once per process, in about a millisecond (bisection took 25 ms: a tenth of a short
// sweep run's CPU); CameraModelTest checks it gives the table bisection gave, bit for bit.
double InverseNormalCdf(double p);

// ASTM G173-like direct + circumsolar spectral irradiance (W/m^2/nm) for 900 W/m^2
// broadband; 1.23 W/m^2/nm at 650 nm. Zero outside 380-780 nm (the camera sees nothing there).
double SunSpectralIrradiance(double wavelength_nm);
// Quantum efficiency of channel c (0 R, 1 G, 2 B) at a wavelength, IR cut included.
double QuantumEfficiency(int channel, double wavelength_nm, double ir_cut_nm);

// Electron rates per pixel per unit light: rgb rows are camera channels R, G, B; columns
// the reflectance basis (R 650, G 550, B 450 nm values of the albedo).
struct ChannelRates {
  std::array<std::array<double, 3>, 3> sun{};  // per W/m^2 broadband direct sun on the surface
  std::array<std::array<double, 3>, 3> sky{};  // per W/m^2 broadband sky on a horizontal plane
  std::array<double, 3> laser{};               // per W/m^2 laser irradiance, reflectance 1
  std::array<double, 3> laser_basis{};         // reflectance at the laser = basis . albedo
};

class CameraModel {
 public:
  CameraModel(const CameraConfig& config, double laser_wavelength_nm);

  const ChannelRates& rates() const { return rates_; }
  const CameraConfig& config() const { return config_; }
  // DN per electron at a gain.
  double DnPerElectron(double gain) const { return gain * 255.0 / config_.full_well_e; }

  // Turns electron rates (3 floats per pixel, R G B, e-/s) into an 8-bit BGR image for an
  // exposure and gain: blooming (sensor.camera.blooming), shot, dark and read noise, full
  // well, quantisation, optional Bayer mosaic and OpenCV demosaicing, and the delivered
  // pixel format (sensor.camera.pixel_format). `noise_key` selects the noise realisation (a pure
  // function of it: same key, same image).
  void Expose(const std::vector<float>& rate_rgb, int width, int height, double exposure_s,
              double gain, std::uint64_t noise_key, cv::Mat& bgr) const;

  // A channel whose grey-world signal is below this fraction of the strongest channel's
  // carries no usable image (e.g. green and blue behind a 10 nm filter at 650 nm: about
  // 1 % and 0 % of red): it keeps gain 1 and the exposure controller ignores it.
  static constexpr double kDarkChannelFraction = 0.1;
  // Range of the processor's digital white-balance gains.
  static constexpr double kMaxWhiteBalanceGain = 4.0;

  // Digital white balance (the camera's processor) for a grey surface under `sun_w_m2`
  // (on the surface) and `sky_w_m2`, seen through the camera's optics (IR cut, band-pass
  // filter): per-channel gains applied to DN that make that surface grey, relative to
  // green (or, when green is dark, to the strongest channel), within
  // [1 / kMaxWhiteBalanceGain, kMaxWhiteBalanceGain]. Dark channels (see
  // kDarkChannelFraction) keep gain 1 and are left out of the exposure metering. With
  // white balance off all gains are 1 (the metering still leaves dark channels out).
  void SetWhiteBalance(double sun_w_m2, double sky_w_m2);
  const std::array<double, 3>& white_balance() const { return white_balance_; }
  // Channels (R, G, B) the exposure controller meters: all three without a filter.
  const std::array<bool, 3>& metered_channels() const { return metered_; }

  // The exposure loop's measurement (core/measure/exposure_control.hpp) of an 8-bit BGR
  // frame over the metered channels; `highlight_fraction` is the loop's max_saturated.
  core::ExposureMeasurement Meter(const cv::Mat& bgr, double highlight_fraction) const;
  // The measurement the noiseless `width` x `height` image would give (the loop settling
  // before the run).
  core::ExposureMeasurement PredictedMeasurement(const std::vector<float>& rate_rgb, int width,
                                                 int height, double exposure_s, double gain,
                                                 double highlight_fraction) const;

 private:
  std::vector<float> BloomedRates(const std::vector<float>& rate, int width, int height,
                                  double exposure_s) const;
  void ExposeNoisy(const std::vector<float>& rate, int width, int height, double exposure_s,
                   double gain, std::uint64_t noise_key, cv::Mat& bgr) const;
  CameraConfig config_;
  double laser_nm_;
  ChannelRates rates_;
  std::array<double, 3> white_balance_{1.0, 1.0, 1.0};  // R, G, B
  std::array<bool, 3> metered_{true, true, true};       // R, G, B
  std::vector<float> normal_table_;                     // inverse normal CDF at (k + 0.5) / size
};

}  // namespace roughscan::sim
