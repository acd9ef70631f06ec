// What a real camera adds (sim/camera_optics.hpp), each against its own physics: the
// speckle contrast of Goodman's integrated-speckle model and grains that grow with the
// f-number, the thin-lens circle of confusion, charge conservation in blooming, and the
// chroma sharing of YUYV and the loss of MJPEG.
#include "sim/camera_optics.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/measure/frame_difference.hpp"
#include "core/measure/stripe_extractor.hpp"

namespace roughscan::sim {
namespace {

constexpr double kLaserM = 650e-9, kPitchM = 5.6e-6;

// Mean, std / mean and lag-1 (next column) correlation of the red rates.
struct SpeckleStats {
  double mean = 0, contrast = 0, lag1 = 0;
};
SpeckleStats Stats(const std::vector<float>& rate, int w, int h) {
  double s = 0, s2 = 0, sl = 0;
  long n = 0, nl = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double x = rate[3 * (static_cast<std::size_t>(v) * w + u)];
      s += x, s2 += x * x, ++n;
      if (u + 1 < w) sl += x * rate[3 * (static_cast<std::size_t>(v) * w + u + 1)], ++nl;
    }
  SpeckleStats st;
  st.mean = s / n;
  const double var = s2 / n - st.mean * st.mean;
  st.contrast = std::sqrt(var) / st.mean;
  st.lag1 = (sl / nl - st.mean * st.mean) / var;
  return st;
}

// One speckle realisation of a uniformly lit w x h image (laser share 1 in red only).
SpeckleStats UniformSpeckle(double f_number, int w = 200, int h = 200) {
  const SpeckleModel model(kLaserM, f_number, kPitchM);
  const std::vector<float> laser(static_cast<std::size_t>(w) * h, 1.0f);
  std::vector<float> rate(3 * laser.size(), 0.0f);
  for (std::size_t p = 0; p < laser.size(); ++p) rate[3 * p] = 1.0f;
  const double channel[3] = {1.0, 0.0, 0.0};
  ApplySpeckle(model, kPitchM, laser, channel, w, h, 77, rate);
  return Stats(rate, w, h);
}

TEST(CameraOpticsTest, SpeckleGrainAndContrastFollowTheFNumber) {
  // Grain 2.44 lambda N: 3.2 um at f/2, below the 5.6 um pixel; 25 um at f/16.
  EXPECT_NEAR(SpeckleModel(kLaserM, 2.0, kPitchM).grain_m, 3.172e-6, 1e-9);
  // Many grains per pixel at f/2 (contrast well below 1), about one at f/16.
  const double c2 = SpeckleModel(kLaserM, 2.0, kPitchM).Contrast();
  const double c16 = SpeckleModel(kLaserM, 16.0, kPitchM).Contrast();
  EXPECT_LT(c2, 0.3);
  EXPECT_GT(c16, 0.85);
  EXPECT_LE(c16, 1.0);
  // The limit of a pixel much larger than a grain: M -> p^2 / A_c, A_c = 4 lambda^2 N^2 / pi.
  const SpeckleModel tiny(kLaserM, 0.5, 200e-6);
  const double area = 4.0 / std::numbers::pi * kLaserM * kLaserM * 0.25;
  EXPECT_NEAR(tiny.grains_per_px / (200e-6 * 200e-6 / area), 1.0, 0.02);
}

TEST(CameraOpticsTest, SmallGrainsGivePixelsOfTheModelsContrastAndMeanOne) {
  const SpeckleStats st = UniformSpeckle(2.0);
  EXPECT_NEAR(st.mean, 1.0, 0.01);
  EXPECT_NEAR(st.contrast / SpeckleModel(kLaserM, 2.0, kPitchM).Contrast(), 1.0, 0.05);
  EXPECT_LT(std::abs(st.lag1), 0.03);  // grains below a pixel: neighbours independent
}

TEST(CameraOpticsTest, LargeGrainsAreSharedByNeighbouringPixels) {
  const SpeckleStats st = UniformSpeckle(16.0);
  EXPECT_NEAR(st.mean, 1.0, 0.05);
  EXPECT_NEAR(st.contrast / SpeckleModel(kLaserM, 16.0, kPitchM).Contrast(), 1.0, 0.15);
  // The intensity correlation exp(-r^2 / (2 sigma^2)) at one pixel, averaged over pixels.
  EXPECT_GT(st.lag1, 0.3);
}

TEST(CameraOpticsTest, SpeckleOnlyTouchesTheLasersShareAndIsRepeatable) {
  const int w = 40, h = 30;
  const SpeckleModel model(kLaserM, 4.0, kPitchM);
  std::vector<float> laser(static_cast<std::size_t>(w) * h, 0.0f);
  for (int v = 0; v < h; ++v) laser[static_cast<std::size_t>(v) * w + 20] = 2.0f;
  const double channel[3] = {1.0, 0.5, 0.0};
  std::vector<float> a(3 * laser.size(), 5.0f), b = a;
  ApplySpeckle(model, kPitchM, laser, channel, w, h, 9, a);
  ApplySpeckle(model, kPitchM, laser, channel, w, h, 9, b);
  EXPECT_EQ(a, b);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * w + u;
      if (u != 20) {
        EXPECT_EQ(a[3 * p], 5.0f);
        continue;
      }
      // Red and green move by the same speckle factor, in the laser's channel ratio.
      EXPECT_NEAR((a[3 * p + 1] - 5.0) * 2.0, a[3 * p] - 5.0, 1e-4);
      EXPECT_EQ(a[3 * p + 2], 5.0f);
    }
}

