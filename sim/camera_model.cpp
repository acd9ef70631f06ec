#include "sim/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <opencv2/imgproc.hpp>

#include "sim/random_streams.hpp"

namespace roughscan::sim {

namespace {

// ASTM G173 direct + circumsolar, 10 nm steps from 380 nm (W/m^2/nm), read off the
// standard's table and rounded; integrates to about 127 W/m^2 over 580-680 nm.
constexpr double kSunFirstNm = 380.0, kSunStepNm = 10.0;
constexpr std::array<double, 41> kSun = {
    0.55, 0.58, 0.80, 0.93, 0.95, 0.88, 1.09, 1.22, 1.26, 1.26, 1.31, 1.27, 1.30, 1.31,
    1.25, 1.32, 1.30, 1.32, 1.30, 1.31, 1.31, 1.24, 1.30, 1.30, 1.29, 1.24, 1.25, 1.23,
    1.25, 1.24, 1.21, 1.02, 1.12, 1.10, 0.90, 0.98, 1.03, 1.01, 0.45, 0.97, 0.95};
constexpr double kSunBroadbandWm2 = 900.1;  // the table's broadband total (280-4000 nm)
// Skylight: sun spectrum x (550/l)^4 (Rayleigh), with this fraction of the broadband
// diffuse irradiance in 380-780 nm.
constexpr double kSkyVisibleFraction = 0.6;
constexpr double kLensTransmission = 0.9;
constexpr double kPlanckTimesC = 6.62607015e-34 * 2.99792458e8;  // h c (J m)
constexpr int kNormalTableSize = 1 << 14;

// Reflectance basis: hat functions at 650 (R), 550 (G), 450 nm (B), flat outside.
double Basis(int k, double nm) {
  const double centre = 650.0 - 100.0 * k;
  if (k == 0 && nm >= 650.0) return 1.0;
  if (k == 2 && nm <= 450.0) return 1.0;
  return std::max(0.0, 1.0 - std::abs(nm - centre) / 100.0);
}

// Standard normal deviates by table lookup, rescaled to unit variance: the same for every
// camera, so made once per process (it took 25 ms, a tenth of a short run's set-up).
const std::vector<float>& NormalTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(kNormalTableSize);
    double var = 0.0;
    for (int i = 0; i < kNormalTableSize; ++i) {
      t[i] = static_cast<float>(InverseNormalCdf((i + 0.5) / kNormalTableSize));
      var += double(t[i]) * t[i];
    }
    const float scale = static_cast<float>(1.0 / std::sqrt(var / kNormalTableSize));
    for (float& v : t) v *= scale;
    return t;
  }();
  return table;
}

}  // namespace

double InverseNormalCdf(double p) {
  // Start from the logistic approximation Phi(x) ~ 1 / (1 + exp(-1.702 x)), then Halley's
  // iteration on Phi(x) - p (cubic: three to five steps to the last bits).
  double x = std::log(p / (1.0 - p)) / 1.702;
  for (int i = 0; i < 30; ++i) {
    const double e = 0.5 * std::erfc(-x / std::numbers::sqrt2) - p;
    const double u = e * std::sqrt(2.0 * std::numbers::pi) * std::exp(0.5 * x * x);
    const double step = u / (1.0 + 0.5 * x * u);
    x -= step;
    if (std::abs(step) <= 1e-15 * (1.0 + std::abs(x))) break;
  }
  return x;
}

double SunSpectralIrradiance(double nm) {
  const double u = (nm - kSunFirstNm) / kSunStepNm;
  if (u < 0 || u > kSun.size() - 1) return 0.0;
  const std::size_t i = std::min(static_cast<std::size_t>(u), kSun.size() - 2);
  const double f = u - i;
  return (1 - f) * kSun[i] + f * kSun[i + 1];
}

double QuantumEfficiency(int channel, double nm, double ir_cut_nm) {
  // Peak QE, centre and width of the colour filter bands of a cheap CMOS sensor.
  static constexpr double kPeak[3] = {0.50, 0.55, 0.45};
  static constexpr double kCentre[3] = {615.0, 540.0, 460.0};
  static constexpr double kSigma[3] = {40.0, 38.0, 30.0};
  const double band =
      kPeak[channel] * std::exp(-0.5 * std::pow((nm - kCentre[channel]) / kSigma[channel], 2));
  const double ir_cut = 1.0 / (1.0 + std::exp((nm - ir_cut_nm) / 6.0));
  return band * ir_cut;
}

