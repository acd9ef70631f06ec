// The camera against the EMVA 1288 linear model it claims: photon transfer (variance vs
// mean slope = K), saturation at 255, the sun/laser ratio of docs/design.md §6, Bayer colours.
#include "sim/camera_model.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace roughscan::sim {
namespace {

constexpr int kW = 200, kH = 150;

// Mean and variance of one channel (0 R, 1 G, 2 B) of an 8-bit BGR image.
void Stats(const cv::Mat& bgr, int channel, double* mean, double* var) {
  double s = 0, s2 = 0;
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const double x = bgr.at<cv::Vec3b>(v, u)[2 - channel];
      s += x, s2 += x * x;
    }
  const double n = static_cast<double>(bgr.total());
  *mean = s / n;
  *var = s2 / n - *mean * *mean;
}

// Runs the head's exposure loop on the camera's noiseless prediction of `rate` (10 fps)
// until it holds, from `start`; returns where it settled.
core::ExposureSetting Settle(const CameraModel& camera, const std::vector<float>& rate,
                             core::ExposureSetting start,
                             const core::ExposureControlConfig& config) {
  core::ExposureController loop(config, 0.1);
  for (int i = 0; i < 40; ++i)
    start = loop.Update(camera.PredictedMeasurement(rate, kW, kH, start.exposure_s, start.gain,
                                                    config.max_saturated),
                        start);
  return start;
}