TEST(CameraOpticsTest, SpeckleLimitIsDorschsFormula) {
  // dz = C lambda / (2 pi sin u sin theta): 650 nm, sin u = 0.01, 30 degrees -> 20.7 um.
  EXPECT_NEAR(SpeckleLimitM(1.0, kLaserM, 0.01, 0.5), 20.69e-6, 0.01e-6);
  EXPECT_NEAR(SpeckleLimitM(0.5, kLaserM, 0.01, 0.5), 10.35e-6, 0.01e-6);
}

// Std (px) of a column profile of the red rates of row v about its centroid.
double ProfileStd(const std::vector<float>& rate, int w, int v) {
  double s = 0, su = 0, su2 = 0;
  for (int u = 0; u < w; ++u) {
    const double x = rate[3 * (static_cast<std::size_t>(v) * w + u)];
    s += x, su += x * u, su2 += x * u * u;
  }
  const double m = su / s;
  return std::sqrt(su2 / s - m * m);
}

TEST(CameraOpticsTest, DefocusBlursALineByTheThinLensCircleOfConfusion) {
  const DefocusLens lens{.focal_m = 4e-3, .f_number = 2.0, .focus_m = 1.0};
  // Circle of confusion c = (f / N) f |d - s| / (d (s - f)), computed here independently.
  for (double d : {0.3, 0.5, 2.0}) {
    const double c = (4e-3 / 2.0) * 4e-3 * std::abs(d - 1.0) / (d * (1.0 - 4e-3));
    const double diffraction = 0.42 * 650e-9 * 2.0;
    EXPECT_NEAR(lens.BlurSigmaPx(d), std::hypot(c / 4, diffraction) / 5.6e-6, 1e-9);
  }
  // In focus only diffraction is left (0.1 px); sky blurs like infinity.
  EXPECT_NEAR(lens.BlurSigmaPx(1.0), 0.42 * 650e-9 * 2.0 / 5.6e-6, 1e-9);
  EXPECT_GT(lens.BlurSigmaPx(std::numeric_limits<double>::infinity()), lens.BlurSigmaPx(2.0));
  // A one-pixel line at 0.5 m widens to the predicted std, and keeps its energy.
  const int w = 81, h = 8;
  for (double depth : {0.5, 0.7}) {
    std::vector<float> rate(3 * w * h, 0.0f);
    for (int v = 0; v < h; ++v) rate[3 * (static_cast<std::size_t>(v) * w + 40)] = 100.0f;
    const cv::Mat depth_map(h, w, CV_32F, cv::Scalar(depth));
    ApplyDefocus(lens, depth_map, w, h, rate);
    double energy = 0;
    for (int u = 0; u < w; ++u) energy += rate[3 * (4 * w + u)];
    EXPECT_NEAR(energy, 100.0, 0.1);
    EXPECT_NEAR(ProfileStd(rate, w, 4) / lens.BlurSigmaPx(depth), 1.0, 0.05) << depth;
  }
}