CameraModel::CameraModel(const CameraConfig& config, double laser_wavelength_nm)
    : config_(config), laser_nm_(laser_wavelength_nm) {
  // Optics: a Lambertian radiance rho E / pi becomes rho E T / (4 N^2) on the sensor.
  const double optics = kLensTransmission / (4.0 * config.f_number * config.f_number) *
                        config.pixel_pitch_m * config.pixel_pitch_m;
  const auto bandpass = [&](double nm) {
    if (config.bandpass_nm <= 0) return 1.0;
    const double x = (nm - laser_nm_) / config.bandpass_nm;
    return 0.9 * std::exp(-4.0 * std::numbers::ln2 * x * x);
  };
  // Sky normalisation: the reddened spectrum's 380-780 nm integral is the visible fraction.
  double sky_integral = 0.0;
  for (double nm = 380.0; nm <= 780.0; nm += 1.0)
    sky_integral += SunSpectralIrradiance(nm) * std::pow(550.0 / nm, 4);
  const double sky_scale = kSkyVisibleFraction / sky_integral;
  // Electron rates: integrate the spectra against QE x basis at 1 nm.
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) {
      double sun = 0.0, sky = 0.0;
      for (double nm = 380.0; nm <= 780.0; nm += 1.0) {
        const double photons_per_joule = nm * 1e-9 / kPlanckTimesC;
        const double w = QuantumEfficiency(c, nm, config.ir_cut_nm) * bandpass(nm) * Basis(k, nm) *
                         photons_per_joule * optics;
        sun += SunSpectralIrradiance(nm) / kSunBroadbandWm2 * w;
        sky += SunSpectralIrradiance(nm) * std::pow(550.0 / nm, 4) * sky_scale * w;
      }
      rates_.sun[c][k] = sun;
      rates_.sky[c][k] = sky;
    }
    rates_.laser[c] = QuantumEfficiency(c, laser_nm_, config.ir_cut_nm) * bandpass(laser_nm_) *
                      laser_nm_ * 1e-9 / kPlanckTimesC * optics;
  }
  for (int k = 0; k < 3; ++k) rates_.laser_basis[k] = Basis(k, laser_nm_);

  normal_table_ = NormalTable();
}

void CameraModel::SetWhiteBalance(double sun_w_m2, double sky_w_m2) {
  white_balance_ = {1.0, 1.0, 1.0};
  metered_ = {true, true, true};
  // Electron rate of each channel for a white (albedo 1) surface under this light.
  std::array<double, 3> grey{};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k)
      grey[c] += sun_w_m2 * rates_.sun[c][k] + sky_w_m2 * rates_.sky[c][k];
  const double strongest = std::max({grey[0], grey[1], grey[2]});
  if (strongest <= 0) return;  // no light: nothing to balance or to leave out
  for (int c = 0; c < 3; ++c) metered_[c] = grey[c] >= kDarkChannelFraction * strongest;
  if (!config_.white_balance) return;
  // Reference: green when it carries an image, else the strongest channel.
  const int ref =
      metered_[1] ? 1 : static_cast<int>(std::max_element(grey.begin(), grey.end()) - grey.begin());
  for (int c = 0; c < 3; ++c)
    if (metered_[c])
      white_balance_[c] =
          std::clamp(grey[ref] / grey[c], 1.0 / kMaxWhiteBalanceGain, kMaxWhiteBalanceGain);
}

core::ExposureMeasurement CameraModel::Meter(const cv::Mat& bgr, double highlight_fraction) const {
  return core::MeterFrame(bgr, metered_, highlight_fraction);
}

void CameraModel::Expose(const std::vector<float>& rate_in, int width, int height,
                         double exposure_s, double gain, std::uint64_t noise_key,
                         cv::Mat& bgr) const {
  // Blooming moves the mean charge above full well into the neighbours before the noise.
  std::vector<float> bloomed;
  if (config_.blooming > 0) bloomed = BloomedRates(rate_in, width, height, exposure_s);
  const std::vector<float>& rate = config_.blooming > 0 ? bloomed : rate_in;
  ExposeNoisy(rate, width, height, exposure_s, gain, noise_key, bgr);
  ApplyPixelFormat(config_.pixel_format, config_.jpeg_quality, bgr);
}