TEST(CameraModelTest, InverseNormalCdfIsTheQuantileAndGivesTheBisectionTableBitForBit) {
  // Known quantiles of the standard normal.
  EXPECT_NEAR(InverseNormalCdf(0.5), 0.0, 1e-15);
  EXPECT_NEAR(InverseNormalCdf(0.975), 1.959963984540054, 1e-13);
  EXPECT_NEAR(InverseNormalCdf(0.025), -1.959963984540054, 1e-13);
  EXPECT_NEAR(InverseNormalCdf(0.8413447460685429), 1.0, 1e-13);
  EXPECT_NEAR(InverseNormalCdf(3.167124183311998e-05), -4.0, 1e-11);
  // The camera's noise table (16384 entries at p = (i + 0.5) / 16384, as float) is the one
  // that 80 bisection steps on erfc gave before, every entry bit for bit.
  const auto bisection = [](double p) {
    double lo = -10, hi = 10;
    for (int i = 0; i < 80; ++i) {
      const double mid = 0.5 * (lo + hi);
      (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  constexpr int kEntries = 1 << 14;
  int differing = 0;
  for (int i = 0; i < kEntries; ++i) {
    const double p = (i + 0.5) / kEntries;
    differing += static_cast<float>(InverseNormalCdf(p)) != static_cast<float>(bisection(p));
  }
  EXPECT_EQ(differing, 0);
}

TEST(CameraModelTest, NoiseVarianceGrowsWithSignalAsEmvaSays) {
  CameraConfig cc;
  cc.white_balance = false;
  cc.read_noise_e = 10.0;
  cc.dark_current_e_s = 0.0;
  const CameraModel camera(cc, 650.0);
  const double gain = 2.0;
  const double k = camera.DnPerElectron(gain);         // DN per electron
  const std::vector<float> rate(3 * kW * kH, 1.0e6f);  // e-/s in every channel
  // Photon transfer: var_DN = K^2 sigma_read^2 + K mu_DN + 1/12 (quantisation).
  for (double exposure : {0.2e-3, 0.8e-3, 1.6e-3}) {
    cv::Mat img;
    camera.Expose(rate, kW, kH, exposure, gain, 42, img);
    double mean, var;
    Stats(img, 1, &mean, &var);
    const double mu_e = 1.0e6 * exposure;
    EXPECT_NEAR(mean, k * mu_e, 0.5) << exposure;
    const double expected = k * k * cc.read_noise_e * cc.read_noise_e + k * mean + 1.0 / 12.0;
    EXPECT_NEAR(var / expected, 1.0, 0.06) << "exposure " << exposure << " mean " << mean;
  }
}

TEST(CameraModelTest, SaturationClipsAt255) {
  CameraConfig cc;
  const CameraModel camera(cc, 650.0);
  const std::vector<float> rate(3 * kW * kH, 1.0e9f);
  cv::Mat img;
  camera.Expose(rate, kW, kH, 0.01, 1.0, 1, img);
  double lo, hi;
  cv::minMaxLoc(img.reshape(1), &lo, &hi);
  EXPECT_EQ(lo, 255.0);
  EXPECT_EQ(hi, 255.0);
  // Half the full well at gain 1 is about 127 DN: not clipped.
  const std::vector<float> half(3 * kW * kH, static_cast<float>(0.5 * cc.full_well_e / 0.01));
  CameraConfig flat = cc;
  flat.white_balance = false;
  CameraModel(flat, 650.0).Expose(half, kW, kH, 0.01, 1.0, 1, img);
  double mean, var;
  Stats(img, 0, &mean, &var);
  EXPECT_NEAR(mean, 127.5, 1.0);
}

TEST(CameraModelTest, OneMilliwattStripeIsAboutOnePercentOfFullSunInRed) {
  // docs/design.md §6: 1.23 W/m^2/nm of direct sun near 650 nm against about 1.7 W/m^2 of a
  // 1 mW, 60 degree fan at 0.5 m: in the red channel the stripe adds about 1-2 %.
  CameraConfig cc;
  const CameraModel camera(cc, 650.0);
  const auto& r = camera.rates();
  const double grey = 0.3;
  const double sun = 1000.0 * (r.sun[0][0] + r.sun[0][1] + r.sun[0][2]) * grey;
  const double laser = 1.7 * r.laser[0] * grey;
  EXPECT_GT(laser / sun, 0.005);
  EXPECT_LT(laser / sun, 0.03);
  // A 10 nm band-pass at the laser keeps the laser and rejects most of the sun.
  cc.bandpass_nm = 10.0;
  const CameraModel filtered(cc, 650.0);
  const auto& f = filtered.rates();
  const double sun_f = 1000.0 * (f.sun[0][0] + f.sun[0][1] + f.sun[0][2]) * grey;
  EXPECT_GT((1.7 * f.laser[0] * grey) / sun_f, 5 * laser / sun);
}

// White balance makes a grey surface grey: gain x grey-world electron rate is the same in
// every channel (rates integrated independently here from the model's spectra). Behind a
// 10 nm band-pass at 650 nm green and blue get about 1 % and 0 % of red's light: they keep
// gain 1 (not x100 of noise) and the exposure controller meters red alone.
TEST(CameraModelTest, WhiteBalanceBalancesGreyAndLeavesFilteredChannelsDark) {
  const double sun = 1000.0 * std::sin(50.0 * 3.14159265358979 / 180.0), sky = 20.0;
  CameraConfig cc;
  CameraModel open(cc, 650.0);
  open.SetWhiteBalance(sun, sky);
  const auto grey = [&](const CameraModel& m, int c) {
    double g = 0.0;
    for (int k = 0; k < 3; ++k) g += sun * m.rates().sun[c][k] + sky * m.rates().sky[c][k];
    return g;
  };
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(open.metered_channels()[c]);
    EXPECT_NEAR(open.white_balance()[c] * grey(open, c) / grey(open, 1), 1.0, 1e-9) << c;
  }
  cc.bandpass_nm = 10.0;
  CameraModel filtered(cc, 650.0);
  filtered.SetWhiteBalance(sun, sky);
  EXPECT_LT(grey(filtered, 1), 0.05 * grey(filtered, 0));
  EXPECT_LT(grey(filtered, 2), 0.05 * grey(filtered, 0));
  EXPECT_TRUE(filtered.metered_channels()[0]);
  EXPECT_FALSE(filtered.metered_channels()[1]);
  EXPECT_FALSE(filtered.metered_channels()[2]);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(filtered.white_balance()[c], 1.0) << c;
  // Exposed to the set point, a grey scene is red at the target and nearly black in blue
  // (dark current and read noise only: a few DN, not blown up).
  std::vector<float> rate(3 * kW * kH);
  for (int p = 0; p < kW * kH; ++p)
    for (int c = 0; c < 3; ++c) rate[3 * p + c] = static_cast<float>(0.3 * grey(filtered, c));
  const core::ExposureSetting s = Settle(filtered, rate, {1e-4, 1.0}, cc.exposure_control);
  cv::Mat img;
  filtered.Expose(rate, kW, kH, s.exposure_s, s.gain, 5, img);
  double r, b, var_r, var_b;
  Stats(img, 0, &r, &var_r);
  Stats(img, 2, &b, &var_b);
  EXPECT_NEAR(filtered.Meter(img, 0.01).mean_level * 255.0, r, 1e-9);  // red alone is metered
  EXPECT_NEAR(r, cc.exposure_control.target * 255.0, 0.03 * 255.0 * cc.exposure_control.target);
  EXPECT_LT(b, 5.0);
  EXPECT_LT(var_b, 4.0);
}

TEST(CameraModelTest, BayerMosaicKeepsColours) {
  CameraConfig cc;
  cc.bayer = true;
  cc.white_balance = false;
  cc.read_noise_e = 0;
  const CameraModel camera(cc, 650.0);
  // Pure red scene: only the R channel receives electrons.
  std::vector<float> rate(3 * kW * kH, 0.0f);
  for (int p = 0; p < kW * kH; ++p) rate[3 * p] = 4.0e6f;
  cv::Mat img;
  camera.Expose(rate, kW, kH, 1e-3, 1.0, 3, img);
  double r, g, b, var;
  Stats(img, 0, &r, &var);
  Stats(img, 1, &g, &var);
  Stats(img, 2, &b, &var);
  EXPECT_GT(r, 80.0);
  EXPECT_LT(g, 5.0);
  EXPECT_LT(b, 5.0);
}

// The head's exposure loop (core/measure/exposure_control.hpp) on this camera's noiseless
// prediction settles at the set point: exposure first, gain when exposure is at its limit.
TEST(CameraModelTest, ExposureLoopSettlesAtTheSetPoint) {
  CameraConfig cc;
  const CameraModel camera(cc, 650.0);
  const double target_dn = cc.exposure_control.target * 255.0;
  const std::vector<float> rate(3 * kW * kH, 2.0e5f);
  core::ExposureSetting s = Settle(camera, rate, {1e-5, 1.0}, cc.exposure_control);
  EXPECT_NEAR(
      camera.PredictedMeasurement(rate, kW, kH, s.exposure_s, s.gain, 0.01).mean_level * 255.0,
      target_dn, 0.03 * target_dn);
  EXPECT_EQ(s.gain, 1.0);  // exposure alone suffices here
  // Too dark for one frame period: exposure at its limit, then gain.
  const std::vector<float> dim(3 * kW * kH, 100.0f);
  s = Settle(camera, dim, {1e-3, 1.0}, cc.exposure_control);
  EXPECT_DOUBLE_EQ(s.exposure_s, 0.1);
  EXPECT_GT(s.gain, 1.0);
}

}  // namespace
}  // namespace roughscan::sim