TEST(CameraOpticsTest, BloomingSpillsTheExcessAndDrainsTheRest) {
  const int w = 5, h = 5;
  const double well = 1000.0;
  std::vector<float> charge(w * h, 100.0f);
  charge[12] = 3000.0f;  // the centre: 2000 e- above the well
  std::vector<float> none = charge;
  ApplyBlooming(0.0, well, w, h, 1, none);
  EXPECT_EQ(none, charge);
  ApplyBlooming(0.5, well, w, h, 1, charge);
  // Half of the excess is spilled, a quarter of that to each neighbour; half is drained.
  EXPECT_FLOAT_EQ(charge[12], 1000.0f);
  for (int i : {7, 11, 13, 17}) EXPECT_FLOAT_EQ(charge[i], 100.0f + 250.0f) << i;
  double total = 0;
  for (float c : charge) total += c;
  EXPECT_NEAR(total, 24 * 100.0 + 3000.0 - 1000.0, 1e-3);
  // A cascade: neighbours pushed over the well spill in turn, and nothing ends above it.
  const int n = 9;
  std::vector<float> field(n * n, 900.0f);
  field[40] = 8000.0f;
  ApplyBlooming(0.8, well, n, n, 1, field);
  for (float c : field) EXPECT_LE(c, well + 1e-3);
  EXPECT_GT(field[39], 900.0f);
  EXPECT_GT(field[38], 900.0f);  // two pixels away: the neighbour spilled in turn
}

TEST(CameraOpticsTest, YuyvSharesChromaByPairsAndKeepsLuma) {
  cv::Mat bgr(4, 8, CV_8UC3, cv::Scalar(40, 60, 80));
  for (int v = 0; v < 4; ++v) bgr.at<cv::Vec3b>(v, 3) = cv::Vec3b(20, 30, 240);  // a red line
  cv::Mat before_ycc, after_ycc, out = bgr.clone();
  ApplyPixelFormat(PixelFormat::kYuyv, 0, out);
  cv::cvtColor(bgr, before_ycc, cv::COLOR_BGR2YCrCb);
  cv::cvtColor(out, after_ycc, cv::COLOR_BGR2YCrCb);
  for (int v = 0; v < 4; ++v)
    for (int u = 0; u < 8; u += 2) {
      for (int c = 1; c < 3; ++c)
        EXPECT_NEAR(after_ycc.at<cv::Vec3b>(v, u)[c], after_ycc.at<cv::Vec3b>(v, u + 1)[c], 2);
      for (int k = u; k < u + 2; ++k)
        EXPECT_NEAR(after_ycc.at<cv::Vec3b>(v, k)[0], before_ycc.at<cv::Vec3b>(v, k)[0], 3);
    }
  // The line's red is shared with its pair partner: less red on it, more beside it.
  EXPECT_LT(out.at<cv::Vec3b>(0, 3)[2], 240);
  EXPECT_GT(out.at<cv::Vec3b>(0, 2)[2], 80);
}