std::vector<float> CameraModel::BloomedRates(const std::vector<float>& rate, int width, int height,
                                             double exposure_s) const {
  // Rate -> mean charge (with dark current), spill, and back to a rate.
  const double dark = config_.dark_current_e_s * exposure_s;
  std::vector<float> charge(rate.size());
  for (std::size_t i = 0; i < rate.size(); ++i)
    charge[i] = static_cast<float>(rate[i] * exposure_s + dark);
  ApplyBlooming(config_.blooming, config_.full_well_e, width, height, 3, charge);
  for (std::size_t i = 0; i < rate.size(); ++i)
    charge[i] = static_cast<float>(std::max(0.0, (charge[i] - dark) / exposure_s));
  return charge;
}

void CameraModel::ExposeNoisy(const std::vector<float>& rate, int width, int height,
                              double exposure_s, double gain, std::uint64_t noise_key,
                              cv::Mat& bgr) const {
  const double k_dn = DnPerElectron(gain);
  const double full_well = config_.full_well_e;
  const double dark = config_.dark_current_e_s * exposure_s;
  const double read = config_.read_noise_e;
  const float* table = normal_table_.data();
  // One electron count -> DN with noise; two table deviates from one 64-bit hash.
  const auto sample = [&](double rate_e_s, std::uint64_t counter, int channel) {
    const double mu = rate_e_s * exposure_s + dark;
    const std::uint64_t bits = Mix64(noise_key + counter * 0xD1B54A32D192ED03ULL);
    const float n1 = table[bits & (kNormalTableSize - 1)];
    const float n2 = table[(bits >> 20) & (kNormalTableSize - 1)];
    double e = mu + std::sqrt(mu) * n1 + read * n2;
    e = std::clamp(e, 0.0, full_well);
    // Round half up: the argument is >= 0.5, so truncation is floor (and no libm call).
    return static_cast<std::uint8_t>(
        static_cast<int>(std::min(255.0, e * k_dn * white_balance_[channel] + 0.5)));
  };
  if (!config_.bayer) {
    bgr.create(height, width, CV_8UC3);
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
      for (int v = rows.begin(); v < rows.end(); ++v) {
        auto* out = bgr.ptr<std::uint8_t>(v);
        for (int u = 0; u < width; ++u) {
          const std::size_t p = static_cast<std::size_t>(v) * width + u;
          for (int c = 0; c < 3; ++c) out[3 * u + 2 - c] = sample(rate[3 * p + c], 3 * p + c, c);
        }
      }
    });
    return;
  }
  // RGGB mosaic: R at (even row, even column), B at (odd, odd), G elsewhere.
  cv::Mat raw(height, width, CV_8UC1);
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      auto* out = raw.ptr<std::uint8_t>(v);
      for (int u = 0; u < width; ++u) {
        const int c = (v % 2 == 0) ? (u % 2 == 0 ? 0 : 1) : (u % 2 == 0 ? 1 : 2);
        const std::size_t p = static_cast<std::size_t>(v) * width + u;
        out[u] = sample(rate[3 * p + c], 3 * p + c, c);
      }
    }
  });
  // OpenCV names Bayer patterns by the second row: RGGB is COLOR_BayerBG2BGR.
  cv::demosaicing(raw, bgr, cv::COLOR_BayerBG2BGR);
}

core::ExposureMeasurement CameraModel::PredictedMeasurement(const std::vector<float>& rate,
                                                            int width, int height,
                                                            double exposure_s, double gain,
                                                            double highlight_fraction) const {
  // The noiseless level of every metered sample: electrons (full well), DN (full scale).
  const double k_dn = DnPerElectron(gain);
  const double dark = config_.dark_current_e_s * exposure_s;
  core::LevelHistogram histogram;
  // The noiseless frame too, for the stripe's meter (8-bit, BGR like a captured frame).
  cv::Mat bgr(height, width, CV_8UC3, cv::Scalar::all(0));
  for (std::size_t i = 0; i < rate.size(); ++i) {
    if (!metered_[i % 3]) continue;
    const double level =
        std::min(255.0, std::min(config_.full_well_e, rate[i] * exposure_s + dark) * k_dn *
                            white_balance_[i % 3]);
    histogram.Add(level);
    const std::size_t p = i / 3, w = static_cast<std::size_t>(width);
    bgr.ptr<std::uint8_t>(static_cast<int>(p / w))[3 * (p % w) + 2 - i % 3] =
        static_cast<std::uint8_t>(level + 0.5);
  }
  core::ExposureMeasurement m = core::MeasureLevels(histogram, highlight_fraction);
  core::MeterStripe(bgr, metered_, m);
  return m;
}

}  // namespace roughscan::sim