TEST(CameraOpticsTest, MjpegLosesMoreAtLowerQuality) {
  cv::Mat bgr(64, 64, CV_8UC3);
  cv::randu(bgr, 0, 255);
  cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), 1.5);
  const auto error = [&](int q) {
    cv::Mat out = bgr.clone();
    ApplyPixelFormat(PixelFormat::kMjpeg, q, out);
    EXPECT_EQ(out.size(), bgr.size());
    EXPECT_EQ(out.type(), bgr.type());
    return cv::norm(out, bgr, cv::NORM_L1) / bgr.total();
  };
  const double e95 = error(95), e20 = error(20);
  EXPECT_GT(e95, 0.0);
  EXPECT_GT(e20, 2.0 * e95);
}

// A red line at a known sub-pixel column on a grey textured ground, laser on and off, both
// through the same JPEG encode/decode at quality 80 (4:2:0 chroma), then the pipeline's own
// planes, difference and `cog` centre: JPEG does not move the centre of a clean line by more
// than a fraction of a pixel, in red or in red minus green (the pipeline's trouble with
// MJPEG frames is rows of a cancelled line, docs/roughness.md).
TEST(CameraOpticsTest, MjpegKeepsTheCentreOfACleanRedLine) {
  const int rows = 96, cols = 128;
  cv::Mat texture(rows, cols, CV_8UC1);
  cv::RNG rng(15);
  rng.fill(texture, cv::RNG::UNIFORM, 30, 90);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.5);
  cv::Mat off;
  cv::merge(std::vector<cv::Mat>{texture, texture, texture}, off);
  cv::Mat on = off.clone();
  const auto true_col = [](int r) { return 60.25 + 0.13 * r; };
  const double sigma_px = 1.2, amplitude = 150;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double d = (c - true_col(r)) / sigma_px;
      auto& px = on.at<cv::Vec3b>(r, c);
      px[2] = cv::saturate_cast<uchar>(px[2] + amplitude * std::exp(-0.5 * d * d));
    }
  struct Line {
    double rms_px;
  };
  const auto measure = [&](const cv::Mat& on_bgr, const cv::Mat& off_bgr, bool red_minus_green) {
    const cv::Rect all(0, 0, cols, rows);
    cv::Mat on_plane(rows, cols, CV_8UC1), off_plane(rows, cols, CV_8UC1), diff;
    if (red_minus_green) {
      core::ExtractRedMinusGreen(on_bgr, all, on_plane);
      core::ExtractRedMinusGreen(off_bgr, all, off_plane);
    } else {
      core::ExtractChannel(on_bgr, 2, all, on_plane);
      core::ExtractChannel(off_bgr, 2, all, off_plane);
    }
    core::RedDifference(on_plane, off_plane, all, Eigen::Matrix3d::Identity(), diff);
    std::vector<double> col(rows);
    std::vector<float> confidence(rows);
    core::StripeExtractorOptions options;
    options.extraction = core::Extraction::kCog;
    core::ExtractStripe(diff, 0, options, col, confidence);
    double se = 0;
    for (int r = 0; r < rows; ++r) se += (col[r] - true_col(r)) * (col[r] - true_col(r));
    return Line{std::sqrt(se / rows)};
  };
  const Line exact = measure(on, off, false);
  cv::Mat on_jpeg = on.clone(), off_jpeg = off.clone();
  ApplyPixelFormat(PixelFormat::kMjpeg, 80, on_jpeg);
  ApplyPixelFormat(PixelFormat::kMjpeg, 80, off_jpeg);
  const Line red = measure(on_jpeg, off_jpeg, false);
  const Line red_green = measure(on_jpeg, off_jpeg, true);
  // Measured: 0.05 px without JPEG, 0.10 px (red) and 0.12 px (red - green) through it.
  EXPECT_LT(exact.rms_px, 0.1);
  EXPECT_LT(red.rms_px, 0.2);
  EXPECT_LT(red_green.rms_px, 0.2);
  EXPECT_GT(red.rms_px, exact.rms_px);  // JPEG does move it a little
}

}  // namespace
}  // namespace roughscan::sim
